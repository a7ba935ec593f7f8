"""From a scene to a 2D OpenFOAM mesh.

Route (chosen on measurements, docs/geometry.md): blockMesh
makes the silo in three block columns, so the orifice is an exact patch; with
an insert or hopper walls, snappyHexMesh cuts the insert and the solid under
each hopper wall (extruded STL prisms) out of a
one-cell-thick mesh of cubic cells, refined `refinement` levels next to it
and, before it snaps, in the orifice's boxes; extrudeMesh then rebuilds a
one-layer 2D mesh from the back face. That keeps
every edge through the thickness parallel to z (checkMesh passes) and
follows polygon outlines to within round-off. blockMesh + topoSet was
rejected for its staircase (up to 53% area error on triangles); gmsh for
its cost (37 to 80 s at 256 across); classy-blocks for needing a block
topology per shape, where `polygon` takes any outline.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated

import numpy as np
from foamlib import FoamFile
from numpy.typing import NDArray
from pydantic import StrictBool

from . import foam
from .fields import cell_volumes
from .geometry import WEDGE_ANGLE, GeometryError, Scene, cell_size, mirrored, turn
from .schema import Whole, key, section

MAX_EDGE_LEVELS = 4
#: The least gap between two inserts, in cells of the bulk: snappyHexMesh
#: refines `refinement` levels next to each, and a gap of fewer cells leaves
#: no unrefined, unsnapped cell between them
MIN_INSERT_GAP_CELLS = 3


@section
class MeshSettings:
    """The mesh of a silo: uniform cells across the width, refined next to
    the inserts, in nested boxes at the orifice and around its two edges."""

    cells_across: Annotated[int, Whole] = key(128, "uniform cells across the silo's width", ge=1)
    refinement: Annotated[int, Whole] = key(
        1, "levels of refinement next to the inserts (each halves the cell)", ge=0, le=4
    )
    half: StrictBool | None = key(
        None,
        "mesh only the left half, with a symmetry plane on the axis; Q, the static fractions and the pictures are "
        "the whole silo's either way",
        null="the half wherever the scene is its own mirror image and the orifice's cells split at the axis",
    )
    orifice_refinement: Annotated[int, Whole] = key(
        2,
        "levels in nested boxes at the orifice: level l covers (1 + L - l) orifice widths either side of the axis "
        "and twice that in height (at 128 across, 2 levels raise Q from 24.7 to 30.5 for 1.4 times the cells)",
        ge=0,
        le=3,
    )
    edge_refinement: Annotated[int, Whole] = key(
        0,
        "further levels in squares around the orifice's two edges, where the no-slip base meets the outflow: level "
        "k covers W / 2**(k + 1) either side of the edge; needs orifice_refinement >= 1",
        ge=0,
        le=MAX_EDGE_LEVELS,
    )

    def validate(self) -> None:
        """What relates the keys (each key's own range is checked on construction)."""
        if self.edge_refinement and not self.orifice_refinement:
            raise GeometryError(
                f"mesh.edge_refinement = {self.edge_refinement} needs mesh.orifice_refinement >= 1 "
                "(the edges' squares nest inside the orifice's boxes)"
            )


def mesh_values(scene: Scene, settings: MeshSettings) -> dict[str, object]:
    """Template values of the silo mesh (blockMesh, snappyHexMesh, extrudeMesh)."""
    scene.validate()
    settings.validate()
    silo = scene.silo
    dx = cell_size(silo, settings.cells_across)
    n_orifice = round(silo.orifice / dx)
    if abs(n_orifice * dx - silo.orifice) > 1e-6 * dx:
        raise GeometryError(
            f"resolution = {settings.cells_across}: the orifice ({silo.orifice:g}) is "
            f"{silo.orifice / dx:.3f} cells wide; choose a resolution that makes it whole"
        )
    n_side = settings.cells_across - n_orifice
    if n_side % 2:
        raise GeometryError(
            f"resolution = {settings.cells_across}: {n_side} cells beside the orifice do not "
            "split evenly between its two sides; choose a resolution of the other parity"
        )
    n_side //= 2
    if silo.axisymmetric and not settings.half:
        obstacle = half_domain_obstacle(scene, settings)
        raise GeometryError(
            "silo.geometry = 'axisymmetric' is meshed as a wedge of the half domain"
            + (
                f", and this scene cannot be halved: {obstacle} (an axisymmetric silo's inserts are bodies of "
                "revolution about its axis)"
                if obstacle
                else "; leave mesh.half unset or true"
            )
        )
    if settings.half:
        obstacle = half_domain_obstacle(scene, settings)
        if obstacle and silo.axisymmetric:
            raise GeometryError(
                f"silo.geometry = 'axisymmetric' revolves the half domain about the axis: {obstacle} "
                "(its inserts are bodies of revolution on the axis, or rings: mirrored pairs)"
            )
        if obstacle:
            raise GeometryError(f"mesh.half: {obstacle}")
        n_orifice //= 2
    n_y = round(silo.height / dx)
    values: dict[str, object] = {
        "width": silo.width,
        "half": bool(settings.half),
        "height": n_y * dx,
        "x1": n_side * dx,
        "x2": (n_side + n_orifice) * dx,
        "n_side": n_side,
        "n_orifice": n_orifice,
        "n_y": n_y,
        "thickness": dx if scene.cut else 1.0,
        "cut": scene.cut,
        # a wedge about the axis from the back face, else one plane layer
        "extrude": scene.cut or silo.axisymmetric,
        "axisymmetric": silo.axisymmetric,
        "bin": False,
        "wedge_angle": WEDGE_ANGLE,
        "axis_x": silo.axis,
        "insert": scene.has_insert,
        "hopper": silo.has_hopper,
        "refinement": settings.refinement,
        "orifice_levels": settings.orifice_refinement + settings.edge_refinement,  # boxes, then edges
        "orifice_boxes": orifice_boxes(scene, settings),
        "cells_between_levels": 3,
        "location_in_mesh": (0.4123 * dx, n_y * dx - 0.5871 * dx),
    }
    if scene.has_insert:
        clearance = scene.insert_clearance()
        if clearance < dx:
            base = "the hopper walls" if silo.has_hopper else "the base"
            which = "an insert" if scene.more_inserts else "the insert"
            raise GeometryError(
                f"{which} comes within {clearance:g} of {base}, less than one cell ({dx:g}): "
                "the gap would not be resolved; raise insert.gap or the resolution"
            )
    for i, j, gap in scene.insert_gaps():
        if gap < MIN_INSERT_GAP_CELLS * dx:
            raise GeometryError(
                f"inserts[{i}] and inserts[{j}] are {gap:g} apart, less than {MIN_INSERT_GAP_CELLS} cells "
                f"({MIN_INSERT_GAP_CELLS * dx:g} at resolution = {settings.cells_across}); move them apart "
                "or raise the resolution"
            )
    return values


def orifice_boxes(scene: Scene, settings: MeshSettings) -> list[list[tuple[float, float, float, float]]]:
    """The boxes (x0, x1, y0, y1) that each level of refinement splits, the
    coarsest level first: nested boxes around the orifice, then squares
    around its two edges (in the half domain the mirrored edge's square lies
    outside the mesh and selects nothing)."""
    silo = scene.silo
    levels = settings.orifice_refinement
    boxes = [
        [
            (
                silo.axis - (1 + levels - level) * silo.orifice,
                silo.axis + (1 + levels - level) * silo.orifice,
                -1.0,
                2 * (1 + levels - level) * silo.orifice,
            )
        ]
        for level in range(1, levels + 1)
    ]
    for level in range(1, settings.edge_refinement + 1):
        half_size = silo.orifice / 2 ** (level + 1)
        boxes.append([(edge - half_size, edge + half_size, -1.0, half_size) for edge in silo.orifice_span])
    return boxes


def insert_meets_refinement(scene: Scene, settings: MeshSettings) -> bool:
    """Whether the orifice's refinement boxes reach the insert, so that the
    insert's cut cells are refined with them."""
    return any(
        bx0 < x1 and x0 < bx1 and by0 < y1 and y0 < by1
        for x0, x1, y0, y1 in (insert.bounds() for insert in scene.inserts)
        for level in orifice_boxes(scene, settings)
        for bx0, bx1, by0, by1 in level
    )


# A negative cell volume stops the solver at its first step; an inverted
# face pyramid alone does not. Where the orifice's boxes reach the insert,
# snappyHexMesh refines them before it snaps and keeps its quality limits, so
# none is expected: this is the last check before a run is wasted on one
UNUSABLE_MESH = re.compile(r"\*\*\*Zero or negative cell volume detected[^\n]*")


def refuse_unusable_mesh(case: Path, scene: Scene, settings: MeshSettings) -> None:
    """Raise GeometryError where the cut cells in the orifice's refinement
    (the insert's, where the boxes reach it, and the hopper walls', which
    meet the orifice) include one no solver can use (checkMesh's negative
    volumes); the solver would fail at its first step."""
    if not (insert_meets_refinement(scene, settings) or scene.silo.has_hopper):
        return
    text = foam.run(["checkMesh", "-constant"], case, log_name="checkMesh").read_text()
    errors = [m.group(0).strip("* ") for m in UNUSABLE_MESH.finditer(text)]
    if not errors:
        return
    refinement = (
        f"the orifice's refinement (mesh.orifice_refinement = {settings.orifice_refinement}, "
        f"mesh.edge_refinement = {settings.edge_refinement})"
    )
    if insert_meets_refinement(scene, settings):
        insert = min(scene.inserts, key=lambda i: i.bottom)
        raise GeometryError(
            f"the mesh of {case} is unusable ({'; '.join(errors)}; log.checkMesh): the insert "
            f"({insert.shape}, width {insert.size()[0]:g}, lowest point at y = {insert.bottom:g}) lies in "
            f"{refinement}; raise the insert or lower the refinement"
        )
    raise GeometryError(
        f"the mesh of {case} is unusable ({'; '.join(errors)}; log.checkMesh): the hopper walls "
        f"(silo.hopper_angle = {scene.silo.hopper_angle:g}) meet {refinement}; change the angle, "
        "the resolution or the refinement"
    )


def half_domain_obstacle(scene: Scene, settings: MeshSettings) -> str | None:
    """Why the scene cannot be meshed as its left half, or None if it can:
    the insert must be centred on the axis and its own mirror image, and the
    orifice's cells must split evenly at the axis."""
    axis = scene.silo.axis
    inserts = scene.inserts
    outlines = [np.asarray(insert.outline(), float) for insert in inserts]
    for insert, outline in zip(inserts, outlines):
        if any(_same_outline(mirrored(outline, axis), other, max(insert.size())) for other in outlines):
            continue
        if len(inserts) > 1:
            return (
                f"the {insert.shape} insert at x = {insert.x:g} has no mirror image in the axis x = {axis:g} "
                "among the inserts; only a scene symmetric about the axis can be halved"
            )
        if abs(insert.x - axis) > 1e-9 * scene.silo.width:
            return (
                f"insert.x = {insert.x:g} is off the axis x = {axis:g}; "
                "only a scene symmetric about the axis can be halved"
            )
        return (
            f"the {insert.shape} insert is not symmetric about the axis; "
            "only a scene symmetric about the axis can be halved"
        )
    n_orifice = round(scene.silo.orifice / cell_size(scene.silo, settings.cells_across))
    if n_orifice % 2:
        return (
            f"with resolution = {settings.cells_across} the orifice's {n_orifice} cells "
            "do not split evenly at the axis; choose another resolution"
        )
    return None


def _same_outline(a: NDArray[np.float64], b: NDArray[np.float64], size: float) -> bool:
    """Whether two outlines trace the same points (in any order), to 1e-6 of `size`."""
    if len(a) != len(b):
        return False
    distance = np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2), axis=1)
    return bool(distance.max() <= 1e-6 * size)


