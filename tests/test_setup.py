"""What ./Allsetup built: linked without undefined symbols, selectable by name."""

import subprocess

from pysilo import foam


def test_built_artefacts_resolve_every_symbol(foam_env):
    for artefact in (foam_env.solver, foam_env.viscosity_library, foam_env.lib_dir / "libbodyAcceleration.so"):
        out = subprocess.run(
            ["ldd", "-r", str(artefact)], env=foam_env.variables(), capture_output=True, text=True
        )
        assert out.returncode == 0, out.stderr
        assert "undefined symbol" not in out.stdout + out.stderr
        assert "not found" not in out.stdout


def test_solver_reports_help(foam_env):
    out = subprocess.run(
        [str(foam_env.solver), "-help"], env=foam_env.variables(), capture_output=True, text=True
    )
    assert out.returncode == 0
    assert "granular" in out.stdout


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
