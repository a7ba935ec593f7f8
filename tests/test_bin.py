"""The 3d bin: its keys and refusals, the mirror planes it is meshed to, its
block mesh and outlet patch, and a coarse discharge that keeps its grains."""

from __future__ import annotations

import numpy as np
import pytest

from pysilo import case, config, mesh, post, run, walls
from pysilo import results as results_module
from pysilo.config import ConfigError
from pysilo.fields import cell_centres, cell_volumes, function_object_table

#: A small bin: 24 x 24 across, 36 high, filled to 30, a square outlet of 8
#: (8 cells across at one cell a grain)
SMALL_BIN = {"geometry": "3d", "width": 24.0, "height": 36.0, "fill_height": 30.0, "orifice": 8.0}


def small_bin(**silo) -> dict:
    return {
        "silo": {**SMALL_BIN, **silo},
        "insert": {"shape": "none"},
        "mesh": {"cells_across": 24, "orifice_refinement": 0},
        "run": {"end_time": 12.0, "stop_tolerance": 0},
    }


@pytest.mark.parametrize(
    "silo, domain, share",
    [
        ({}, "quarter", 0.25),
        ({"outlet_x": 6.0}, "half", 0.5),  # off the width's middle: mirrored across the depth only
        ({"outlet_x": 6.0, "outlet_z": 6.0}, "full", 1.0),
        ({"outlet_depth": 16.0}, "quarter", 0.25),  # a centred slot
    ],
)
def test_a_bin_is_meshed_to_the_mirror_planes_it_has(silo, domain, share):
    configured = config.from_mapping(small_bin(**silo))
    assert configured.domain == domain and configured.domain_share == share
    full = config.from_mapping(
        {**small_bin(**silo), "mesh": {"cells_across": 24, "orifice_refinement": 0, "half": False}}
    )
    assert full.domain == "full" and full.domain_share == 1.0


@pytest.mark.parametrize(
    "settings, message",
    [
        (
            {"silo": {"depth": 10.0}},
            r"silo.depth = 10.0 applies to a 3d bin only \(silo.geometry = '3d'; got 'planar'\)",
        ),
        ({"silo": {**SMALL_BIN, "outlet_x": 22.0}}, r"silo.outlet_x = 22.0 puts the outlet from 18 to 26, outside"),
        ({"silo": {**SMALL_BIN, "hopper_angle": 60.0}}, r"silo.hopper_angle = 60: a 3d bin has a flat base"),
        ({"silo": SMALL_BIN, "insert": {"shape": "diamond"}}, r"insert.shape = 'diamond': a 3d bin takes no insert"),
        (
            {"silo": {**SMALL_BIN, "outlet_x": 6.5}, "insert": {"shape": "none"}, "mesh": {"cells_across": 24}},
            r"silo.outlet_x: the outlet's edge at 2.5 is 2.500 cells from the wall",
        ),
        (
            {"silo": SMALL_BIN, "insert": {"shape": "none"}, "mesh": {"cells_across": 24, "edge_refinement": 1}},
            r"mesh.edge_refinement = 1: a 3d bin is refined in boxes about its outlet",
        ),
        ({"silo": {"section": "circle"}}, r"silo.section = 'circle' applies to a 3d bin only"),
        ({"silo": {**SMALL_BIN, "section": "oval"}}, r"silo.section = 'oval' is unknown; allowed: rectangle, circle"),
        (
            {"silo": {**SMALL_BIN, "section": "circle", "outlet_x": 8.0}},
            r"silo.outlet_x = 8.0: a cylindrical bin \(silo.section = 'circle'\) has a centred circular outlet",
        ),
        (
            {"silo": {**SMALL_BIN, "section": "circle"}, "insert": {"shape": "none"}, "mesh": {"cells_across": 24}},
            r"mesh.orifice_refinement = 2, mesh.edge_refinement = 0: a cylindrical bin's O-grid",
        ),
    ],
)
def test_a_bin_refuses_what_it_cannot_be_before_anything_runs(settings, message):
    with pytest.raises(ConfigError, match=message):
        config.from_mapping(settings)


@pytest.mark.parametrize("half, share", [(None, 0.25), (False, 1.0)])
def test_a_cylindrical_bin_meshes_as_an_o_grid_with_a_circular_outlet(tmp_path, foam_env, half, share):
    settings = small_bin(section="circle")
    settings["mesh"] = {"cells_across": 24, "orifice_refinement": 0, "half": half}
    configured = config.from_mapping(settings)
    assert configured.domain_share == share
    folder = case.write_case(configured, tmp_path / "cylinder")
    quality = case.mesh_quality(configured, folder)
    # the arcs' points sit where the flat faces between them keep the exact areas
    assert quality.ok and quality.area_error < 1e-9
    areas = mesh.patch_areas(folder)
    assert areas["outlet"] == pytest.approx(share * np.pi * 4.0**2, rel=1e-9)
    assert ("axis" in areas and "midplane" in areas) == (share == 0.25)
    volumes = cell_volumes(folder)
    assert volumes.sum() / share == pytest.approx(np.pi * 12.0**2 * 36, rel=1e-9)


def test_the_ranks_split_the_longest_side_first():
    assert run.boxes(2, (12.0, 36.0, 12.0)) == [1, 2, 1]
    assert run.boxes(6, (24.0, 36.0, 24.0)) == [2, 3, 1]
    assert run.boxes(64, (75.0, 150.0, 75.0)) == [4, 8, 2]
    assert np.prod(run.boxes(12, (10.0, 10.0, 10.0))) == 12