def resolve_half(scene: Scene, settings: MeshSettings) -> MeshSettings:
    """`settings` with an automatic `half` (None) decided from the scene:
    every model gives the whole silo's Q on the half domain of a symmetric
    scene (docs/configuration.md)."""
    if settings.half is not None:
        return settings
    try:
        # an axisymmetric silo is its half domain revolved; an asymmetric
        # scene in one is refused by validate(), with the reason
        if scene.silo.is_3d:
            half = bool(scene.silo.bin_symmetry)
        else:
            half = scene.silo.axisymmetric or half_domain_obstacle(scene, settings) is None
    except (GeometryError, ValueError, TypeError, ZeroDivisionError):
        return settings  # a malformed scene or mesh: validate() names it
    return replace(settings, half=half)


def write_surfaces(scene: Scene, folder: Path, thickness: float) -> list[Path]:
    """The insert (insert.stl) and the solids under the hopper walls
    (hopper.stl), each a closed STL prism through (and beyond) the mesh's
    thickness, in `folder`."""
    written = []
    if scene.has_insert:
        outlines = [insert.outline() for insert in scene.inserts]
        written.append(write_prisms(outlines, Path(folder) / "insert.stl", "insert", thickness))
    if scene.silo.has_hopper:
        written.append(write_prisms(scene.silo.hopper_outlines(), Path(folder) / "hopper.stl", "hopper", thickness))
    return written


