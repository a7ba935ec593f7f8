"""Mesh, run and post-process real (coarse) silo cases, and resume one.

A narrow silo (46.875 d wide, the reference orifice on 8 cells, fill 50 d)
keeps each run to seconds; its physics is the reference silo's.
"""

import json

import numpy as np
import pytest
from solver_cases import NARROW_SILO

import pysilo
from pysilo import case, config, post, run
from pysilo import results as results_module

SMALL = {
    "silo": dict(NARROW_SILO),
    "mesh": {"cells_across": 40},
    "run": {"end_time": 30.0},
}
#: the narrow silo without the default orifice boxes, which would cover most
#: of its width: the resumed and half-domain checks were measured on it
UNIFORM = {"cells_across": 40, "orifice_refinement": 0}


def small(shape: str, mesh: dict | None = None) -> config.RunConfig:
    return config.from_mapping({**SMALL, "insert": {"shape": shape, "top": 35.0}, "mesh": mesh or SMALL["mesh"]})


@pytest.mark.slow
@pytest.mark.parametrize("shape", ["diamond", "triangle_up"])
def test_two_shapes_end_to_end(tmp_path, foam_env, shape):
    folder = case.write_case(small(shape), tmp_path / shape)
    record = run.run_case(folder, progress=False)
    assert record.status == "completed" and record.reached_time == pytest.approx(30.0)
    results = post.post_process(folder, record)
    q = results.flow_rate
    # the reference silo's default mesh at the orifice (Q 30.4 without an insert)
    assert q.Q == pytest.approx(30.4, rel=0.05)
    assert q.halves_difference < 0.05  # steady over the fit window
    assert q.window[1] - q.window[0] > 5.0
    s = results.static_fraction
    for share in (s.total, s.above_insert, s.rest):
        assert 0.0 <= share <= 1.0
    for picture in results.pictures:
        assert (folder / picture).stat().st_size > 10_000
    saved = json.loads((folder / "results.json").read_text())
    assert saved["flow_rate"]["Q"] == pytest.approx(q.Q)
    assert saved["config"]["insert"]["shape"] == shape
    assert results_module.load(folder) == results
    print(f"{shape}: Q = {q.Q:.3f} +- {q.uncertainty:.3f}, static {s.total:.3f}")


def test_interrupted_run_resumes(tmp_path, foam_env, interrupt_at):
    folder = case.write_case(small("diamond", UNIFORM), tmp_path / "resumed")
    first = run.run_case(folder, progress=False, stop_when=interrupt_at(10.0))
    assert first.status == "interrupted"
    assert 10.0 <= first.reached_time < 10.1
    with pytest.raises(FileExistsError, match="--resume"):
        run.run_case(folder, progress=False)
    second = run.run_case(folder, progress=False, resume=True)
    assert second.status == "completed"
    # the record counts the steps the solver made after the interruption too
    assert second.start_time == pytest.approx(first.reached_time, abs=1e-6)
    t, mass = post.grain_mass_history(folder, 0.6)
    assert t[-1] == pytest.approx(30.0)
    assert np.all(np.diff(t) > 0)  # no duplicated or lost samples
    assert np.max(np.diff(t)) < 0.1
    # the mass is continuous across the restart
    assert np.max(np.abs(np.diff(mass))) < 0.05 * np.mean(np.abs(np.diff(mass))) + 1.0


def test_half_domain_gives_the_full_domains_flow_rate(tmp_path, foam_env):
    narrow = {
        "silo": dict(NARROW_SILO),
        "insert": {"shape": "none"},
        "mesh": UNIFORM,
        "run": {"end_time": 25.0},
    }
    results = {}
    for name, half in (("full", False), ("half", True)):
        settings = {**narrow, "mesh": {**narrow["mesh"], "half": half}}
        folder = case.write_case(config.from_mapping(settings), tmp_path / name)
        record = run.run_case(folder, progress=False)
        results[name] = post.post_process(folder, record)
    full, half = results["full"], results["half"]
    assert half.cells * 2 == full.cells
    print(
        "half domain, narrow silo: Q %.4f against %.4f (%+.2f%%), static %.4f against %.4f"
        % (
            half.flow_rate.Q,
            full.flow_rate.Q,
            100 * (half.flow_rate.Q / full.flow_rate.Q - 1),
            half.static_fraction.total,
            full.static_fraction.total,
        )
    )
    assert half.flow_rate.Q == pytest.approx(full.flow_rate.Q, rel=0.01)


