"""Silo meshes: checkMesh passes, each insert's area within 1%, orifice exact."""

import numpy as np
import pytest
from foamlib import FoamFile
from matplotlib.path import Path

from pysilo import case, config, mesh
from pysilo.fields import cell_centres


@pytest.mark.parametrize("shape", ["none", "diamond", "square", "circle", "triangle_up", "triangle_down"])
def test_mesh_of_each_shape(tmp_path, foam_env, shape):
    c = config.from_mapping({"insert": {"shape": shape}, "mesh": {"cells_across": 128}})
    folder = case.write_case(c, tmp_path / shape)
    quality = case.mesh_quality(c, folder)
    assert quality.ok
    assert quality.insert_area_error < 0.01
    centres = cell_centres(folder)
    assert np.ptp(centres[:, 2]) < 1e-9  # one cell thick: a 2D mesh
    if shape != "none":
        # the insert is a hole: no cell centre in its core (the outline
        # shrunk to 70% about its centroid), and cells all around it
        outline = c.scene.insert.outline()
        centroid = outline.mean(axis=0)
        core = Path(centroid + 0.7 * (outline - centroid))
        assert not core.contains_points(centres[:, :2]).any()
        ring = Path(centroid + 1.3 * (outline - centroid))
        assert ring.contains_points(centres[:, :2]).sum() > 10


def test_polygon_insert(tmp_path, foam_env):
    # an L-shaped (non-convex) insert
    vertices = [[0, 0], [12, 0], [12, 4], [4, 4], [4, 10], [0, 10]]
    c = config.from_mapping({"insert": {"shape": "polygon", "vertices": vertices, "top": 90}})
    folder = case.write_case(c, tmp_path / "L")
    quality = case.mesh_quality(c, folder)
    assert quality.ok
    assert quality.insert_area == pytest.approx(12 * 4 + 4 * 6, rel=0.01)


def test_existing_case_is_kept_without_force(tmp_path, foam_env):
    c = config.from_mapping({"insert": {"shape": "none"}})
    folder = case.write_case(c, tmp_path / "c")
    marker = folder / "marker"
    marker.write_text("results")
    with pytest.raises(FileExistsError, match="--force"):
        case.write_case(c, folder)
    assert marker.exists()
    case.write_case(c, folder, force=True)
    assert not marker.exists()


def test_every_rendered_dictionary_parses(tmp_path, foam_env):
    from pysilo import foam

    c = config.from_mapping({"insert": {"shape": "circle"}})
    folder = case.write_case(c, tmp_path / "circle")
    files = [
        p
        for sub in ("system", "constant", "0.orig")
        for p in sorted((folder / sub).iterdir())
        if p.is_file() and p.suffix not in (".stl",) and p.name not in ("C", "V")
    ]
    assert len(files) >= 12
    for path in files:
        foam.run(["foamDictionary", "-keywords", str(path)], folder, log_name="foamDictionary")


@pytest.mark.parametrize("shape", ["none", "diamond"])
def test_orifice_refinement_halves_the_cells_in_nested_boxes(tmp_path, foam_env, shape):
    settings = {"insert": {"shape": shape}, "mesh": {"half": True}}  # the default: 2 levels
    folder = case.write_case(config.from_mapping(settings), tmp_path / "refined")
    quality = case.mesh_quality(config.from_mapping(settings), folder)
    assert quality.ok
    assert quality.insert_area_error < 1e-3
    uniform = config.from_mapping({**settings, "mesh": {"half": True, "orifice_refinement": 0}})
    coarse = case.write_case(uniform, tmp_path / "coarse")
    added = quality.cells - case.mesh_quality(uniform, coarse).cells
    # each level splits 16 x 32 cells of its own size into four (half domain, 128 across)
    assert added == 2 * 3 * 16 * 32
    # the half orifice's 4 cells, split twice: 16 faces of a quarter cell
    boundary = (folder / "constant" / "polyMesh" / "boundary").read_text()
    outlet = boundary[boundary.index("outlet") :]
    assert int(outlet.split("nFaces")[1].split(";")[0]) == 16


def test_orifice_refinement_is_bounded():
    with pytest.raises(config.ConfigError, match="mesh.orifice_refinement = 5 must be a whole number from 0 to 3"):
        config.from_mapping({"mesh": {"orifice_refinement": 5}})