def write_prisms(outlines: list[NDArray[np.float64]], path: Path, name: str, thickness: float) -> Path:
    """Closed STL prisms of counter-clockwise `outlines`, one solid `name`."""
    z0, z1 = -0.5 * thickness, 1.5 * thickness
    triangles: list[tuple[NDArray[np.float64], ...]] = []
    for outline in outlines:
        n = len(outline)
        for i in range(n):
            a, b = outline[i], outline[(i + 1) % n]
            pa0, pb0 = np.array([*a, z0]), np.array([*b, z0])
            pa1, pb1 = np.array([*a, z1]), np.array([*b, z1])
            triangles += [(pa0, pb0, pb1), (pa0, pb1, pa1)]
        for i, j, k in _triangulate(outline):
            bottom = [np.array([*outline[m], z0]) for m in (i, k, j)]
            top = [np.array([*outline[m], z1]) for m in (i, j, k)]
            triangles += [tuple(bottom), tuple(top)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"solid {name}"]
    for tri in triangles:
        normal = np.cross(tri[1] - tri[0], tri[2] - tri[0])
        normal = normal / max(np.linalg.norm(normal), 1e-300)
        lines.append(f"  facet normal {normal[0]:.9g} {normal[1]:.9g} {normal[2]:.9g}")
        lines.append("    outer loop")
        lines += [f"      vertex {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}" for p in tri]
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class MeshQuality:
    cells: int
    ok: bool
    max_non_orthogonality: float
    insert_area: float
    """The area the mesh leaves out for the inserts (the box's area less the
    cells' and the exact area under the hopper walls); for an axisymmetric
    silo, their volume."""
    insert_area_error: float
    """|meshed - exact| / exact area of the inserts (0 without one)."""
    area_error: float
    """|cells' area - exact silo area| / exact silo area (the silo less its
    inserts and what its hopper walls cut off); for an axisymmetric silo,
    its volume's."""
    min_volume_ratio: float
    """The smallest cell's volume over the largest's: a sliver of a cut cell
    shows here long before checkMesh fails."""