@pytest.mark.parametrize(
    "insert, message",
    [
        ({"shape": "diamond", "x": 70.0}, "off the axis"),
        ({"shape": "polygon", "vertices": [[70, 40], [80, 40], [80, 45], [70, 50]]}, "not symmetric"),
    ],
)
def test_half_domain_refuses_an_asymmetric_scene(insert, message):
    with pytest.raises(config.ConfigError, match=message):
        config.from_mapping({"insert": insert, "mesh": {"half": True}})


@pytest.mark.parametrize(
    "insert, mesh, domain",
    [
        ({"shape": "diamond"}, {}, "half"),  # the default scene
        ({"shape": "none"}, {}, "half"),
        ({"shape": "triangle_up"}, {}, "half"),
        ({"shape": "diamond", "x": 70.0}, {}, "full"),  # off the axis
        ({"shape": "polygon", "vertices": [[70, 40], [80, 40], [80, 45], [70, 50]]}, {}, "full"),
        ({"shape": "diamond"}, {"half": False}, "full"),  # asked for
    ],
)
def test_the_domain_is_chosen_from_the_scene(insert, mesh, domain):
    chosen = config.from_mapping({"insert": insert, "mesh": mesh})
    assert chosen.domain == domain
    # every model follows the scene (docs/configuration.md: the dilatancy's and both's Q
    # on the half domain are those of the full one)
    for model in ("dilatancy", "nonlocal", "both"):
        assert config.from_mapping({"insert": insert, "mesh": mesh, "run": {"model": model}}).domain == domain
    # the saved configuration keeps the choice, so a resumed run meshes alike
    assert config.from_mapping(chosen.to_mapping()).mesh.half is (domain == "half")


@pytest.mark.slow
def test_default_diamond_on_the_half_domain_matches_the_full_domain(tmp_path, foam_env):
    """The default case, run to t = 40: Q within 0.1% and the static fraction
    within 0.002 of the full domain's (measured: -0.09%, 0.0158 both)."""
    results = {}
    for half in (True, False):
        settings = {"run": {"end_time": 40.0, "stop_tolerance": 0.0}, "mesh": {"half": half}}
        silo = pysilo.run_silo(config.from_mapping(settings), tmp_path / str(half), progress=False)
        results[half] = silo.results
    half, full = results[True], results[False]
    assert half.config.domain == "half" and full.config.domain == "full"
    print(
        f"\ndefault diamond to t = 40: Q {half.flow_rate.Q:.4f} half, {full.flow_rate.Q:.4f} full "
        f"({half.flow_rate.Q / full.flow_rate.Q - 1:+.3%}); static {half.static_fraction.total:.4f}, "
        f"{full.static_fraction.total:.4f}"
    )
    assert half.flow_rate.Q == pytest.approx(full.flow_rate.Q, rel=1e-3)
    assert abs(half.static_fraction.total - full.static_fraction.total) < 0.002
    assert abs(half.static_fraction.above_insert - full.static_fraction.above_insert) < 0.002


def test_the_static_regions_above_several_inserts_are_split_at_the_nearest_insert():
    from pysilo.post import above_insert_regions

    c = config.from_mapping(
        {"inserts": [{"shape": "diamond", "x": 45, "top": 80}, {"shape": "square", "x": 115, "top": 60}]}
    )
    x, y = np.meshgrid(np.arange(0.5, 150, 1.0), np.arange(0.5, 150, 1.0))
    centres = np.column_stack([x.ravel(), y.ravel()])
    first, second = above_insert_regions(centres, c)
    assert not (first & second).any()
    # each within a quarter of the silo's width of its insert, above its top,
    # and nearer it in x than the other (the split at x = 80)
    assert centres[first, 0].min() == pytest.approx(8.5)  # |x - 45| < 37.5
    assert centres[first, 0].max() == pytest.approx(79.5)
    assert centres[second, 0].min() == pytest.approx(80.5)
    assert centres[second, 0].max() == pytest.approx(149.5)  # to the wall
    assert centres[first, 1].min() == pytest.approx(80.5) and centres[second, 1].min() == pytest.approx(60.5)
    # one insert: the model's region above the reference diamond
    (only,) = above_insert_regions(centres, config.from_mapping({}))
    assert centres[only, 0].min() == pytest.approx(38.5) and centres[only, 1].min() == pytest.approx(75.5)