def test_edge_refinement_splits_squares_around_the_orifice_edge(tmp_path, foam_env):
    base = {"insert": {"shape": "none"}, "mesh": {"half": True}}
    edges = {"insert": {"shape": "none"}, "mesh": {"half": True, "edge_refinement": 2}}
    plain = case.mesh_quality(config.from_mapping(base), case.write_case(config.from_mapping(base), tmp_path / "a"))
    folder = case.write_case(config.from_mapping(edges), tmp_path / "b")
    quality = case.mesh_quality(config.from_mapping(edges), folder)
    assert quality.ok
    # each edge level splits a square of W/2**(k+1) either side of the edge
    # and as high: 16 x 8 cells of its own size into four, whatever k
    assert quality.cells - plain.cells == 2 * 3 * 16 * 8
    centres = cell_centres(folder)[:, :2]
    edge = 75.0 - 9.375 / 2
    dx = 150.0 / 128
    outlet = (folder / "constant" / "polyMesh" / "boundary").read_text()
    outlet = outlet[outlet.index("outlet") :]
    # the half orifice (4 cells of dx): 8 faces of dx/4 by the axis, 8 of
    # dx/8 within W/4 of the edge, 16 of dx/16 within W/8 of it
    assert int(outlet.split("nFaces")[1].split(";")[0]) == 8 + 8 + 16
    nearest = centres[np.argmin(np.hypot(centres[:, 0] - edge, centres[:, 1]))]
    assert nearest[1] == pytest.approx(dx / 32, rel=1e-6)


def test_edge_refinement_needs_the_orifice_boxes():
    with pytest.raises(config.ConfigError, match="mesh.edge_refinement = 1 needs mesh.orifice_refinement >= 1"):
        config.from_mapping({"mesh": {"orifice_refinement": 0, "edge_refinement": 1}})
    with pytest.raises(config.ConfigError, match="mesh.edge_refinement = 9 must be a whole number from 0 to 4"):
        config.from_mapping({"mesh": {"edge_refinement": 9}})


def test_an_insert_in_the_orifice_refinement_meshes_without_slivers(tmp_path, foam_env):
    # measured: when refineMesh split this low diamond's snapped cells after
    # snappyHexMesh, one came out with a negative volume (the solver stopped
    # at its first step) and the 17.5-wide one at gap 2.34 with slivers of 0.002
    # of the largest cell's volume at 69 degrees, on which its step collapsed
    # at t = 0.26; refined before the snap, the finest cells are 1/16 of the
    # largest and the cut ones no smaller than about half of that (measured
    # 0.030, at most 41 degrees)
    low = config.from_mapping(
        {"insert": {"shape": "diamond", "width": 17.271043881316174, "top": None, "gap": 5.703795498518836}}
    )
    assert mesh.insert_meets_refinement(low.scene, low.mesh)
    folder = case.write_case(low, tmp_path / "low")
    quality = case.mesh_quality(low, folder)
    assert quality.ok
    assert quality.max_non_orthogonality < 50.0
    assert quality.min_volume_ratio > 0.02
    assert quality.insert_area_error < 1e-3


def test_an_unusable_mesh_is_refused_before_the_run(tmp_path, monkeypatch):
    from pysilo.geometry import GeometryError

    low = config.from_mapping({"insert": {"shape": "diamond", "width": 17.3, "top": None, "gap": 5.7}})
    log = tmp_path / "log.checkMesh"
    log.write_text(
        " ***Zero or negative cell volume detected.  Minimum negative volume: -0.0002,"
        " Number of negative volume cells: 1\n"
    )
    monkeypatch.setattr(mesh.foam, "run", lambda *args, **kwargs: log)
    refused = r"unusable \(Zero or negative cell volume.*width 17.3.*orifice_refinement = 2"
    with pytest.raises(GeometryError, match=refused):
        mesh.refuse_unusable_mesh(tmp_path, low.scene, low.mesh)
    # an insert clear of the orifice's boxes is not checked again
    high = config.from_mapping({"insert": {"shape": "diamond", "top": None, "gap": 60.0}})
    assert not mesh.insert_meets_refinement(high.scene, high.mesh)
    mesh.refuse_unusable_mesh(tmp_path, high.scene, high.mesh)


