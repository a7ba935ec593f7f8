"""Post-processing of a silo run (docs/model.md): flow rate, static fraction, contours.

Q comes from a straight-line fit of the granular mass M(t) over a steady
window found from the data: the discharge rate -dM/dt, smoothed over
`smoothing` time units, must stay within `tolerance` of the median rate of
the second half of the run from the window's start to its end, less a
transient at its head: a start-up overshoot in a run from rest (found by
the marginal standard error rule), the extension's approach to its own rate
from either side after a spin-up. The window
ends before the silo has lost `max_drained` of its fill (the end of the
discharge is not steady). Q's uncertainty is the larger of the fit's
standard error and half the difference between the two halves' rates.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation
from numpy.typing import NDArray

from . import case as case_module
from . import config as config_module
from . import results as results_module
from . import walls
from .config import RunConfig
from .fields import (
    binned_outflow,
    cell_centres,
    cell_volumes,
    complete_field_times,
    crossing,
    grain_mass_table,
    read_field,
)
from .geometry import mirrored
from .results import Cost, FlowRate, Results, RunRecord, StaticFraction

STATIC_SPEED = 1e-3
"""|u| below which granular material counts as static (docs/model.md), in sqrt(g d)."""

SWITCH_SETTLED = 0.005
"""After a spin-up, how close (relative) the rate must have come to the
mean of the window's second half for the switch's transient to count as
over. On the default diamond the nonlocal rate comes from 2.5% below,
`both`'s from 1.1% above, the dilatancy's swings from -6% to +1.7%, all
within the band, over 5 to 10 time units (docs/configuration.md, "Post"); kept,
that head held the automatic stop's Q off by up to 0.4% and its window's
halves apart."""

MIN_WINDOW_AFTER_SPIN_UP = 5.0
"""The automatic stop's window after a spin-up, the switch's transient left
out: the spin-up has made the flow, and the extension's rate, once its
transient is over, has no start-up of its own left to wait for."""


class PostError(RuntimeError):
    pass


def grain_mass_history(case: Path, rho_granular: float) -> tuple[NDArray, NDArray]:
    """(t, M(t)) over all restarts (fields.grain_mass_table)."""
    try:
        return grain_mass_table(case, rho_granular)
    except FileNotFoundError as exc:
        raise PostError(str(exc)) from exc


def whole_silo_mass(case: Path, config: RunConfig) -> tuple[NDArray, NDArray]:
    """(t, M(t)) of the whole silo: the mesh's grains over its share of it
    (the half domain's, the wedge's)."""
    t, mass = grain_mass_history(case, config.rheology.rho_bulk)
    return t, mass / config.domain_share


def flow_rate(
    t: NDArray,
    mass: NDArray,
    phi_rho_s: float,
    smoothing: float = 2.0,
    tolerance: float = 0.1,
    settled: float = 0.01,
    switch_settled: float = SWITCH_SETTLED,
    max_drained: float = 0.6,
    after: float = 0.0,
    longest_plateau: bool = False,
) -> FlowRate:
    """Q = -(dM/dt)/(phi_max rho_s) over the automatically found steady window
    (which starts no earlier than `after`: the end of a spin-up): from the
    last time the smoothed rate left the band of `tolerance` around the
    second half's median, less a transient at its head:
    in a run from rest an overshoot above the rest of the window by more
    than `settled` (`_overshoot`), after a spin-up the extension's approach
    to its rate, from either side, by more than `switch_settled`
    (`_switch_transient`). Where that leaves too short a window (a fast silo
    whose rate dips before the end) and `longest_plateau` is set, the longest
    stretch whose smoothed rate spreads by at most `tolerance` of its mean."""
    if len(t) < 10:
        raise PostError(f"only {len(t)} samples of the grain mass: run longer")
    drained = (mass[0] - mass) / mass[0]
    usable = (drained <= max_drained) & (t >= after)
    t, mass = t[usable], mass[usable]
    if len(t) < 10:
        raise PostError(
            f"only {len(t)} samples of the grain mass after t = {after:g} and before "
            f"{max_drained:.0%} of it has drained: run longer"
        )
    rate = -np.gradient(mass, t) / phi_rho_s
    dt = np.median(np.diff(t))
    width = min(max(1, int(round(smoothing / dt))), max(1, len(t) // 4))
    smooth = np.convolve(rate, np.ones(width) / width, mode="same")
    half = t >= 0.5 * (t[0] + t[-1])
    reference = float(np.median(smooth[half]))
    if reference <= 0:
        raise PostError(f"no discharge: the median rate of the second half is {reference:.3g}")
    off = np.abs(smooth - reference) > tolerance * reference
    # trust no sample within half a smoothing width of the end
    off[-width // 2 :] = False
    start_index = int(np.nonzero(off)[0][-1] + 1) if off.any() else 0
    window = slice(start_index, len(t))

    def too_short(times: NDArray) -> bool:
        return len(times) < 10 or times[-1] - times[0] < 2 * smoothing

    if longest_plateau and too_short(t[window]):
        window = _longest_plateau(smooth, tolerance)
    overshoot = None
    # from rest a rate that rises to its plateau keeps its window: its slow
    # rise is what Q's uncertainty carries. After a spin-up the head is the
    # switch's, from whichever side the extension's rate lies
    if not too_short(t[window]):
        if after > 0.0:
            head = _switch_transient(t[window], mass[window], smoothing, switch_settled)
        else:
            head = _overshoot(t[window], mass[window], smoothing, settled)
        if head and not too_short(t[window][head:]):
            start = window.start or 0
            overshoot = (float(t[start]), float(t[start + head]))
            window = slice(start + head, window.stop)
    tw, mw = t[window], mass[window]
    if too_short(tw):
        raise PostError(
            f"no steady window: the rate settles within {tolerance:.0%} only after "
            f"t = {t[start_index] if start_index < len(t) else t[-1]:.1f}, "
            f"too close to the end (t = {t[-1]:.1f}); run longer"
        )
    return dataclasses.replace(rate_over(tw, mw, phi_rho_s), overshoot=overshoot)


def rate_over(t: NDArray, mass: NDArray, phi_rho_s: float, window: tuple[float, float] | None = None) -> FlowRate:
    """Q fitted to the grain mass over `window` (default: all of `t`); its
    uncertainty the larger of the fit's standard error and half the
    difference between the window's two halves."""
    if window is not None:
        inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
        t, mass = t[inside], mass[inside]
    if len(t) < 10:
        where = f" in t = [{window[0]:g}, {window[1]:g}]" if window is not None else ""
        raise PostError(f"only {len(t)} samples of the grain mass{where}: run longer")
    (slope, _), cov = np.polyfit(t, mass, 1, cov=True)
    q = -slope / phi_rho_s
    se = float(np.sqrt(cov[0, 0])) / phi_rho_s
    mid = len(t) // 2
    q1 = -np.polyfit(t[:mid], mass[:mid], 1)[0] / phi_rho_s
    q2 = -np.polyfit(t[mid:], mass[mid:], 1)[0] / phi_rho_s
    return FlowRate(
        Q=float(q),
        uncertainty=float(max(se, 0.5 * abs(q1 - q2))),
        window=(float(t[0]), float(t[-1])),
        first_half=float(q1),
        second_half=float(q2),
        fit_standard_error=se,
    )


