"""The mesh-error model: its fit to scene ladders, its range, the reasons a
run has no estimate, the step of a mesh refined at the orifice's edges, and
the two-mesh extrapolation of --converged."""

from __future__ import annotations

import csv
import dataclasses
import math

import pytest

from pysilo import config, converged, mesh_error
from pysilo.config import ConfigError

COLUMNS = [
    "scene",
    "edge_refinement",
    "edge_ratio",
    "geometry",
    "orifice",
    "hopper_angle",
    "orifice_share",
    "insert_gap",
    "role",
    "Q",
    "order",
    "Q_signed_error",
]

#: The law the synthetic ladders follow: error = (-0.7 + 0.2 s + 0.5 s^2)
#: (1 + 0.5 [cylinder]) h^1.2 (W / 9.375)^-0.4, s = (90 - angle) / 45: a
#: hopper's error changes sign
AMPLITUDE, HOPPER, HOPPER2, AXI, ORDER, WIDTH = -0.7, 0.2, 0.5, 0.5, 1.2, 0.4


def law(cell: float, orifice: float = 9.375, axisymmetric: bool = False, angle: float = 90.0) -> float:
    s = (90 - angle) / 45
    amplitude = AMPLITUDE + HOPPER * s + HOPPER2 * s**2
    return amplitude * (1 + AXI * axisymmetric) * cell**ORDER * (orifice / 9.375) ** -WIDTH


def write_ladders(path, held_out_bias: float = 0.0):
    scenes = [
        ("reference", "planar", 9.375, 90.0, math.inf, "fit"),
        ("wide", "planar", 18.75, 90.0, math.inf, "fit"),
        ("hopper-45", "planar", 9.375, 45.0, math.inf, "fit"),
        ("hopper-60", "planar", 9.375, 60.0, math.inf, "fit"),
        ("cylinder", "axisymmetric", 9.375, 90.0, math.inf, "fit"),
        ("inserts", "planar", 9.375, 90.0, 4.3, "fit"),
        ("held", "planar", 14.0625, 70.0, math.inf, "held-out"),
    ]
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        writer.writeheader()
        for name, geometry, orifice, angle, gap, role in scenes:
            for edges in (0, 1, 2):
                cell = 150 / 128 / 2 ** (2 + edges)
                error = law(cell, orifice, geometry == "axisymmetric", angle)
                error += held_out_bias if role == "held-out" else 0
                x = cell / orifice
                writer.writerow(
                    dict(
                        scene=name,
                        edge_refinement=edges,
                        edge_ratio=x,
                        geometry=geometry,
                        orifice=orifice,
                        hopper_angle=angle,
                        orifice_share=orifice / 150,
                        insert_gap=gap,
                        role=role,
                        Q=30 * (1 + error),
                        order=1.1 + 0.05 * edges,
                        Q_signed_error=error,
                    )
                )
    mesh_error.error_model.cache_clear()
    return path


def test_the_fit_recovers_the_law_and_checks_itself_on_the_held_out_scene(tmp_path):
    model = mesh_error.error_model(write_ladders(tmp_path / "exact.csv"))
    assert model.coefficients == pytest.approx((AMPLITUDE, HOPPER, HOPPER2, AXI, ORDER, WIDTH), rel=1e-6)
    assert model.fit_residual < 1e-8 and model.held_out_residual < 1e-8
    assert "held" not in model.scenes and "cylinder" in model.scenes
    assert model.orifice_range == (9.375, 18.75) and model.hopper_angle_range == (45.0, 90.0)
    # a held-out scene off the law by 2 percentage points shows in the model's own error
    biased = mesh_error.error_model(write_ladders(tmp_path / "biased.csv", held_out_bias=-0.02))
    assert biased.held_out_residual == pytest.approx(0.02, rel=1e-5)
    assert biased.uncertainty == pytest.approx(0.02, rel=1e-5)
    assert biased.order == pytest.approx(ORDER, rel=1e-6)  # the held-out scene is not in the fit


