"""The normal stress on a silo's side walls along vertical lines: the load a
silo designer checks, and the one an eccentric outlet makes asymmetric.

At a no-slip wall the normal strain rate vanishes (continuity, with the
wall's tangential velocities zero along it), so the normal stress there is
the pressure p alone; each profile is p in the cells against the wall, up
the wall's middle line (a 3d bin's: the line half way along the wall), in
p / (rho_s g d)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .config import RunConfig
from .fields import cell_centres, cell_volumes, crossing, read_field

#: Each side wall: (its name, the axis it is normal to, at the low or the high end)
WALLS = (("left", 0, "low"), ("right", 0, "high"), ("front", 2, "low"), ("back", 2, "high"))


def _walls(config: RunConfig) -> tuple[tuple[str, int, str], ...]:
    """The side walls the silo has: a planar silo's and a cylinder's
    meridian its left and right, a 3d bin's all four."""
    return WALLS if config.scene.silo.is_3d else WALLS[:2]


def wall_stress(case: Path, config: RunConfig, time: str) -> dict[str, list[tuple[float, float]]]:
    """Per side wall, (y, p) up its middle line at `time`, lowest first; a
    wall the mesh ends short of at a mirror plane has its mirror image's."""
    silo = config.scene.silo
    centres = cell_centres(case)
    # a 3d bin's cells are cubes; a planar mesh's are at most its uniform cells
    size = np.cbrt(cell_volumes(case)) if silo.is_3d else np.full(len(centres), silo.width / config.mesh.cells_across)
    pressure = read_field(case, "p", time)
    extent = {0: silo.width, 2: silo.bin_depth if silo.is_3d else 0.0}
    mirrored_in = {0: "x" in config.symmetry_planes, 2: "z" in config.symmetry_planes}
    profiles: dict[str, list[tuple[float, float]]] = {}
    low_end = {axis: name for name, axis, end in WALLS if end == "low"}
    for name, axis, end in _walls(config):  # each low end before its high one
        if end == "high" and mirrored_in[axis]:
            profiles[name] = profiles[low_end[axis]]
            continue
        wall = 0.0 if end == "low" else extent[axis]
        against = np.abs(centres[:, axis] - wall) < size
        if silo.is_3d:
            other = 2 - axis
            line = 0.5 * extent[other]
            crossed = against & crossing(centres[:, other], size, line)
            if not crossed.any():
                # a cylinder's cells along its wall are wider than their cube root: the column nearest the line
                distance = np.where(against, np.abs(centres[:, other] - line), np.inf)
                crossed = distance <= distance.min() + 1e-6 * size
            against = crossed
        order = np.argsort(centres[against, 1])
        profiles[name] = [(float(y), float(p)) for y, p in zip(centres[against, 1][order], pressure[against][order])]
    return profiles


def largest(profiles: dict[str, list[tuple[float, float]]]) -> dict[str, tuple[float, float]]:
    """Per wall, its largest normal stress and the height it acts at."""
    return {
        name: max(((p, y) for y, p in points), default=(float("nan"), float("nan")))
        for name, points in profiles.items()
    }


def plot(profiles: dict[str, list[tuple[float, float]]], time: float, path: Path) -> Path:
    """The profiles on one picture: normal stress across, height up."""
    fig = Figure(figsize=(4.6, 5))
    ax = fig.subplots()
    for name, points in profiles.items():
        if points:
            y, p = np.array(points).T
            ax.plot(p, y, label=name)
    ax.set_xlabel("wall normal stress p / (rho_s g d)")
    ax.set_ylabel("y / d")
    ax.set_title(f"the side walls' normal stress at t = {time:g}")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path