def check(case: Path, scene: Scene, share: float = 1.0) -> MeshQuality:
    """checkMesh's verdict and the inserts' area as the mesh, which holds
    `share` of the silo (RunConfig.domain_share: 1/2 on the half domain),
    makes it; for an axisymmetric silo their volume, and the silo's."""
    log = foam.run(["checkMesh", "-constant"], case, log_name="checkMesh")
    text = log.read_text()
    cells = int(re.search(r"^\s*cells:\s+(\d+)", text, re.M).group(1))
    non_ortho = re.search(r"Mesh non-orthogonality Max:\s*([0-9.eE+-]+)", text)
    volumes = cell_volumes(case)
    silo = scene.silo
    if silo.axisymmetric:
        meshed = volumes.sum() / share
        box = silo.volume
        exact = sum(insert.revolved_volume(silo.axis) for insert in scene.inserts)
    elif silo.is_3d:
        # the mesh's own height: a whole number of cells
        meshed = volumes.sum() / share
        across = math.pi * silo.width**2 / 4 if silo.section == "circle" else silo.width * silo.bin_depth
        box = across * _extent(case)[1]
        exact = 0.0
    else:
        # the mesh's own box: its height is a whole number of cells
        width, height, thickness = _extent(case)
        meshed = volumes.sum() / thickness
        box = width * height - share * silo.hopper_area
        exact = sum(insert.exact_area() for insert in scene.inserts) * share
    hole = box - meshed
    error = abs(hole - exact) / exact if exact > 0 else abs(hole) / box
    return MeshQuality(
        cells=cells,
        ok="Mesh OK." in text,
        max_non_orthogonality=float(non_ortho.group(1)) if non_ortho else 0.0,
        insert_area=float(hole),
        insert_area_error=float(error),
        area_error=float(abs(meshed - (box - exact)) / (box - exact)),
        min_volume_ratio=float(volumes.min() / volumes.max()),
    )