def test_a_run_inside_the_range_gets_the_models_error_and_a_corrected_q(tmp_path):
    ladders = write_ladders(tmp_path / "ladders.csv")
    missing = tmp_path / "no-ladder.csv"
    hopper = config.from_mapping({"silo": {"hopper_angle": 60}, "insert": {"shape": "none"}})
    error = mesh_error.estimate(hopper, ladders, missing)
    cell = 150 / 128 / 4
    assert error.signed == pytest.approx(law(cell, angle=60), rel=1e-6)
    assert error.corrected(25.0) == pytest.approx(25.0 / (1 + law(cell, angle=60)), rel=1e-6)
    assert error.corrected_uncertainty(25.0, 0.1) > 0.1 / (1 + error.signed)
    assert "model" in error.basis and error.reason == ""
    cylinder = config.from_mapping({"silo": {"geometry": "axisymmetric"}, "insert": {"shape": "none"}})
    assert mesh_error.estimate(cylinder, ladders, missing).signed == pytest.approx(law(cell, 9.375, True), rel=1e-6)


@pytest.mark.parametrize(
    "data, named",
    [
        ({"silo": {"hopper_angle": 30}, "insert": {"shape": "none"}}, "silo.hopper_angle = 30"),
        ({"silo": {"orifice": 28.125}, "insert": {"shape": "none"}}, "silo.orifice = 28.125 d, the model's range"),
        ({"silo": {"orifice": 28.125}, "insert": {"shape": "none"}}, "the orifice is 0.188 of the silo's width"),
        ({"mesh": {"cells_across": 256, "edge_refinement": 3}, "insert": {"shape": "none"}}, "0.0183 d, the model"),
        ({"insert": {"shape": "diamond", "top": 20}}, "orifice widths above the orifice"),
    ],
)
def test_a_scene_outside_the_range_says_which_figure_is_outside(tmp_path, data, named):
    error = mesh_error.estimate(config.from_mapping(data), write_ladders(tmp_path / "l.csv"), tmp_path / "none.csv")
    assert error.signed is None and error.uncertainty is None
    assert error.reason.startswith("outside the error model's range") and named in error.reason


def test_the_models_without_a_converging_family_and_a_biased_step_say_why(tmp_path):
    ladders = write_ladders(tmp_path / "l.csv")
    for model, words in (("nonlocal", "no converging mesh family"), ("both", "no converging mesh family")):
        error = mesh_error.estimate(config.from_mapping({"run": {"model": model}}), ladders)
        assert error.signed is None and words in error.reason
    dilatancy = mesh_error.estimate(config.from_mapping({"run": {"model": "dilatancy"}}), ladders)
    assert dilatancy.signed is None and "no converging mesh family" in dilatancy.reason
    coarse_step = config.from_mapping({"mesh": {"edge_refinement": 1}, "numerics": {"max_co": 0.5}})
    error = mesh_error.estimate(coarse_step, ladders)
    assert error.signed is None and "numerics.max_co = 0.5" in error.reason and "0.125" in error.reason


def test_the_reference_silos_own_ladder_comes_before_the_model(tmp_path):
    ladder = tmp_path / "ladder.csv"
    ladder.write_text(
        "shape,model,cells_across,orifice_refinement,edge_refinement,half,end_time,Q,Q_error,Q_signed_error,"
        "reference,reference_Q,reference_uncertainty\n"
        "diamond,base,128,2,0,True,40,30.58,0.147,-0.147,edge family at 128,35.86,0.09\n"
    )
    error = mesh_error.estimate(config.from_mapping({}), write_ladders(tmp_path / "l.csv"), ladder)
    assert error.signed == pytest.approx(-0.147)
    assert error.uncertainty == pytest.approx(0.09 / 35.86)
    assert "measured" in error.basis


def test_a_mesh_refined_at_the_edges_gets_the_familys_step_unless_the_user_sets_one():
    refined = config.from_mapping({"mesh": {"edge_refinement": 1}})
    assert refined.numerics.max_co == mesh_error.EDGE_FAMILY_MAX_CO == 0.125
    assert config.from_mapping({}).numerics.max_co == 0.5
    own = config.from_mapping({"mesh": {"edge_refinement": 1}, "numerics": {"max_co": 0.3}})
    assert own.numerics.max_co == 0.3
    # a model whose own step is smaller keeps it
    nonlocal_refined = config.from_mapping({"mesh": {"edge_refinement": 1}, "run": {"model": "nonlocal"}})
    assert nonlocal_refined.numerics.max_co == pytest.approx(0.04)


def test_two_meshes_extrapolate_at_the_familys_order():
    # Q(h) = 36 - 20 h^1.15 at h and h/2
    h = 0.3
    coarse, fine = 36 - 20 * h**1.15, 36 - 20 * (h / 2) ** 1.15
    assert converged.extrapolate(coarse, fine, 1.15) == pytest.approx(36.0, rel=1e-12)
    assert converged.extrapolate(coarse, fine, 1.0) > 36.0 > converged.extrapolate(coarse, fine, 1.3)
    finer = converged.finer_config(config.from_mapping({}))
    assert finer.mesh.edge_refinement == 1 and finer.numerics.max_co == 0.125
    again = converged.finer_config(finer)
    assert again.mesh.edge_refinement == 2


