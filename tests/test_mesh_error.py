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


def test_three_meshes_give_the_scenes_own_order_and_the_converged_q():
    # Q(h) = 36 - 20 h^p at h, h/2 and h/4, for orders the ladders observed
    h = 0.3
    for order in (0.8, 1.18, 1.67):
        values = [36 - 20 * (h / 2**k) ** order for k in range(3)]
        q, p = converged.richardson(*values)
        assert q == pytest.approx(36.0, rel=1e-12) and p == pytest.approx(order, rel=1e-12)
        assert converged.extrapolate(values[1], values[2], order) == pytest.approx(36.0, rel=1e-12)
    # steps that grow, or change sign, give no order
    assert converged.richardson(30.0, 31.0, 33.0) is None
    assert converged.richardson(34.3, 33.6, 34.1) is None
    finer = converged.finer_config(config.from_mapping({}), 2, end_time=22.0)
    assert finer.mesh.edge_refinement == 2 and finer.numerics.max_co == 0.125
    assert finer.end_time == 22.0 and finer.stop_tolerance == 0.0


def test_the_converged_qs_uncertainty_carries_the_meshes_own_through_the_extrapolation():
    runs = [
        converged.MeshRun("m", k, q, u, 0.0 if k == 0 else 10.0, 1000, 10.0 * 3**k, 11000)
        for k, (q, u) in enumerate([(30.34, 0.03), (33.21, 0.13), (34.48, 0.14)])
    ]
    result = converged._extrapolated(runs, (15.0, 20.0), None)
    assert result.Q == pytest.approx(35.48, abs=0.01) and result.order == pytest.approx(1.18, abs=0.01)
    assert "own order" in result.method
    # by hand: Q = Q2 + d2^2 / (d1 - d2); dQ/dQ2 = 1 + (2 d2 (d1 - d2) + d2^2) / (d1 - d2)^2, and so on
    d1, d2 = 33.21 - 30.34, 34.48 - 33.21
    by_q0, by_q2 = d2**2 / (d1 - d2) ** 2, 1 + (2 * d2 * (d1 - d2) + d2**2) / (d1 - d2) ** 2
    by_q1 = -(by_q0 + by_q2 - 1)
    # the finer meshes' bias from their mapped start moves both together, by dQ/dQ1 Q1 b + dQ/dQ2 Q2 b
    bias = abs(by_q1 * 33.21 + by_q2 * 34.48) * converged.MAPPED_START_BIAS
    expected = math.hypot(by_q0 * 0.03, by_q1 * 0.13, by_q2 * 0.14) + bias
    assert result.uncertainty == pytest.approx(expected, rel=1e-2)
    # a common bias largely cancels: it moves Q by far less than it moves the finest mesh
    assert bias < 0.5 * converged.MAPPED_START_BIAS * 34.48
    assert result.cost_ratio == pytest.approx(13.0) and result.first_mesh_error == pytest.approx(30.34 / result.Q - 1)
    # meshes that give no order fall back to the two finest at the ladders' median order, with its spread
    rising = [dataclasses.replace(r, Q=q) for r, q in zip(runs, (30.0, 31.0, 33.0))]
    fallback = converged._extrapolated(rising, (15.0, 20.0), None)
    assert fallback.Q == pytest.approx(converged.extrapolate(31.0, 33.0, converged.family_order()))
    assert "do not converge monotonically" in fallback.method and fallback.uncertainty > 1.0


def test_converged_refuses_what_the_edge_family_cannot_do_before_anything_runs():
    with pytest.raises(ConfigError, match="run.model = 'nonlocal'"):
        converged.check(config.from_mapping({"run": {"model": "nonlocal"}}))
    with pytest.raises(ConfigError, match="orifice_refinement >= 1"):
        converged.check(config.from_mapping({"mesh": {"orifice_refinement": 0}}))
    base = config.from_mapping({"mesh": {"edge_refinement": 1}})
    with pytest.raises(ConfigError, match="max_co = 0.5"):
        converged.check(dataclasses.replace(base, numerics=dataclasses.replace(base.numerics, max_co=0.5)))


@pytest.mark.slow
def test_a_study_case_asks_for_its_converged_q_and_gets_three_meshes_extrapolated(tmp_path, foam_env):
    """A study with `converged: true` runs each case on its mesh and on the
    edge family's next two (at max Co 0.125) from its flow, reports their
    extrapolation in its table, and on a second run reuses all three."""
    from solver_cases import NARROW_SILO

    from pysilo import results
    from pysilo import study as study_module

    file = tmp_path / "converged.yaml"
    file.write_text(
        "name: converged\nconverged: true\n"
        f"base: {{silo: {dict(NARROW_SILO)}, insert: {{shape: none}}, mesh: {{cells_across: 40}}, "
        "run: {end_time: 20, stop_tolerance: 0}}\n"
        "grid: {silo.fill_height: [50.0]}\n"
    )
    study = study_module.load_study(str(file))
    table = study_module.run_study(study, tmp_path / "sweep", jobs=1, progress=False)
    assert list(table.status) == ["completed"]
    (case,) = (tmp_path / "sweep" / "cases").iterdir()
    result = converged.load(case)
    first, finer, finest = result.runs
    assert [r.edge_refinement for r in result.runs] == [0, 1, 2]
    finest_config = config.load(case / converged.FINER[1] / "pysilo.yaml")
    assert finest_config.numerics.max_co == 0.125 and finest_config.end_time == result.window[1]
    # the finer meshes start inside the first one's steady window, and Q counts after their relaxation
    window = results.load(case).flow_rate.window
    assert window[0] <= finer.start == finest.start <= window[1] - converged.RELAXATION - converged.MEASURE
    assert result.window == pytest.approx((finer.start + converged.RELAXATION, finer.start + 10.0))
    # the finer meshes raise Q, and the extrapolation goes beyond them
    assert first.Q < finer.Q < finest.Q
    if "own order" in result.method:
        assert result.Q == pytest.approx(converged.richardson(first.Q, finer.Q, finest.Q)[0], rel=1e-12)
    assert result.Q > finest.Q and 0 < result.uncertainty
    assert result.cost_ratio == pytest.approx(sum(r.wall_time for r in result.runs) / first.wall_time)
    row = table.iloc[0]
    assert row.Q_converged == pytest.approx(result.Q)
    assert row.Q_mesh_error == pytest.approx(first.Q / result.Q - 1) and "3 meshes" in row.mesh_error_note
    # a second run finds the meshes done and runs nothing
    again = study_module.run_study(study, tmp_path / "sweep", jobs=1, progress=False)
    assert again.Q_converged.iloc[0] == pytest.approx(result.Q, rel=1e-12)
    assert converged.load(case).runs[2].steps == finest.steps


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
