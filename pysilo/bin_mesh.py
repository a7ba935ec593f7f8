"""The mesh of a 3d bin: hexahedral blocks of uniform cubic cells whose
faces meet the outlet's edges, so that the outlet is a patch of its own;
ended at the mirror planes the scene has (a quarter or a half of the bin),
and refined in nested boxes about the outlet as the planar silo is."""

from __future__ import annotations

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
        "height": height,
        "vertices": vertices,
        "blocks": blocks,
        "patches": {name: f for name, f in faces.items() if f},
        "mirror_patches": [MIRROR_PATCHES[plane] for plane in symmetry],
        "orifice_levels": levels,
        "bin_boxes": boxes,
        "thickness": silo.bin_depth,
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
