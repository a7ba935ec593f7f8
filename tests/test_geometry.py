"""Shapes, exact areas and the validation of silos and inserts (docs/model.md)."""

import math

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

from pysilo.geometry import GeometryError, Insert, Scene, Silo, _signed_area, cell_size

W = 9.375


@pytest.mark.parametrize(
    "shape, area",
    [
        ("diamond", W * W / 2),
        ("square", W * W),
        ("circle", math.pi * W * W / 4),
        ("triangle_up", 2 * W * W / 2),
        ("triangle_down", 2 * W * W / 2),
    ],
)
def test_default_sizes_and_exact_areas(shape, area):
    insert = Insert(shape=shape)
    assert insert.exact_area() == pytest.approx(area, rel=1e-14)
    outline = insert.outline()
    # the outline is counter-clockwise and encloses the exact area
    assert _signed_area(outline) == pytest.approx(area, rel=3e-5 if shape == "circle" else 1e-14)
    # The reference placement: centred on x = 75, top at y = 75
    x0, x1, y0, y1 = insert.bounds()
    assert (0.5 * (x0 + x1), y1) == pytest.approx((75.0, 75.0))
    assert outline[:, 1].max() == pytest.approx(75.0)


def test_triangle_orientation():
    up = Insert(shape="triangle_up").outline()
    down = Insert(shape="triangle_down").outline()
    assert up[np.argmax(up[:, 1]), 0] == pytest.approx(75.0)  # apex up, on the axis
    assert down[np.argmin(down[:, 1]), 0] == pytest.approx(75.0)  # apex down


def test_gap_places_the_lowest_point():
    insert = Insert(shape="diamond", width=20.0, height=20.0, top=None, gap=12.0)
    assert insert.bounds()[2] == pytest.approx(12.0)
    assert insert.bounds()[3] == pytest.approx(32.0)


def test_polygon_from_vertices_any_orientation():
    clockwise = ((0, 0), (0, 4), (3, 4), (3, 0))
    insert = Insert(shape="polygon", vertices=clockwise, top=80.0)
    assert insert.exact_area() == pytest.approx(12.0)
    assert _signed_area(insert.outline()) == pytest.approx(12.0)
    assert insert.size() == (3.0, 4.0)
    Scene(insert=insert).validate()


