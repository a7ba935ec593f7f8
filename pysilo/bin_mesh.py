"""The mesh of a 3d bin: hexahedral blocks of uniform cubic cells whose
faces meet the outlet's edges, so that the outlet is a patch of its own;
ended at the mirror planes the scene has (a quarter or a half of the bin),
and refined in nested boxes about the outlet as the planar silo is."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .geometry import GeometryError, Scene, cell_size
from .mesh import MeshSettings

#: The patch each mirror plane becomes (type symmetry in the fields)
MIRROR_PATCHES = {"x": "axis", "z": "midplane"}


@dataclass(frozen=True)
class Block:
    vertices: tuple[int, ...]
    cells: tuple[int, int, int]


def _breaks(name: str, span: tuple[float, float], extent: float, dx: float, mirrored: bool) -> list[float]:
    """The block boundaries along one axis: the walls and the outlet's edges
    (up to the mirror plane at the middle where `mirrored`), each on a cell face."""
    end = 0.5 * extent if mirrored else extent
    breaks = sorted({0.0, end, *(min(edge, end) for edge in span)})
    for value in breaks:
        if abs(round(value / dx) * dx - value) > 1e-6 * dx:
            raise GeometryError(
                f"{name}: the outlet's edge at {value:g} is {value / dx:.3f} cells from the wall at resolution "
                f"{dx:g}; choose a resolution (mesh.cells_across) or an outlet that puts it on a cell face"
            )
    return breaks


def bin_values(scene: Scene, settings: MeshSettings, symmetry: tuple[str, ...]) -> dict[str, object]:
    """Template values of a 3d bin's blockMesh (vertices, blocks, patches)
    and of the refinement about its outlet."""
    silo = scene.silo
    if settings.edge_refinement:
        raise GeometryError(
            f"mesh.edge_refinement = {settings.edge_refinement}: a 3d bin is refined in boxes about its outlet "
            "(mesh.orifice_refinement) only in this version; set it to 0"
        )
    dx = cell_size(silo, settings.cells_across)
    xs = _breaks("silo.outlet_x", silo.outlet_x_span, silo.width, dx, "x" in symmetry)
    zs = _breaks("silo.outlet_z", silo.outlet_z_span, silo.bin_depth, dx, "z" in symmetry)
    n_y = round(silo.height / dx)
    height = n_y * dx
    vertices = [(x, y, z) for z in zs for y in (0.0, height) for x in xs]

    def vertex(i: int, j: int, k: int) -> int:
        return (k * 2 + j) * len(xs) + i

    blocks, faces = [], {"walls": [], "outlet": [], "atmosphere": [], "axis": [], "midplane": []}
    (ox0, ox1), (oz0, oz1) = silo.outlet_x_span, silo.outlet_z_span
    for k in range(len(zs) - 1):
        for i in range(len(xs) - 1):
            corners = [vertex(i + a, j, k + c) for c, j, a in _HEX]
            cells = (round((xs[i + 1] - xs[i]) / dx), n_y, round((zs[k + 1] - zs[k]) / dx))
            blocks.append(Block(tuple(corners), cells))
            outlet = ox0 - 1e-9 <= xs[i] and xs[i + 1] <= ox1 + 1e-9 and oz0 - 1e-9 <= zs[k] and zs[k + 1] <= oz1 + 1e-9
            # outward orientation: base (-y), top (+y)
            faces["outlet" if outlet else "walls"].append(
                (vertex(i, 0, k), vertex(i + 1, 0, k), vertex(i + 1, 0, k + 1), vertex(i, 0, k + 1))
            )
            faces["atmosphere"].append(
                (vertex(i, 1, k), vertex(i, 1, k + 1), vertex(i + 1, 1, k + 1), vertex(i + 1, 1, k))
            )
    last_x, last_z = len(xs) - 1, len(zs) - 1
    for k in range(len(zs) - 1):
        faces["walls"].append((vertex(0, 0, k), vertex(0, 0, k + 1), vertex(0, 1, k + 1), vertex(0, 1, k)))
        faces["axis" if "x" in symmetry else "walls"].append(
            (vertex(last_x, 0, k), vertex(last_x, 1, k), vertex(last_x, 1, k + 1), vertex(last_x, 0, k + 1))
        )
    for i in range(len(xs) - 1):
        faces["walls"].append((vertex(i, 0, 0), vertex(i, 1, 0), vertex(i + 1, 1, 0), vertex(i + 1, 0, 0)))
        faces["midplane" if "z" in symmetry else "walls"].append(
            (vertex(i, 0, last_z), vertex(i + 1, 0, last_z), vertex(i + 1, 1, last_z), vertex(i, 1, last_z))
        )
    levels = settings.orifice_refinement
    boxes = [
        [
            (
                ox0 - (levels - level + 0.5) * silo.orifice,
                ox1 + (levels - level + 0.5) * silo.orifice,
                -1.0,
                2 * (1 + levels - level) * silo.orifice,
                oz0 - (levels - level + 0.5) * silo.orifice,
                oz1 + (levels - level + 0.5) * silo.orifice,
            )
        ]
        for level in range(1, levels + 1)
    ]
    return {
        "bin": True,
        "width": xs[-1],
        "depth": zs[-1],
        "arcs": [],
        "orifice_levels": levels,
        "bin_boxes": boxes,
        "thickness": silo.bin_depth,
        **_blocks(vertices, blocks, faces, symmetry, height, n_y),
    }


def cylinder_values(scene: Scene, settings: MeshSettings, symmetry: tuple[str, ...]) -> dict[str, object]:
    """Template values of a cylindrical bin's blockMesh: an O-grid about
    its axis (a square core and two rings, the inner ending at the circular
    outlet, the outer at the wall), in each quarter the mesh holds."""
    silo = scene.silo
    if settings.edge_refinement or settings.orifice_refinement:
        raise GeometryError(
            f"mesh.orifice_refinement = {settings.orifice_refinement}, mesh.edge_refinement = "
            f"{settings.edge_refinement}: a cylindrical bin's O-grid is fine at its outlet already; set both to 0"
        )
    dx = cell_size(silo, settings.cells_across)
    radius, outlet = 0.5 * silo.width, 0.5 * silo.orifice
    core = 0.5 * outlet
    # cells of about dx: along the outlet's quarter arc (wider along the
    # wall's, by radius / outlet) and across the rings. Cells much flatter
    # than that (an arc as finely divided at the outlet as at the wall, the
    # layers dx high) held the grains back: the flow through the outlet
    # crept at a twentieth of the wedge's rate
    around = max(2, round(0.25 * math.pi * outlet / dx))
    inner = max(2, round((outlet - core) / dx))
    outer = max(2, round((radius - outlet) / dx))
    # the cells' faces are flat between the arcs' points, 8 around of them
    # to the circle: the points lie on circles that give the polygons the
    # outlet's and the bin's exact areas
    segment = 2 * math.pi / (8 * around)
    stretch = math.sqrt(segment / math.sin(segment))
    radius, outlet = radius * stretch, outlet * stretch
    n_y = round(silo.height / dx)
    height = n_y * dx
    centre = (0.5 * silo.width, 0.5 * silo.width)
    diagonal = 1 / math.sqrt(2)
    # one quarter, the one towards -x and -z, as 2d points about the centre
    points = {
        "O": (0.0, 0.0), "A": (-core, 0.0), "B": (-core, -core), "C": (0.0, -core),
        "P1": (-outlet, 0.0), "P2": (-outlet * diagonal, -outlet * diagonal), "P3": (0.0, -outlet),
        "Q1": (-radius, 0.0), "Q2": (-radius * diagonal, -radius * diagonal), "Q3": (0.0, -radius),
    }  # fmt: skip
    quads = (  # corners, cells along the first side and the last, base patch
        (("O", "A", "B", "C"), around, around, "outlet"),
        (("A", "P1", "P2", "B"), inner, around, "outlet"),
        (("C", "B", "P2", "P3"), around, inner, "outlet"),
        (("P1", "Q1", "Q2", "P2"), outer, around, "walls"),
        (("P3", "P2", "Q2", "Q3"), around, outer, "walls"),
    )
    arcs = ((("P1", "P2"), outlet), (("P2", "P3"), outlet), (("Q1", "Q2"), radius), (("Q2", "Q3"), radius))
    quarters = [0] if symmetry == ("x", "z") else [0, 1, 2, 3]
    index: dict[tuple[float, float, float], int] = {}
    vertices: list[tuple[float, float, float]] = []

    def vertex(u: float, w: float, y: float) -> int:
        key = (round(u, 9), round(y, 9), round(w, 9))
        if key not in index:
            index[key] = len(vertices)
            vertices.append((centre[0] + u, y, centre[1] + w))
        return index[key]

    def turned(name: str, quarter: int) -> tuple[float, float]:
        u, w = points[name]
        for _ in range(quarter):
            u, w = -w, u
        return u, w

    blocks, edges = [], {}
    faces: dict[str, list[tuple[int, ...]]] = {"walls": [], "outlet": [], "atmosphere": [], "axis": [], "midplane": []}
    for quarter in quarters:
        for names, first, last, base in quads:
            corners = [turned(n, quarter) for n in names]
            (u0, w0), (u1, w1), (u3, w3) = corners[0], corners[1], corners[3]
            # right-handed with y up: (p1 - p0) x (p3 - p0) along +y
            if (w1 - w0) * (u3 - u0) - (u1 - u0) * (w3 - w0) < 0:
                corners, first, last = [corners[0], corners[3], corners[2], corners[1]], last, first
            bottom = [vertex(u, w, 0.0) for u, w in corners]
            top = [vertex(u, w, height) for u, w in corners]
            blocks.append(Block((*bottom, *top), (first, last, n_y)))
            faces[base].append(tuple(reversed(bottom)))
            faces["atmosphere"].append(tuple(top))
        for (a, b), r in arcs:
            (ua, wa), (ub, wb) = turned(a, quarter), turned(b, quarter)
            # the arc's middle: half way round from a to b, on the circle
            length = math.hypot(ua + ub, wa + wb)
            mu, mw = r * (ua + ub) / length, r * (wa + wb) / length
            for y in (0.0, height):
                edges[(vertex(ua, wa, y), vertex(ub, wb, y))] = (centre[0] + mu, y, centre[1] + mw)
            if r == radius:  # outward: the wall's arcs run clockwise about +y
                faces["walls"].append(
                    (vertex(ua, wa, 0.0), vertex(ua, wa, height), vertex(ub, wb, height), vertex(ub, wb, 0.0))
                )
    if quarters == [0]:
        # the quarter's two cut planes, each face outward
        for a, b in zip(("O", "A", "P1"), ("A", "P1", "Q1")):
            (ua, wa), (ub, wb) = points[a], points[b]
            faces["midplane"].append(
                (vertex(ua, wa, 0.0), vertex(ua, wa, height), vertex(ub, wb, height), vertex(ub, wb, 0.0))
            )
        for a, b in zip(("O", "C", "P3"), ("C", "P3", "Q3")):
            (ua, wa), (ub, wb) = points[a], points[b]
            faces["axis"].append(
                (vertex(ua, wa, 0.0), vertex(ub, wb, 0.0), vertex(ub, wb, height), vertex(ua, wa, height))
            )
    return {
        "bin": True,
        "width": silo.width,
        "depth": silo.width,
        "arcs": [(a, b, middle) for (a, b), middle in edges.items()],
        "orifice_levels": 0,
        "bin_boxes": [],
        "thickness": silo.width,
        **_blocks(vertices, blocks, faces, symmetry, height, n_y),
    }


def _blocks(
    vertices: list, blocks: list[Block], faces: dict[str, list], symmetry: tuple[str, ...], height: float, n_y: int
) -> dict[str, object]:
    """The template values every 3d bin's blockMesh shares: its blocks and
    patches, and the planar silo's switches all off."""
    return {
        "height": height,
        "vertices": vertices,
        "blocks": blocks,
        "patches": {name: f for name, f in faces.items() if f},
        "mirror_patches": [MIRROR_PATCHES[plane] for plane in symmetry],
        "cut": False,
        "extrude": False,
        "axisymmetric": False,
        "insert": False,
        "hopper": False,
        "half": bool(symmetry),
        "n_y": n_y,
    }


#: A block's corners as (k, j, i) offsets in OpenFOAM's hex order: the face at
#: the lower z counter-clockwise in x and y, then the same at the upper z
_HEX = ((0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0), (1, 0, 0), (1, 0, 1), (1, 1, 1), (1, 1, 0))
