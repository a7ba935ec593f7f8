"""The pysilo command: errors before anything runs, a mesh from the command line."""

import pytest

from pysilo.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "--shape", "star"], "insert.shape = 'star' is unknown"),
        (["run", "--resolution", "64"], "at least 8 are needed"),
        (["run", "--end-time", "-5"], "run.end_time = -5.0 must be a positive number"),
        (["mesh", "missing.yaml"], "configuration file missing.yaml does not exist"),
        (["mesh", "--set", "insert.width=-3"], "insert.width = -3 must be a positive number"),
        (["mesh", "--set", "silo.fill_height=60"], "sits above the fill"),
        (["mesh", "--set", "widthless"], "expected section.name=value"),
        (["run", "--model", "magic"], "run.model = 'magic' is unknown"),
    ],
)
def test_bad_input_fails_before_anything_runs(tmp_path, capsys, argv, message):
    folder = tmp_path / "case"
    assert main(argv + ["--case", str(folder)]) == 1
    assert message in capsys.readouterr().err
    assert not folder.exists()


def test_resume_needs_a_case(tmp_path, capsys):
    assert main(["run", "--resume", "--case", str(tmp_path / "nothing")]) == 1
    assert "holds no pysilo case" in capsys.readouterr().err


def test_mesh_command(tmp_path, capsys, foam_env):
    config = tmp_path / "silo.yaml"
    config.write_text("insert: {shape: triangle_down}\n")
    folder = tmp_path / "tri"
    assert main(["mesh", str(config), "--case", str(folder), "--set", "insert.top=60"]) == 0
    out = capsys.readouterr().out
    assert "checkMesh OK" in out and "error 0.000%" in out
    assert (folder / "pysilo.yaml").is_file() and (folder / "case.foam").is_file()
    # a second call keeps the case
    assert main(["mesh", str(config), "--case", str(folder)]) == 1
    assert "--force" in capsys.readouterr().err
