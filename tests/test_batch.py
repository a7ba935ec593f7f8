"""The batch job for a scheduler: its script, its refusals, and a parallel
run killed after writing that the script, run again, continues."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from pysilo import batch, results
from pysilo.config import ConfigError

BIN = (
    "silo: {geometry: 3d, width: 24, height: 36, fill_height: 30, orifice: 8}\n"
    "insert: {shape: none}\nmesh: {cells_across: 24, orifice_refinement: 0}\nrun: {end_time: 10, stop_tolerance: 0}\n"
)


def test_the_scripts_ask_the_scheduler_for_the_ranks_and_the_time(tmp_path):
    (tmp_path / "bin.yaml").write_text(BIN)
    slurm = batch.write_script(tmp_path / "bin.yaml", tmp_path / "big", 64, "slurm", hours=2.5).read_text()
    assert "#SBATCH --ntasks=64" in slurm and "#SBATCH --time=02:30:00" in slurm
    assert "--resume --np 64" in slurm and f"run {tmp_path / 'bin.yaml'} --case {tmp_path / 'big'} --np 64" in slurm
    pbs = batch.write_script(tmp_path / "bin.yaml", tmp_path / "big", 8, "pbs", hours=0.25).read_text()
    assert "#PBS -l select=1:ncpus=8:mpiprocs=8" in pbs and "#PBS -l walltime=00:15:00" in pbs
    with pytest.raises(ConfigError, match="--scheduler = 'lsf' is unknown; allowed: slurm, pbs"):
        batch.write_script(tmp_path / "bin.yaml", tmp_path / "big", 8, "lsf")
    with pytest.raises(ConfigError, match="does not exist"):
        batch.write_script(tmp_path / "none.yaml", tmp_path / "big", 8)
    if shutil.which("sbatch") is None:
        with pytest.raises(ConfigError, match="sbatch \\(slurm\\) is not on this machine"):
            batch.submit(tmp_path / "big.slurm", "slurm")


def test_a_parallel_job_killed_after_writing_continues_from_its_latest_time(tmp_path, foam_env):
    (tmp_path / "bin.yaml").write_text(BIN)
    case = tmp_path / "bin"
    script = batch.write_script(tmp_path / "bin.yaml", case, 2, "slurm")
    subprocess.run(["bash", str(script)], check=True, capture_output=True)
    first = results.load(case)
    assert first.cost.ranks == 2 and first.cost.reached_time == pytest.approx(10.0)
    # killed at its time limit: the latest times written by the ranks, not yet reconstructed
    for time in ("8", "9", "10"):
        shutil.rmtree(case / time)
    (case / results.RESULTS_NAME).unlink()
    subprocess.run(["bash", str(script)], check=True, capture_output=True)
    again = results.load(case)
    # it took up the ranks' t = 10 and ran no step again
    assert (case / "10" / "U").is_file() and again.cost.steps <= 1
    assert again.flow_rate.Q == pytest.approx(first.flow_rate.Q, rel=1e-6)