def test_converged_refuses_what_the_edge_family_cannot_do_before_anything_runs():
    with pytest.raises(ConfigError, match="run.model = 'nonlocal'"):
        converged.check(config.from_mapping({"run": {"model": "nonlocal"}}))
    with pytest.raises(ConfigError, match="orifice_refinement >= 1"):
        converged.check(config.from_mapping({"mesh": {"orifice_refinement": 0}}))
    base = config.from_mapping({"mesh": {"edge_refinement": 1}})
    with pytest.raises(ConfigError, match="max_co = 0.5"):
        converged.check(dataclasses.replace(base, numerics=dataclasses.replace(base.numerics, max_co=0.5)))


@pytest.mark.slow
def test_a_study_case_asks_for_its_converged_q_and_gets_two_meshes_extrapolated(tmp_path, foam_env):
    """A study with `converged: true` runs each case on its mesh and on the
    edge family's next one (at max Co 0.125), reports their extrapolation
    in its table, and on a second run reuses both meshes."""
    from solver_cases import NARROW_SILO

    from pysilo import results
    from pysilo import study as study_module

    file = tmp_path / "converged.yaml"
    file.write_text(
        "name: converged\nconverged: true\n"
        f"base: {{silo: {dict(NARROW_SILO)}, insert: {{shape: none}}, mesh: {{cells_across: 40}}, "
        "run: {end_time: 12, stop_tolerance: 0}}\n"
        "grid: {silo.fill_height: [50.0]}\n"
    )
    study = study_module.load_study(str(file))
    table = study_module.run_study(study, tmp_path / "sweep", jobs=1, progress=False)
    assert list(table.status) == ["completed"]
    (case,) = (tmp_path / "sweep" / "cases").iterdir()
    result = converged.load(case)
    coarse, fine = result.runs
    finer = results.load(case / converged.FINER).config
    assert finer.mesh.edge_refinement == 1 and finer.numerics.max_co == 0.125
    # the finer mesh raises Q, and the extrapolation goes beyond it at the family's order
    assert coarse.Q < fine.Q < result.Q
    assert result.Q == pytest.approx(fine.Q + (fine.Q - coarse.Q) / (2**result.order - 1), rel=1e-12)
    assert 0 < result.uncertainty < result.Q - coarse.Q
    assert result.cost_ratio == pytest.approx((coarse.wall_time + fine.wall_time) / coarse.wall_time)
    row = table.iloc[0]
    assert row.Q == pytest.approx(coarse.Q) and row.Q_converged == pytest.approx(result.Q)
    assert row.Q_mesh_error == pytest.approx(coarse.Q / result.Q - 1) and "two meshes" in row.mesh_error_note
    # a second run finds both meshes done and runs nothing
    again = study_module.run_study(study, tmp_path / "sweep", jobs=1, progress=False)
    assert again.Q_converged.iloc[0] == pytest.approx(result.Q, rel=1e-12)
    assert converged.load(case).runs[1].steps == fine.steps


def test_a_study_refuses_converged_for_a_model_without_a_family(tmp_path):
    from pysilo import study as study_module

    file = tmp_path / "nonlocal.yaml"
    file.write_text("converged: true\nbase: {run: {model: nonlocal}}\ngrid: {insert.shape: [none]}\n")
    with pytest.raises(ConfigError, match="no converging mesh family"):
        study_module.load_study(str(file)).cases()
    file.write_text("converged: yes please\ngrid: {insert.shape: [none]}\n")
    with pytest.raises(ConfigError, match="converged = 'yes please' must be true or false"):
        study_module.load_study(str(file))


def test_converged_refuses_a_hopper_steeper_than_the_families_that_converge(tmp_path, monkeypatch):
    model = mesh_error.error_model(write_ladders(tmp_path / "l.csv"))
    monkeypatch.setattr(mesh_error, "error_model", lambda path=None: model)
    assert model.hopper_angle_range == (45.0, 90.0)
    converged.check(config.from_mapping({"silo": {"hopper_angle": 45}}))
    with pytest.raises(ConfigError, match="silo.hopper_angle = 40: the edge family converges at a known order only"):
        converged.check(config.from_mapping({"silo": {"hopper_angle": 40}}))
