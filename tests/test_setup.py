"""What ./Allsetup built: linked without undefined symbols, selectable by name."""

import os
import subprocess
from pathlib import Path

from pysilo import foam


def test_built_artefacts_resolve_every_symbol(foam_env):
    for artefact in (foam_env.solver, foam_env.viscosity_library, foam_env.lib_dir / "libbodyAcceleration.so"):
        out = subprocess.run(["ldd", "-r", str(artefact)], env=foam_env.variables(), capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert "undefined symbol" not in out.stdout + out.stderr
        assert "not found" not in out.stdout


def test_the_built_solver_is_ours_on_openfoam_v1912(foam_env):
    # the usage line names any binary: the description is the solver's own
    # (granularInterFoam.C), and the build line the OpenFOAM it was built against
    out = subprocess.run([str(foam_env.solver), "-help"], env=foam_env.variables(), capture_output=True, text=True)
    assert out.returncode == 0
    assert "Solver for a granular material (mu(I) rheology) and air" in out.stdout
    assert "(1912)" in out.stdout and "-parallel" in out.stdout


def test_missing_build_is_a_clear_error(tmp_path):
    foam.environment.cache_clear()
    try:
        try:
            foam.environment(tmp_path)
        except foam.FoamError as exc:
            assert "run ./Allsetup" in str(exc)
        else:
            raise AssertionError("no error for a missing build")
    finally:
        foam.environment.cache_clear()


def test_a_non_editable_install_runs_from_another_folder(tmp_path, foam_env):
    """The wheel carries the templates and the error tables: installed away
    from the source tree, `pysilo run` meshes, runs and post-processes."""
    import json
    import sys

    from solver_cases import NARROW_SILO

    wheels, site, elsewhere = tmp_path / "wheels", tmp_path / "site", tmp_path / "elsewhere"
    elsewhere.mkdir()
    root = Path(foam.__file__).resolve().parent.parent
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "wheel", "--no-deps", "-w", str(wheels), str(root)], check=True, capture_output=True)
    (wheel,) = wheels.glob("pysilo-*.whl")
    subprocess.run([*pip, "install", "--no-deps", "--target", str(site), str(wheel)], check=True, capture_output=True)
    # the build as ./Allsetup records it for the user, outside any source tree
    data = tmp_path / "data"
    (data / "pysilo").mkdir(parents=True)
    (data / "pysilo" / "foam-env.json").write_text((root / ".build" / "foam-env.json").read_text())
    env = {**os.environ, "PYTHONPATH": str(site), "XDG_DATA_HOME": str(data)}
    env.pop("PYSILO_BUILD_DIR", None)
    where = subprocess.run(
        [sys.executable, "-c", "import pysilo.templating as t; print(t.__file__, t.TEMPLATES_DIR)"],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert all(Path(p).is_relative_to(site) for p in where), where
    settings = ["run.stop_tolerance=0", "mesh.orifice_refinement=0"]
    settings += [f"silo.{key}={value}" for key, value in NARROW_SILO.items()]
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pysilo",
            "run",
            "--shape",
            "none",
            "--resolution",
            "40",
            "--end-time",
            "15",
            *[a for s in settings for a in ("--set", s)],
            "--case",
            "case",
        ],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    results = json.loads((elsewhere / "case" / "results.json").read_text())
    assert results["flow_rate"]["Q"] > 1.0  # it discharged
    assert (elsewhere / "case" / "pictures" / "velocity.png").is_file()
