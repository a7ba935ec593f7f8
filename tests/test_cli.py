"""The pysilo command: errors before anything runs, a mesh from the command line."""

import pytest
from solver_cases import NARROW_SILO

from pysilo.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "--shape", "star"], "insert.shape = 'star' is unknown"),
        (["run", "--resolution", "64"], "at least 8 are needed"),
        (["run", "--end-time", "-5"], "run.end_time = -5.0 must be a positive number"),
        (["mesh", "missing.yaml"], "configuration file missing.yaml does not exist"),
        (["mesh", "--set", "insert.width=-3"], "insert.width = -3.0 must be a positive number"),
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


def test_the_cli_and_the_python_api_give_the_same_run(tmp_path, capsys, foam_env):
    import json

    import pysilo

    settings = {
        "silo": dict(NARROW_SILO),
        "insert": {"shape": "none"},
        "mesh": {"cells_across": 40, "orifice_refinement": 0},
        "run": {"end_time": 15.0, "stop_tolerance": 0.0},
    }
    silo = pysilo.run_silo(pysilo.from_mapping(settings), tmp_path / "python", progress=False)
    argv = ["run", "--case", str(tmp_path / "cli"), "--shape", "none", "--resolution", "40", "--end-time", "15"]
    argv += [
        f"--set={key}"
        for key in (
            "silo.width=46.875",
            "silo.height=60.9375",
            "silo.fill_height=50.0",
            "mesh.orifice_refinement=0",
            "run.stop_tolerance=0",
        )
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "Q = " in out
    # a mesh this coarse at the orifice is outside the mesh-error model, and says which figure is
    assert "mesh error: outside the error model's range: the smallest cell at the orifice's edges is 1.1719 d" in out
    cli = json.loads((tmp_path / "cli" / "results.json").read_text())
    assert (
        cli["mesh_error"]["signed"] is None
        and "the orifice is 0.200 of the silo's width" in cli["mesh_error"]["reason"]
    )
    assert silo.results.flow_rate.Q > 10
    assert cli["flow_rate"]["Q"] == pytest.approx(silo.results.flow_rate.Q, rel=1e-9)
    assert cli["config"] == silo.results.config.to_mapping()
    # read back as the typed object; post-processed again, the run keeps its cost
    again = pysilo.load_results(tmp_path / "python")
    assert again == silo.results and again.cost.steps == silo.record.steps > 0
    assert main(["post", "--case", str(tmp_path / "python")]) == 0
    assert pysilo.load_results(tmp_path / "python").cost == silo.results.cost