@pytest.mark.parametrize(
    "insert, message",
    [
        (Insert(shape="hexagon"), "insert.shape = 'hexagon' is unknown"),
        (Insert(shape="square", width=-2.0), "insert.width = -2.0 must be a positive number"),
        (Insert(shape="square", width=0.0), "insert.width = 0.0 must be a positive number"),
        (Insert(shape="square", x=3.0), "overlaps a side wall"),
        (Insert(shape="square", x=148.0), "overlaps a side wall"),
        (Insert(shape="square", top=5.0), "overlaps the orifice"),
        (Insert(shape="square", x=30.0, top=5.0), "overlaps the base"),
        (Insert(shape="square", top=140.0), "sits above the fill"),
        (Insert(shape="square", top=None, gap=None), "exactly one of insert.top and insert.gap"),
        (Insert(shape="polygon"), "needs insert.vertices"),
        (Insert(shape="polygon", vertices=((0, 0), (1, 1))), "at least 3"),
        (
            Insert(shape="polygon", vertices=((0, 0), (6, 0), (6, 4), (3, -2), (0, 4))),
            "cross; the outline must not intersect itself",
        ),
        (Insert(shape="square", vertices=((0, 0), (1, 0), (0, 1))), "only for shape 'polygon'"),
    ],
)
def test_bad_inserts_are_named(insert, message):
    with pytest.raises(GeometryError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Scene(insert=insert).validate()


@pytest.mark.parametrize(
    "silo, message",
    [
        (Silo(width=0.0), "silo.width = 0.0 must be a positive number"),
        (Silo(orifice=-1.0), "silo.orifice = -1.0"),
        (Silo(fill_height=160.0), "silo.fill_height = 160.0 must be below silo.height"),
        (Silo(orifice=200.0), "must be less than silo.width"),
        (Silo(hopper_angle=0.0), r"silo.hopper_angle = 0.0 must be a half-angle from the vertical in \(0, 90\]"),
        (Silo(hopper_angle=-30.0), r"silo.hopper_angle = -30.0 must be .* in \(0, 90\]"),
        (Silo(hopper_angle=120.0), r"silo.hopper_angle = 120.0 must be .* in \(0, 90\]"),
        (Silo(hopper_angle="steep"), r"silo.hopper_angle = 'steep' must be"),
        (Silo(hopper_angle=20.0), "puts the hopper's top at y = 193.182, at or above silo.fill_height = 135"),
    ],
)
def test_bad_silos_are_named(silo, message):
    with pytest.raises(GeometryError, match=message):
        Scene(silo=silo, insert=Insert(shape="none")).validate()


def test_resolution_needs_eight_cells_across_the_orifice():
    assert cell_size(Silo(), 128) == pytest.approx(150 / 128)
    with pytest.raises(GeometryError, match="resolution = 64 cells across puts 4.00 cells"):
        cell_size(Silo(), 64)
    with pytest.raises(GeometryError, match="positive whole number"):
        cell_size(Silo(), 0)


def test_hopper_walls_rise_from_the_orifice_to_the_side_walls():
    silo = Silo(hopper_angle=30.0)
    o0, o1 = silo.orifice_span
    assert silo.hopper_height == pytest.approx(o0 * math.sqrt(3))
    assert silo.base_height(np.array([0.0, o0, 75.0, o1, 150.0])) == pytest.approx(
        [silo.hopper_height, 0, 0, 0, silo.hopper_height]
    )
    assert silo.area == pytest.approx(150 * 150 - o0 * silo.hopper_height)
    # each solid's triangle holds its corner of the box, its sloped side on the wall
    for triangle, corner in zip(silo.hopper_outlines(), [(0.0, 0.0), (150.0, 0.0)]):
        assert MplPath(triangle).contains_point(corner)
        assert not MplPath(triangle).contains_point((75.0, 1.0))
        assert not MplPath(triangle).contains_point((corner[0], silo.hopper_height + 0.1))
    assert Silo().hopper_height == 0.0 and Silo().hopper_outlines() == []


def test_an_insert_through_a_hopper_wall_is_refused():
    # the square's lower left corner is below the 30 degree wall
    insert = Insert(shape="square", width=10.0, height=10.0, x=30.0, top=None, gap=60.0)
    with pytest.raises(GeometryError, match=r"insert reaches the hopper wall at \(25, 60\) .*hopper_angle = 30"):
        Scene(silo=Silo(hopper_angle=30.0), insert=insert).validate()
    Scene(silo=Silo(), insert=insert).validate()


def test_several_inserts_are_checked_against_each_other():
    left = Insert(shape="diamond", x=45.0)
    right = Insert(shape="circle", x=50.0, top=78.0)
    with pytest.raises(
        GeometryError, match=r"inserts\[1\] \(diamond at x = 45\) and inserts\[2\] \(circle at x = 50\) overlap"
    ):
        Scene(insert=left, more_inserts=(right,)).validate()
    # one inside the other: no edges cross, still an overlap
    big = Insert(shape="square", width=30.0, height=30.0, x=75.0, top=90.0)
    small = Insert(shape="circle", width=5.0, height=5.0, x=75.0, top=80.0)
    with pytest.raises(GeometryError, match="overlap"):
        Scene(insert=big, more_inserts=(small,)).validate()
    with pytest.raises(GeometryError, match="overlap"):
        Scene(insert=small, more_inserts=(big,)).validate()
    # a plus sign: edges cross, no corner inside the other
    bar = Insert(shape="square", width=20.0, height=2.0, x=75.0, top=81.0)
    post = Insert(shape="square", width=2.0, height=20.0, x=75.0, top=90.0)
    with pytest.raises(GeometryError, match="overlap"):
        Scene(insert=bar, more_inserts=(post,)).validate()
    # an insert of several that fails on its own is named by its place
    with pytest.raises(GeometryError, match=r"inserts\[2\]: insert spans x = .* overlaps a side wall"):
        Scene(insert=left, more_inserts=(Insert(shape="square", x=148.0),)).validate()
    with pytest.raises(GeometryError, match="shape 'none' cannot be one of several"):
        Scene(insert=left, more_inserts=(Insert(shape="none"),)).validate()
    apart = Scene(insert=left, more_inserts=(Insert(shape="square", x=105.0),))
    apart.validate()
    # the diamond's right corner (49.6875, 70.3125) to the square's left side at x = 100.3125
    assert apart.insert_gaps() == [(1, 2, pytest.approx(100.3125 - 49.6875))]