@pytest.mark.parametrize("angle, shape", [(30.0, "none"), (60.0, "diamond")])
def test_hopper_walls_are_cut_exactly_and_leave_the_orifice_exact(tmp_path, foam_env, angle, shape):
    c = config.from_mapping({"silo": {"hopper_angle": angle}, "insert": {"shape": shape}})
    folder = case.write_case(c, tmp_path / f"hopper-{angle:g}")
    quality = case.mesh_quality(c, folder)
    assert quality.ok
    assert quality.max_non_orthogonality < 30
    silo = c.scene.silo
    # the half domain: the cells' area is the half silo's less its hopper and insert
    assert quality.area_error < 1e-6
    if shape != "none":
        assert quality.insert_area_error < 1e-3
    areas = mesh.patch_areas(folder)
    thickness = float(np.ptp(np.asarray(FoamFile(folder / "constant" / "polyMesh" / "points")[None])[:, 2]))
    assert areas["outlet"] == pytest.approx(0.5 * silo.orifice * thickness, rel=1e-5)
    wall = np.hypot(silo.orifice_span[0], silo.hopper_height)
    assert areas["hopper"] == pytest.approx(wall * thickness, rel=1e-5)
    assert areas["walls"] == pytest.approx((c.scene.silo.height - silo.hopper_height) * thickness, rel=1e-5)
    # no cell below the hopper wall
    centres = cell_centres(folder)
    assert (centres[:, 1] > silo.base_height(centres[:, 0])).all()
    # the orifice's cells as fine as the flat silo's: the same outlet faces
    flat = config.from_mapping({"insert": {"shape": shape}})
    flat_folder = case.write_case(flat, tmp_path / "flat")
    assert _faces(folder, "outlet") == _faces(flat_folder, "outlet")


def _faces(folder, patch: str) -> int:
    boundary = (folder / "constant" / "polyMesh" / "boundary").read_text()
    return int(boundary[boundary.index(patch) :].split("nFaces")[1].split(";")[0])


def test_an_insert_near_a_hopper_wall_is_refused_before_meshing():
    # a square whose lower left corner is half a cell off the 45 degree wall
    dx = 150 / 128
    corner_x = 40.0
    wall = 75 - 9.375 / 2 - corner_x  # the wall's height there
    corner_y = wall + 0.5 * dx * np.sqrt(2)
    near = {"shape": "square", "width": 10, "height": 10, "x": corner_x + 5, "gap": corner_y}
    with pytest.raises(config.ConfigError, match="comes within 0.585937 of the hopper walls, less than one cell"):
        config.from_mapping({"silo": {"hopper_angle": 45.0}, "insert": near})
    config.from_mapping({"silo": {"hopper_angle": 45.0}, "insert": {**near, "gap": corner_y + 2 * dx}})


def test_two_inserts_mesh_on_the_half_domain_when_mirrored_and_on_the_full_otherwise(tmp_path, foam_env):
    pair = {"inserts": [{"shape": "diamond", "x": 45, "top": 80}, {"shape": "diamond", "x": 105, "top": 80}]}
    mixed = {"inserts": [{"shape": "diamond", "x": 45, "top": 80}, {"shape": "circle", "x": 105, "top": 60}]}
    for name, data, half in (("pair", pair, True), ("mixed", mixed, False)):
        c = config.from_mapping({**data, "silo": {"hopper_angle": 60.0}})
        assert c.mesh.half is half
        folder = case.write_case(c, tmp_path / name)
        quality = case.mesh_quality(c, folder)
        assert quality.ok
        assert quality.insert_area_error < 1e-3 and quality.area_error < 1e-5  # the circle: 3e-6
        share = 0.5 if half else 1.0
        assert mesh.patch_areas(folder)["outlet"] == pytest.approx(share * c.scene.silo.orifice, rel=1e-5)
        centres = cell_centres(folder)[:, :2]
        for insert in c.scene.inserts:
            outline = insert.outline()
            centroid = outline.mean(axis=0)
            inside = Path(centroid + 0.7 * (outline - centroid)).contains_points(centres).any()
            around = Path(centroid + 1.3 * (outline - centroid)).contains_points(centres).sum()
            if half and insert.x > c.scene.silo.axis:
                assert around == 0  # the mirrored insert is outside the half mesh
            else:
                assert not inside and around > 10


def test_an_unmirrored_insert_keeps_the_full_domain():
    one_side = {"inserts": [{"shape": "diamond", "x": 45, "top": 80}, {"shape": "diamond", "x": 75, "top": 80}]}
    assert config.from_mapping(one_side).mesh.half is False
    with pytest.raises(config.ConfigError, match="the diamond insert at x = 45 has no mirror image in the axis"):
        config.from_mapping({**one_side, "mesh": {"half": True}})
