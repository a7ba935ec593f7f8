"""A batch job for one large case on a cluster's scheduler (SLURM or PBS):
a script that runs the case on N MPI ranks and, submitted again after its
time limit or a kill, continues it from its latest written time."""

from __future__ import annotations

import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from .config import ConfigError

SCHEDULERS = {"slurm": "sbatch", "pbs": "qsub"}


def _header(scheduler: str, name: str, ranks: int, hours: float, log: Path) -> list[str]:
    minutes = max(1, round(hours * 60))
    walltime = f"{minutes // 60:02d}:{minutes % 60:02d}:00"
    if scheduler == "slurm":
        return [
            f"#SBATCH --job-name={name}",
            f"#SBATCH --ntasks={ranks}",
            f"#SBATCH --time={walltime}",
            f"#SBATCH --output={log}",
        ]
    return [
        f"#PBS -N {name}",
        f"#PBS -l select=1:ncpus={ranks}:mpiprocs={ranks}",
        f"#PBS -l walltime={walltime}",
        "#PBS -j oe",
        f"#PBS -o {log}",
    ]


def write_script(
    config_file: Path | str,
    case: Path | str,
    ranks: int,
    scheduler: str = "slurm",
    hours: float = 24.0,
    out: Path | str | None = None,
) -> Path:
    """The job script for `config_file`'s case in `case` on `ranks` ranks
    (`out`, default beside the case as <case>.<scheduler>): it starts the
    run, or resumes it where the case has one (`pysilo run --resume`)."""
    if scheduler not in SCHEDULERS:
        raise ConfigError(f"--scheduler = {scheduler!r} is unknown; allowed: {', '.join(SCHEDULERS)}")
    if not isinstance(ranks, int) or ranks < 1:
        raise ConfigError(f"--np = {ranks!r} must be a whole number >= 1")
    if not hours > 0:
        raise ConfigError(f"--hours = {hours!r} must be > 0")
    config_file, case = Path(config_file).resolve(), Path(case).resolve()
    if not config_file.is_file():
        raise ConfigError(f"configuration file {config_file} does not exist")
    out = Path(out) if out else case.with_name(f"{case.name}.{scheduler}")
    pysilo = shlex.join([sys.executable, "-m", "pysilo"])
    start = f"{pysilo} -q run {shlex.quote(str(config_file))} --case {shlex.quote(str(case))} --np {ranks}"
    resume = f"{pysilo} -q run --case {shlex.quote(str(case))} --resume --np {ranks}"
    lines = [
        "#!/bin/bash",
        *_header(scheduler, f"pysilo-{case.name}", ranks, hours, case.with_name(f"{case.name}.log")),
        "# Written by pysilo (pysilo batch). Submitted again after its time limit or a",
        "# kill, it continues the case from its latest written time.",
        "set -euo pipefail",
        f"if [ -f {shlex.quote(str(case / 'pysilo.yaml'))} ]; then",
        f"    exec {resume}",
        "else",
        f"    exec {start}",
        "fi",
        "",
    ]
    out.write_text("\n".join(lines))
    out.chmod(0o755)
    return out


def submit(script: Path, scheduler: str) -> str:
    """Submit `script` to `scheduler`, returning what it answered; an error
    where the scheduler's command is not on this machine."""
    command = SCHEDULERS[scheduler]
    if shutil.which(command) is None:
        raise ConfigError(f"--submit: {command} ({scheduler}) is not on this machine; submit {script} where it is")
    done = subprocess.run([command, str(script)], capture_output=True, text=True, check=True)
    return done.stdout.strip()