def test_the_quarter_bin_meshes_with_its_outlet_a_patch_of_its_own(tmp_path, foam_env):
    configured = config.from_mapping({**small_bin(), "mesh": {"cells_across": 24, "orifice_refinement": 1}})
    folder = case.write_case(configured, tmp_path / "bin")
    quality = case.mesh_quality(configured, folder)
    assert quality.ok and quality.area_error < 1e-9
    areas = mesh.patch_areas(folder)
    # the quarter's share of the 8 x 8 outlet, its two mirror planes, and the walls
    assert areas["outlet"] == pytest.approx(16.0, rel=1e-9)
    assert areas["axis"] == pytest.approx(12 * 36, rel=1e-9) and areas["midplane"] == pytest.approx(12 * 36, rel=1e-9)
    assert areas["walls"] == pytest.approx(2 * 12 * 36 + 12 * 12 - 16, rel=1e-9)
    # one level about the outlet: its box's cells are split in all three directions
    centres, volumes = cell_centres(folder), cell_volumes(folder)
    assert volumes.min() == pytest.approx(1 / 8) and volumes.max() == pytest.approx(1.0)
    fine = volumes < 0.5
    assert centres[fine, 1].max() < 16.0 and centres[fine, 0].min() > 16 - 12 - 1e-9


def test_a_coarse_quarter_bin_drains_through_its_outlet_and_keeps_its_grains(tmp_path, foam_env):
    configured = config.from_mapping(small_bin())
    folder = case.write_case(configured, tmp_path / "bin")
    record = run.run_case(folder, progress=False)
    results = post.post_process(folder, record)
    volume = function_object_table(folder, "grainVolume")
    outflow = function_object_table(folder, "outflow")
    lost = volume[0, 1] - volume[-1, 1]
    drained = np.trapezoid(np.interp(volume[:, 0], outflow[:, 0], outflow[:, 1]), volume[:, 0])
    assert lost > 0.05 * volume[0, 1]
    assert drained == pytest.approx(lost, rel=0.005)
    # the whole bin's fill: 24 x 24 x 30, from the quarter
    assert volume[0, 1] / configured.domain_share == pytest.approx(24 * 24 * 30, rel=1e-9)
    # Q, the whole bin's volume rate: measured 107.5 on this mesh to t = 15 (the full domain: see docs/bin.md)
    assert results.flow_rate.Q == pytest.approx(107.5, rel=0.05)
    assert 0.0 < results.static_fraction.total < 0.3
    assert (folder / "pictures" / "velocity.png").stat().st_size > 5000
    assert (folder / "pictures" / "static_3d.png").stat().st_size > 5000
    # the walls' normal stress: the quarter's two walls stand for their mirror images, the four alike
    # by the bin's symmetry; largest at the base, below the fill's weight (rho_bulk g H = 18)
    stress = results.wall_stress
    assert set(stress) == {"left", "right", "front", "back"} and stress["right"] == stress["left"]
    left, front = np.array(stress["left"]), np.array(stress["front"])
    assert len(left) == 36 and left[:, 1] == pytest.approx(front[:, 1], rel=0.02, abs=0.05)
    peak, height = walls.largest(stress)["left"]
    assert height == pytest.approx(0.5) and 0.3 * 18.0 < peak < 18.0
    assert walls.largest(results_module.load(folder).wall_stress) == walls.largest(stress)


@pytest.mark.slow
def test_an_eccentric_outlet_unloads_the_wall_it_lies_against(tmp_path, foam_env):
    """The outlet against the left wall: the half domain, mirrored across the
    depth; the left wall's stress near the base falls well below the right's
    (measured 1.9 against 13.3 at t = 15, the right at the base)."""
    configured = config.from_mapping({**small_bin(outlet_x=4.0), "run": {"end_time": 15.0, "stop_tolerance": 0}})
    assert configured.domain == "half" and configured.symmetry_planes == ("z",)
    folder = case.write_case(configured, tmp_path / "eccentric")
    results = post.post_process(folder, run.run_case(folder, progress=False))
    peaks = walls.largest(results.wall_stress)
    assert peaks["left"][0] < 0.3 * peaks["right"][0] and peaks["right"][1] == pytest.approx(0.5)
    assert results.wall_stress["front"] == results.wall_stress["back"]
    # it discharges faster than the centred outlet (measured 140 against 107.5)
    assert results.flow_rate.Q > 1.15 * 107.5


def test_a_study_runs_3d_bins_and_tabulates_them(tmp_path, foam_env):
    """A study's grid over a 3d key: the centred outlet (the quarter) and one
    against a wall (the half), each case's Q and wall stress in the table."""
    import yaml

    from pysilo import study as study_module

    base = {**small_bin(), "run": {"end_time": 10.0, "stop_tolerance": 0}}
    file = tmp_path / "bins.yaml"
    file.write_text(yaml.safe_dump({"name": "bins", "base": base, "grid": {"silo.outlet_x": [12.0, 4.0]}}))
    table = study_module.run_study(study_module.load_study(str(file)), tmp_path / "sweep", jobs=2, progress=False)
    assert list(table.status) == ["completed", "completed"]
    centred, against = table.iloc[0], table.iloc[1]
    assert centred.cells == 5184 and against.cells == 2 * 5184
    # against the wall it discharges faster (measured 140 against 107.5 to t = 15)
    assert against.Q > 1.1 * centred.Q
    assert centred.mesh_error_note.startswith("a 3d bin's mesh error is not estimated")