def _overshoot(t: NDArray, mass: NDArray, bin_width: float, settled: float) -> int:
    """How many leading samples of a window are a start-up overshoot: the
    head that the marginal standard error rule (MSER; White, Simulation 69,
    1997) finds, on the window's rate in bins of `bin_width` and within its
    first half, where that head's mean rate is above the rest's by more than
    `settled` (relative) and by more than three of its standard errors; it
    ends with the last of its bins off the rest's mean by more than
    `settled`. A cylinder's rate overshoots its plateau by 7% inside the
    band before it settles; kept, that head would hold Q high and keep the
    two halves of the window apart, so the automatic stop would never
    agree. A rate that approaches its plateau from below is left whole: its
    slow rise is what the two halves' difference, Q's uncertainty,
    carries."""
    bins = _rate_bins(t, mass, bin_width)
    if bins is None:
        return 0
    edges, rate = bins
    n = len(rate)
    d = int(np.argmin([np.var(rate[k:]) / (n - k) for k in range(n // 2 + 1)]))
    if d == 0:
        return 0
    rest = rate[d:].mean()
    excess = rate[:d].mean() - rest
    if excess <= max(settled * abs(rest), 3.0 * rate[d:].std() / np.sqrt(d)):
        return 0
    # the window starts where the rate has come back within `settled` of the
    # rest's mean: the rule's own cut drifts on a plateau with little noise
    off = np.nonzero(np.abs(rate[:d] - rest) > settled * abs(rest))[0]
    return _samples_to_end_of(t, edges, off[-1])


def _switch_transient(t: NDArray, mass: NDArray, bin_width: float, settled: float) -> int:
    """How many leading samples of a window after a spin-up are the
    switch's transient: up to the end of the last bin of `bin_width`, in
    the window's first half, whose rate is off the second half's mean by
    more than `settled` (relative) and by more than three of the second
    half's bin-to-bin standard deviations. The extension starts from the
    base model's flow, so its rate comes to its own from either side; the
    mean over such a head is too small for the overshoot's test
    (`_overshoot`) to see, while its bias on Q is not."""
    bins = _rate_bins(t, mass, bin_width)
    if bins is None:
        return 0
    edges, rate = bins
    half = len(rate) // 2
    rest = rate[half:]
    level = rest.mean()
    band = max(settled * abs(level), 3.0 * rest.std())
    off = np.nonzero(np.abs(rate[:half] - level) > band)[0]
    return _samples_to_end_of(t, edges, off[-1]) if len(off) else 0


def _rate_bins(t: NDArray, mass: NDArray, bin_width: float) -> tuple[NDArray, NDArray] | None:
    """A window's bin edges `bin_width` apart and its outflow rate in each,
    or None for fewer than four bins."""
    edges = np.arange(t[0], t[-1] + 1e-9 * bin_width, bin_width)
    if len(edges) < 5:
        return None
    return edges, binned_outflow(t, mass, edges, bin_width)


def _samples_to_end_of(t: NDArray, edges: NDArray, last_bin: int) -> int:
    """How many samples lie before the end of bin `last_bin`."""
    return int(np.searchsorted(t, edges[last_bin + 1]))


def _longest_plateau(rate: NDArray, tolerance: float) -> slice:
    """The longest run of samples whose spread stays within `tolerance` of
    its mean (max - min <= tolerance (max + min)/2); the latest of equals."""
    highs: deque[int] = deque()
    lows: deque[int] = deque()
    left, best = 0, (0, 0)
    for right, value in enumerate(rate):
        while highs and rate[highs[-1]] <= value:
            highs.pop()
        highs.append(right)
        while lows and rate[lows[-1]] >= value:
            lows.pop()
        lows.append(right)
        while rate[highs[0]] - rate[lows[0]] > 0.5 * tolerance * (rate[highs[0]] + rate[lows[0]]):
            left += 1
            if highs[0] < left:
                highs.popleft()
            if lows[0] < left:
                lows.popleft()
        if right + 1 - left >= best[1] - best[0]:
            best = (left, right + 1)
    return slice(*best)


def static_fraction(case: Path, config: RunConfig, time: str) -> StaticFraction:
    """Share of the granular area (alpha >= 0.5) moving slower than
    STATIC_SPEED, in all and by zone (static_zones), and the share of the
    walls' grains that move (the flow pattern's criterion)."""
    centres = cell_centres(case)
    area = cell_volumes(case)
    alpha = read_field(case, "alpha.granular", time)
    speed = np.linalg.norm(read_field(case, "U", time), axis=1)
    grains = alpha >= 0.5
    static = grains & (speed < STATIC_SPEED)
    silo = config.scene.silo
    if "x" in config.symmetry_planes:
        # the half domain's cells stand for their mirror images too: the
        # regions of inserts off the axis are counted on both sides
        centres = np.vstack([centres, mirrored(centres, silo.axis)])
        area, grains, static = (np.concatenate([v, v]) for v in (area, grains, static))
    regions = above_insert_regions(centres, config)
    above = np.any(regions, axis=0) if len(regions) else np.zeros_like(grains)
    granular_area = area[grains].sum()

    def share(region: NDArray) -> float:
        total = area[grains & region].sum()
        return float(area[static & region].sum() / total) if total > 0 else float("nan")

    zones = static_zones(centres, config, above)
    wall = wall_cells(centres, config)
    walls_grains = area[grains & wall].sum()
    everywhere = np.ones_like(grains)
    return StaticFraction(
        time=float(time),
        total=share(everywhere),
        above_insert=share(above),
        rest=share(~above),
        above_each=tuple(share(region) for region in regions) if len(config.scene.inserts) > 1 else (),
        zones={
            name: float(area[static & zone].sum() / granular_area) if granular_area > 0 else float("nan")
            for name, zone in zones.items()
        },
        wall_moving_share=float(area[grains & wall & ~static].sum() / walls_grains)
        if walls_grains > 0
        else float("nan"),
    )


def static_zones(centres: NDArray, config: RunConfig, above: NDArray) -> dict[str, NDArray]:
    """Where static grains sit, as disjoint cell masks: above the insert
    (above_insert_regions), the base's corners (within a quarter of the
    silo's width above the base or hopper wall), along the side walls
    (within a tenth of the width of them, higher up), and elsewhere."""
    silo = config.scene.silo
    x, y = centres[:, 0], centres[:, 1]
    corners = ~above & (y - silo.base_height(x) < 0.25 * silo.width)
    walls = ~above & ~corners & (np.abs(x - silo.axis) > 0.4 * silo.width)
    return {"above_insert": above, "corners": corners, "walls": walls, "elsewhere": ~(above | corners | walls)}


def wall_cells(centres: NDArray, config: RunConfig) -> NDArray:
    """The cells next to the silo's walls: within one coarse cell of a side
    wall or of the base (or hopper wall), beside the orifice."""
    silo = config.scene.silo
    x, y = centres[:, 0], centres[:, 1]
    dx = silo.width / config.mesh.cells_across
    left, right = silo.orifice_span
    side = np.abs(x - silo.axis) > 0.5 * silo.width - dx
    base = (y - silo.base_height(x) < dx) & ((x < left) | (x > right))
    if silo.is_3d:
        z = centres[:, 2]
        (left, right), (front, back) = silo.outlet_x_span, silo.outlet_z_span
        side |= np.abs(z - 0.5 * silo.bin_depth) > 0.5 * silo.bin_depth - dx
        base = (y < dx) & ((x < left) | (x > right) | (z < front) | (z > back))
    return side | base


def above_insert_regions(centres: NDArray, config: RunConfig) -> NDArray:
    """Per insert, which cells are in its region above it: the model's
    y > 75 and |x - 75| < 37.5 in the reference silo, generalised to above
    the insert's top within a quarter of the silo's width of its centre
    (without an insert, above the silo's mid-height about the axis); with
    several inserts each cell goes to the insert nearest it in x."""
    silo = config.scene.silo
    inserts = config.scene.inserts
    places = [(i.x, i.bounds()[3]) for i in inserts] or [(silo.axis, 0.5 * silo.height)]
    x = centres[:, 0]
    nearest = np.argmin(np.abs(x[None, :] - np.array([px for px, _ in places])[:, None]), axis=0)
    return np.array(
        [
            (centres[:, 1] > top) & (np.abs(x - px) < 0.25 * silo.width) & (nearest == k)
            for k, (px, top) in enumerate(places)
        ]
    )


def contour_plots(case: Path, config: RunConfig, time: str, out_dir: Path) -> list[Path]:
    """The speed (logarithmic, the static threshold drawn, the static zone
    shaded, streamlines), the pressure and the static zones (the cells that
    static_fraction counts) in the grains, inserts drawn (PNG)."""
    frame = _frame(case, config, time)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in ("velocity", "pressure", "static"):
        fig = Figure(figsize=(5.2, 5))
        draw_field(fig.subplots(), frame, config, name)
        path = out_dir / f"{name}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        written.append(path)
    if config.scene.silo.is_3d:
        written.append(static_zone_3d(case, config, time, out_dir / "static_3d.png"))
    return written


def static_zone_3d(case: Path, config: RunConfig, time: str, path: Path) -> Path:
    """A 3d bin's static grains in the whole bin (the mesh's part and its
    mirror images), seen from above a corner, coloured by height."""
    silo = config.scene.silo
    centres = cell_centres(case)
    alpha = read_field(case, "alpha.granular", time)
    speed = np.linalg.norm(read_field(case, "U", time), axis=1)
    points = centres[(alpha >= 0.5) & (speed < STATIC_SPEED)]
    if "x" in config.symmetry_planes:
        points = np.vstack([points, mirrored(points, silo.axis)])
    if "z" in config.symmetry_planes:
        points = np.vstack([points, points * [1, 1, -1] + [0, 0, silo.bin_depth]])
    fig = Figure(figsize=(5.6, 5))
    ax = fig.add_subplot(projection="3d")
    if len(points):
        shown = ax.scatter(points[:, 0], points[:, 2], points[:, 1], c=points[:, 1], s=4, cmap="cividis")
        fig.colorbar(shown, ax=ax, label="y / d", shrink=0.6)
    ax.set(xlim=(0, silo.width), ylim=(0, silo.bin_depth), zlim=(0, silo.height))
    ax.set(xlabel="x / d", ylabel="z / d", zlabel="y / d")
    ax.set_title(f"static grains (|u| < {STATIC_SPEED:g}) at t = {float(time):g}")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


@dataclass(frozen=True)
class _Frame:
    """One written time's fields on the whole silo's cell centres."""

    time: float
    tri: Triangulation
    alpha: NDArray
    velocity: NDArray
    pressure: NDArray
    slice_z: float | None = None
    """A 3d bin's: the plane of the vertical slice shown."""

    @property
    def speed(self) -> NDArray:
        return np.linalg.norm(self.velocity, axis=1)


def _frame(case: Path, config: RunConfig, time: str) -> _Frame:
    centres = cell_centres(case)
    alpha = read_field(case, "alpha.granular", time)
    velocity = read_field(case, "U", time)[:, :2]
    pressure = read_field(case, "p", time)
    plane = None
    if config.scene.silo.is_3d:
        # a 3d bin shown by its vertical slice through the outlet's centre
        # in z: the cells that slice crosses
        size = np.cbrt(cell_volumes(case))
        plane = 0.5 * sum(config.scene.silo.outlet_z_span)
        crossed = crossing(centres[:, 2], size, plane)
        centres, alpha, velocity, pressure = centres[crossed], alpha[crossed], velocity[crossed], pressure[crossed]
    if "x" in config.symmetry_planes:
        # the half domain shown as the whole silo: its mirror image in the axis
        centres = np.vstack([centres, mirrored(centres, config.scene.silo.axis)])
        alpha, pressure = np.concatenate([alpha, alpha]), np.concatenate([pressure, pressure])
        velocity = np.vstack([velocity, velocity * np.array([-1.0, 1.0])])
    tri = Triangulation(centres[:, 0], centres[:, 1])
    # drop triangles across the insert (longer than 3 cells) and in the air
    xy = centres[:, :2][tri.triangles]
    longest = np.max(np.linalg.norm(xy - np.roll(xy, 1, axis=1), axis=2), axis=1)
    dx = config.scene.silo.width / config.mesh.cells_across
    tri.set_mask((longest > 3 * dx) | (alpha[tri.triangles].mean(axis=1) < 0.5))
    return _Frame(float(time), tri, alpha, velocity, pressure, plane)


def draw_field(ax: Any, frame: _Frame, config: RunConfig, name: str) -> None:
    """One picture of `frame` on `ax`: "velocity", "pressure" or "static"."""
    from matplotlib.colors import LogNorm

    fig = ax.figure
    speed = frame.speed
    static = (speed < STATIC_SPEED).astype(float)
    if name == "velocity":
        # logarithmic: the slow and static zones, which an insert is chosen
        # for, get as much of the colour range as the jet
        floor = STATIC_SPEED / 10
        top = max(float(speed.max()), 10 * STATIC_SPEED)
        levels = np.logspace(np.log10(floor), np.log10(top), 41)
        shown = ax.tricontourf(
            frame.tri, np.clip(speed, floor, top), levels=levels, norm=LogNorm(floor, top), cmap="viridis"
        )
        fig.colorbar(
            shown, ax=ax, label="|u| / sqrt(g d)", ticks=[10.0**k for k in range(-4, 3) if floor <= 10.0**k <= top]
        )
        ax.tricontourf(frame.tri, static, levels=[0.5, 1.5], colors="none", hatches=["////"])
        ax.tricontour(frame.tri, speed, levels=[STATIC_SPEED], colors="red", linewidths=1.0)
        silo = config.scene.silo
        xs = np.linspace(0, silo.width, 60)
        ys = np.linspace(0, silo.height, int(60 * silo.height / silo.width))
        gx, gy = np.meshgrid(xs, ys)
        u, v = _gridded_velocity(frame, gx, gy, silo.width / config.mesh.cells_across)
        # no streamlines through the static zone: its creep has no direction worth drawing
        moving = np.hypot(u.filled(0.0), v.filled(0.0)) >= STATIC_SPEED
        u, v = np.ma.masked_where(~moving, u), np.ma.masked_where(~moving, v)
        if np.ma.count(u) > 10:
            ax.streamplot(
                xs, ys, u.filled(np.nan), v.filled(np.nan), color="white", linewidth=0.5, density=1.0, arrowsize=0.6
            )
        ax.plot([], [], color="red", lw=1, label=f"|u| = {STATIC_SPEED:g} (static below)")
        ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    elif name == "pressure":
        shown = ax.tricontourf(frame.tri, frame.pressure, levels=40, cmap="magma")
        fig.colorbar(shown, ax=ax, label="p / (rho_s g d)")
    else:
        # the static map is two-valued: one contour at its middle
        shown = ax.tricontourf(frame.tri, static, levels=[0.0, 0.5, 1.0], cmap="cividis")
        bar = fig.colorbar(shown, ax=ax, label=f"static: |u| < {STATIC_SPEED:g}")
        bar.set_ticks([0.25, 0.75], labels=["flowing", "static"])
    _draw_silo(ax, config)
    shapes = " + ".join(i.shape for i in config.scene.inserts) or "none"
    where = f", slice z = {frame.slice_z:g}" if frame.slice_z is not None else ""
    ax.set_title(f"{shapes}: {'speed' if name == 'velocity' else name} at t = {frame.time:g}{where}")


def _gridded_velocity(frame: _Frame, gx: NDArray, gy: NDArray, dx: float) -> tuple[np.ma.MaskedArray, ...]:
    """The velocity on the grid (gx, gy), masked outside the grains: by the
    picture's triangulation, or where matplotlib's point locator refuses it
    (nearly collinear cell centres, as a hopper's cut cells give) by scipy's
    own triangulation, masked away from the grains' cells."""
    from matplotlib.tri import LinearTriInterpolator
    from scipy.interpolate import griddata
    from scipy.spatial import cKDTree

    try:
        return tuple(LinearTriInterpolator(frame.tri, frame.velocity[:, k])(gx, gy) for k in (0, 1))
    except RuntimeError:
        points = np.column_stack([frame.tri.x, frame.tri.y])
        grains = frame.alpha >= 0.5
        distance, _ = cKDTree(points[grains]).query(np.column_stack([gx.ravel(), gy.ravel()]))
        outside = (distance > 1.5 * dx).reshape(gx.shape)
        return tuple(
            np.ma.masked_where(outside | np.isnan(g), g)
            for g in (griddata(points, frame.velocity[:, k], (gx, gy), method="linear") for k in (0, 1))
        )


def _draw_silo(ax: Any, config: RunConfig) -> None:
    silo = config.scene.silo
    base = silo.base_outline()
    ax.plot([0, *base[:, 0], silo.width], [silo.height, *base[:, 1], silo.height], "k-", lw=1)
    o0, o1 = silo.orifice_span
    ax.plot([o0, o1], [0, 0], color="white", lw=2)
    for insert in config.scene.inserts:
        outline = insert.outline()
        closed = np.vstack([outline, outline[:1]])
        ax.fill(closed[:, 0], closed[:, 1], color="lightgrey", zorder=3)
        ax.plot(closed[:, 0], closed[:, 1], "k-", lw=1, zorder=4)
    ax.set_xlim(0, silo.width)
    ax.set_ylim(0, silo.height)
    ax.set_aspect("equal")
    ax.set_xlabel("x / d")
    ax.set_ylabel("y / d")


def animate(case: Path, out: Path | None = None, name: str = "velocity", fps: int = 4) -> Path:
    """A GIF of the discharge from the case's written times (one frame each)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    case = Path(case)
    config = config_module.load(case / "pysilo.yaml")
    written = [t for t in complete_field_times(case) if float(t) > 0]
    if not written:
        raise PostError(f"{case} has no written time with fields to animate")
    out = Path(out) if out is not None else case / "pictures" / f"{name}.gif"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(5.2, 5))

    def draw(k: int) -> list:
        fig.clear()
        draw_field(fig.subplots(), _frame(case, config, written[k]), config, name)
        return []

    FuncAnimation(fig, draw, frames=len(written), blit=False).save(out, writer=PillowWriter(fps=fps), dpi=80)
    return out


def post_process(case: Path, record: RunRecord | None = None) -> Results:
    """Q, static fractions and contour PNGs of a run, written to results.json.
    The cost is `record`'s, else that of the case's earlier results."""
    case = Path(case)
    config = config_module.load(case / "pysilo.yaml")
    params = config.rheology
    t, mass = whole_silo_mass(case, config)
    handover = case_module.spin_up_end(case, config)
    q = flow_rate(t, mass, params.phi_max * params.rho_s, after=handover, longest_plateau=True)
    field_times = [ft for ft in complete_field_times(case) if float(ft) > 0]
    if not field_times:
        raise PostError(f"{case} has no written time with fields")
    in_window = [ft for ft in field_times if q.window[0] <= float(ft) <= q.window[1] + 1e-9]
    when = in_window[-1] if in_window else field_times[-1]
    static = static_fraction(case, config, when)
    pictures = contour_plots(case, config, when, case / "pictures")
    stress = walls.wall_stress(case, config, when)
    pictures.append(walls.plot(stress, float(when), case / "pictures" / "wall_stress.png"))
    if record is not None:
        shared = case_module.shared_spin_up(case) or {}
        cost: Cost | None = Cost(
            steps=record.steps,
            wall_time=record.wall_time,
            ranks=record.ranks,
            status=record.status,
            reached_time=record.reached_time,
            shared_spin_up_steps=int(shared.get("steps", 0)),
            shared_spin_up_wall_time=float(shared.get("wall_time", 0.0)),
        )
    else:
        cost = results_module.load(case).cost if results_module.has_results(case) else None
    results = Results(
        config=config,
        flow_rate=q,
        static_fraction=static,
        fill_bulk=float(mass[0] / (params.phi_max * params.rho_s)),
        bulk_at_static=float(np.interp(float(when), t, mass) / (params.phi_max * params.rho_s)),
        cells=int(cell_volumes(case).size),
        pictures=tuple(str(p.relative_to(case)) for p in pictures),
        cost=cost,
        spin_up_end=handover,
        wall_stress=stress,
    )
    results.save(case)
    return results