def patch_areas(case: Path) -> dict[str, float]:
    """Each boundary patch's area, from the mesh's points and faces."""
    polymesh = Path(case) / "constant" / "polyMesh"
    points = np.asarray(FoamFile(polymesh / "points")[None], dtype=float)
    faces = FoamFile(polymesh / "faces")[None]
    if isinstance(faces, tuple):  # faceCompactList: offsets, then point labels
        offsets, labels = faces
        faces = [labels[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]
    areas = {}
    for name, patch in dict(FoamFile(polymesh / "boundary")[None]).items():
        start, count = int(patch["startFace"]), int(patch["nFaces"])
        total = 0.0
        for face in faces[start : start + count]:
            corners = points[np.asarray(face)]
            total += 0.5 * float(np.linalg.norm(np.cross(corners, np.roll(corners, -1, axis=0)).sum(axis=0)))
        areas[name] = total
    return areas


def _extent(case: Path) -> NDArray[np.float64]:
    """The mesh's extent in x, y and z."""
    points = FoamFile(Path(case) / "constant" / "polyMesh" / "points")[None]
    return np.ptp(np.asarray(points, dtype=float), axis=0)


def _triangulate(outline: NDArray[np.float64]) -> list[tuple[int, int, int]]:
    """Ear clipping of a simple counter-clockwise polygon."""
    remaining = list(range(len(outline)))
    triangles: list[tuple[int, int, int]] = []

    guard = 0
    while len(remaining) > 3:
        guard += 1
        if guard > 10 * len(outline) ** 2:
            raise GeometryError("insert outline could not be triangulated (is it simple?)")
        for idx in range(len(remaining)):
            i, j, k = remaining[idx - 1], remaining[idx], remaining[(idx + 1) % len(remaining)]
            a, b, c = outline[i], outline[j], outline[k]
            if turn(a, b, c) <= 0:
                continue  # reflex or degenerate corner
            inside = False
            for m in remaining:
                if m in (i, j, k):
                    continue
                p = outline[m]
                if turn(a, b, p) >= 0 and turn(b, c, p) >= 0 and turn(c, a, p) >= 0:
                    inside = True
                    break
            if not inside:
                triangles.append((i, j, k))
                del remaining[idx]
                break
    triangles.append(tuple(remaining))  # type: ignore[arg-type]
    return triangles
