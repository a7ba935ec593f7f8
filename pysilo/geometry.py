"""Silo and insert geometry (docs/model.md): shapes, exact areas, validation. No I/O.

Lengths are in particle diameters d. The silo is [0, width] x [0, height]
with a centred orifice in its base, flat or a symmetric hopper; an insert is
a closed shape inside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

#: The shapes drawn from a width and a height (a study's shapes)
BUILT_IN_SHAPES = ("none", "diamond", "square", "circle", "triangle_up", "triangle_down")
#: and a user's polygon (insert.vertices)
SHAPES = (*BUILT_IN_SHAPES, "polygon")
#: The reference orifice width W (docs/model.md); inserts default to sizes in W.
REFERENCE_ORIFICE = 9.375
MIN_CELLS_ACROSS_ORIFICE = 8
GEOMETRIES = ("planar", "axisymmetric", "3d")
#: A 3d bin's cross-sections
SECTIONS = ("rectangle", "circle")
#: The angle of the wedge an axisymmetric silo is meshed as (degrees): its
#: cells' volumes are their meridional areas times r sin(angle), so the
#: whole silo holds 2 pi / sin(angle) times the wedge's grains
WEDGE_ANGLE = 5.0


class GeometryError(ValueError):
    """A silo or insert that cannot be built; the message names the parameter."""


@dataclass(frozen=True)
class Silo:
    width: float = 150.0
    height: float = 150.0
    fill_height: float = 135.0
    orifice: float = REFERENCE_ORIFICE
    hopper_angle: float = 90.0
    """The hopper walls' half-angle from the vertical, in degrees: the base
    rises in straight lines from the orifice's edges to the side walls. 90 is
    a flat base."""
    geometry: str = "planar"
    """"planar": a 2D silo (Q per unit depth); "axisymmetric": a cylinder of
    diameter `width` with a circular orifice of diameter `orifice` (and a
    conical hopper), the revolution of the planar scene about its axis (Q a
    volume per time); "3d": a rectangular bin `width` x `depth` with a flat
    base and a rectangular outlet `orifice` x `outlet_depth` (Q a volume per
    time)."""
    section: str = "rectangle"
    """A 3d bin's cross-section: "rectangle" (`width` x `depth`, its outlet
    a rectangle anywhere on the base) or "circle" (a cylinder of diameter
    `width` with a centred circular outlet of diameter `orifice`)."""
    depth: float | None = None
    """A 3d bin's extent across (z); None: `width`, a square bin."""
    outlet_depth: float | None = None
    """A 3d bin's outlet extent in z; None: `orifice`, a square outlet; longer: a slot."""
    outlet_x: float | None = None
    """A 3d bin's outlet centre in x; None: the middle of the width."""
    outlet_z: float | None = None
    """A 3d bin's outlet centre in z; None: the middle of the depth."""

    def validate(self) -> None:
        for name in ("width", "height", "fill_height", "orifice"):
            _require_positive(f"silo.{name}", getattr(self, name))
        if self.orifice >= self.width:
            raise GeometryError(f"silo.orifice = {self.orifice} must be less than silo.width = {self.width}")
        if self.fill_height >= self.height:
            raise GeometryError(
                f"silo.fill_height = {self.fill_height} must be below silo.height = {self.height} (air above the fill)"
            )
        if self.geometry not in GEOMETRIES:
            raise GeometryError(f"silo.geometry = {self.geometry!r} is unknown; allowed: {', '.join(GEOMETRIES)}")
        self._validate_bin()
        angle = self.hopper_angle
        if isinstance(angle, bool) or not isinstance(angle, (int, float)) or not 0 < angle <= 90:
            raise GeometryError(
                f"silo.hopper_angle = {angle!r} must be a half-angle from the vertical in (0, 90] degrees "
                "(90: a flat base)"
            )
        if self.hopper_height >= self.fill_height:
            raise GeometryError(
                f"silo.hopper_angle = {angle:g} puts the hopper's top at y = {self.hopper_height:g}, at or above "
                f"silo.fill_height = {self.fill_height:g}; the hopper must be below the fill (a wider angle, "
                "or a higher fill)"
            )

    def _validate_bin(self) -> None:
        """The 3d keys: only for a 3d bin, and its outlet inside its base."""
        bin_keys = ("depth", "outlet_depth", "outlet_x", "outlet_z")
        if self.section not in SECTIONS:
            raise GeometryError(f"silo.section = {self.section!r} is unknown; allowed: {', '.join(SECTIONS)}")
        if self.section == "circle" and not self.is_3d:
            raise GeometryError(
                f"silo.section = 'circle' applies to a 3d bin only (silo.geometry = '3d'; got {self.geometry!r}); "
                "an axisymmetric silo is silo.geometry = 'axisymmetric'"
            )
        if self.section == "circle":
            for name in bin_keys:
                if getattr(self, name) is not None:
                    raise GeometryError(
                        f"silo.{name} = {getattr(self, name)!r}: a cylindrical bin (silo.section = 'circle') has a "
                        "centred circular outlet of diameter silo.orifice in this version; leave it unset"
                    )
        if not self.is_3d:
            for name in bin_keys:
                if getattr(self, name) is not None:
                    raise GeometryError(
                        f"silo.{name} = {getattr(self, name)!r} applies to a 3d bin only "
                        f"(silo.geometry = '3d'; got {self.geometry!r})"
                    )
            return
        for name in ("depth", "outlet_depth"):
            if getattr(self, name) is not None:
                _require_positive(f"silo.{name}", getattr(self, name))
        if self.hopper_angle != 90.0:
            raise GeometryError(
                f"silo.hopper_angle = {self.hopper_angle:g}: a 3d bin has a flat base (90) in this version"
            )
        for name, (low, high), span in (
            ("outlet_x", self.outlet_x_span, self.width),
            ("outlet_z", self.outlet_z_span, self.bin_depth),
        ):
            if low < -1e-9 or high > span + 1e-9:
                raise GeometryError(
                    f"silo.{name} = {getattr(self, name)!r} puts the outlet from {low:g} to {high:g}, outside "
                    f"the base (0 to {span:g})"
                )

    @property
    def is_3d(self) -> bool:
        return self.geometry == "3d"

    @property
    def bin_depth(self) -> float:
        """A 3d bin's extent in z (its width where silo.depth is unset)."""
        return self.width if self.depth is None else self.depth

    @property
    def bin_symmetry(self) -> tuple[str, ...]:
        """The planes a 3d bin is its own mirror image in: "x" (across the
        width's middle) where the outlet is centred in x, "z" (across the
        depth's middle) where it is centred in z."""
        planes = []
        if abs(sum(self.outlet_x_span) - self.width) < 1e-9 * self.width:
            planes.append("x")
        if abs(sum(self.outlet_z_span) - self.bin_depth) < 1e-9 * self.bin_depth:
            planes.append("z")
        return tuple(planes)

    @property
    def outlet_x_span(self) -> tuple[float, float]:
        """The outlet's extent in x: the orifice about outlet_x (or the axis)."""
        centre = self.axis if self.outlet_x is None else self.outlet_x
        return (centre - 0.5 * self.orifice, centre + 0.5 * self.orifice)

    @property
    def outlet_z_span(self) -> tuple[float, float]:
        """A 3d bin's outlet extent in z: outlet_depth (or the orifice) about outlet_z (or the middle)."""
        length = self.orifice if self.outlet_depth is None else self.outlet_depth
        centre = 0.5 * self.bin_depth if self.outlet_z is None else self.outlet_z
        return (centre - 0.5 * length, centre + 0.5 * length)

    @property
    def has_hopper(self) -> bool:
        return self.hopper_angle < 90.0

    @property
    def hopper_height(self) -> float:
        """Where the hopper walls meet the side walls (0 for a flat base)."""
        if not self.has_hopper:
            return 0.0
        return 0.5 * (self.width - self.orifice) / math.tan(math.radians(self.hopper_angle))

    def base_height(self, x: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """The height of the base (the hopper wall, or 0) at x."""
        o0, o1 = self.orifice_span
        beside = np.maximum(np.maximum(o0 - np.asarray(x, float), np.asarray(x, float) - o1), 0.0)
        if not self.has_hopper:
            return np.zeros_like(beside)
        return beside / math.tan(math.radians(self.hopper_angle))

    @property
    def hopper_area(self) -> float:
        """What the two hopper walls cut off the box (0 for a flat base)."""
        return 0.5 * (self.width - self.orifice) * self.hopper_height

    @property
    def area(self) -> float:
        """The silo's area: its box less what the hopper walls cut off."""
        return self.width * self.height - self.hopper_area

    @property
    def axisymmetric(self) -> bool:
        return self.geometry == "axisymmetric"

    @property
    def volume(self) -> float:
        """An axisymmetric silo's volume: the cylinder less what the conical
        hopper cuts off (Pappus: 2 pi r dA over the solid's meridional area)."""
        radius, inner = 0.5 * self.width, 0.5 * self.orifice
        solid = 0.0
        if self.has_hopper:
            cot = 1.0 / math.tan(math.radians(self.hopper_angle))
            solid = 2 * math.pi * cot * ((radius**3 - inner**3) / 3 - inner * (radius**2 - inner**2) / 2)
        return math.pi * radius**2 * self.height - solid

    def base_outline(self) -> NDArray[np.float64]:
        """The base as a polyline from the left wall to the right: the hopper
        walls (if any) and the orifice (a 3d bin's outlet, in x)."""
        o0, o1 = self.outlet_x_span
        h = self.hopper_height
        return np.array([(0.0, h), (o0, 0.0), (o1, 0.0), (self.width, h)])

    def hopper_outlines(self, margin: float = 1.0) -> list[NDArray[np.float64]]:
        """The solid below each hopper wall as a counter-clockwise triangle
        whose sloped side is the wall, continued `margin` (in the silo's
        widths) beyond the base and the side wall so that the triangle's
        other sides lie outside the silo. None for a flat base."""
        if not self.has_hopper:
            return []
        o0, o1 = self.orifice_span
        h = self.hopper_height
        reach = margin * self.width
        outlines = []
        for edge, side in ((o0, 0.0), (o1, self.width)):
            direction = np.array([side - edge, h]) / math.hypot(side - edge, h)
            low = np.array([edge, 0.0]) - reach * direction
            high = np.array([side, h]) + reach * direction
            corner = np.array([high[0], low[1]])
            triangle = np.array([low, high, corner])
            if _signed_area(triangle) < 0:
                triangle = triangle[::-1]
            outlines.append(triangle)
        return outlines

    @property
    def axis(self) -> float:
        return 0.5 * self.width

    @property
    def orifice_span(self) -> tuple[float, float]:
        return (self.axis - 0.5 * self.orifice, self.axis + 0.5 * self.orifice)


@dataclass(frozen=True)
class Insert:
    """An insert: `shape` of `width` x `height`, centred on x, placed by `top` or `gap`.

    `top` is the height of the insert's highest point, `gap` that of its
    lowest point above the base (the model's H_i); give one of them. `vertices`
    (a polygon's outline, any orientation) are relative to the centre of its
    bounding box; width and height then follow from them.
    """

    shape: str = "diamond"
    width: float | None = None
    height: float | None = None
    x: float = 75.0
    top: float | None = 75.0
    gap: float | None = None
    vertices: tuple[tuple[float, float], ...] | None = None

    def size(self) -> tuple[float, float]:
        """(width, height), with the model's defaults in the orifice width W."""
        if self.shape == "polygon":
            pts = self._polygon_points()
            return float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1]))
        default_w, default_h = {
            "diamond": (1.0, 1.0),
            "square": (1.0, 1.0),
            "circle": (1.0, 1.0),
            "triangle_up": (2.0, 1.0),
            "triangle_down": (2.0, 1.0),
        }.get(self.shape, (0.0, 0.0))
        width = self.width if self.width is not None else default_w * REFERENCE_ORIFICE
        height = self.height if self.height is not None else default_h * REFERENCE_ORIFICE
        return width, height

    @property
    def bottom(self) -> float:
        _, h = self.size()
        if self.gap is not None:
            return self.gap
        assert self.top is not None
        return self.top - h

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the insert in the silo."""
        w, h = self.size()
        return (self.x - 0.5 * w, self.x + 0.5 * w, self.bottom, self.bottom + h)

    def exact_area(self) -> float:
        w, h = self.size()
        if self.shape == "square":
            return w * h
        if self.shape == "circle":
            return math.pi * w * h / 4.0
        if self.shape in ("diamond", "triangle_up", "triangle_down"):
            return 0.5 * w * h
        if self.shape == "polygon":
            return abs(_signed_area(self._polygon_points()))
        return 0.0

    def revolved_volume(self, axis: float) -> float:
        """The volume of the body of revolution this outline makes about the
        vertical line x = `axis` (Pappus: 2 pi r dA over its part on the
        left of the axis; the outline must be its own mirror image)."""
        half = _clip_left(self.outline(), axis)
        if len(half) < 3:
            return 0.0
        r = axis - half[:, 0]
        y = half[:, 1]
        r2, y2 = np.roll(r, -1), np.roll(y, -1)
        # the first moment about the axis: integral of r dA, by Green's theorem
        moment = -np.sum((r * r + r * r2 + r2 * r2) * (y2 - y)) / 6.0
        return float(2 * math.pi * abs(moment))

    def outline(self, circle_segments: int = 720) -> NDArray[np.float64]:
        """Counter-clockwise outline, shape (n, 2), in silo coordinates.

        The circle (an ellipse if width != height) becomes a polygon of
        `circle_segments` sides; its area falls short by (pi^2/3)/n^2 relative.
        """
        w, h = self.size()
        cx, cy = self.x, self.bottom + 0.5 * h
        hw, hh = 0.5 * w, 0.5 * h
        if self.shape == "square":
            pts = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
        elif self.shape == "diamond":
            pts = [(0, -hh), (hw, 0), (0, hh), (-hw, 0)]
        elif self.shape == "triangle_up":
            pts = [(-hw, -hh), (hw, -hh), (0, hh)]
        elif self.shape == "triangle_down":
            pts = [(0, -hh), (hw, hh), (-hw, hh)]
        elif self.shape == "circle":
            angle = np.linspace(0.0, 2.0 * np.pi, circle_segments, endpoint=False)
            pts = np.column_stack((hw * np.cos(angle), hh * np.sin(angle)))
        elif self.shape == "polygon":
            pts = self._polygon_points()
            pts = pts - 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        else:
            return np.zeros((0, 2))
        outline = np.asarray(pts, dtype=float) + (cx, cy)
        if _signed_area(outline) < 0:
            outline = outline[::-1]
        return outline

    def validate(self, silo: Silo) -> None:
        if self.shape not in SHAPES:
            raise GeometryError(f"insert.shape = {self.shape!r} is unknown; allowed: {', '.join(SHAPES)}")
        if self.shape == "none":
            return
        if self.shape == "polygon":
            self._validate_polygon()
        elif self.vertices is not None:
            raise GeometryError(f"insert.vertices are only for shape 'polygon', not {self.shape!r}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if value is not None:
                _require_positive(f"insert.{name}", value)
        if (self.top is None) == (self.gap is None):
            raise GeometryError(
                f"give exactly one of insert.top and insert.gap (got top = {self.top}, gap = {self.gap})"
            )
        x0, x1, y0, y1 = self.bounds()
        if x0 <= 0.0 or x1 >= silo.width:
            raise GeometryError(
                f"insert spans x = {x0:g} to {x1:g} (insert.x = {self.x:g}, width "
                f"{x1 - x0:g}): it overlaps a side wall; it must lie within 0 < x < {silo.width:g}"
            )
        if y0 <= 0.0:
            where = "the orifice" if _overlaps(x0, x1, *silo.orifice_span) else "the base"
            raise GeometryError(
                f"insert reaches down to y = {y0:g}: it overlaps {where}; its lowest "
                f"point must be above the base (insert.gap > 0)"
            )
        outline = self.outline()
        below = outline[:, 1] - silo.base_height(outline[:, 0])
        if silo.has_hopper and below.min() <= 0.0:
            lowest = outline[int(np.argmin(below))]
            raise GeometryError(
                f"insert reaches the hopper wall at ({lowest[0]:g}, {lowest[1]:g}) (silo.hopper_angle = "
                f"{silo.hopper_angle:g}): it must lie above the hopper walls; raise it (insert.top or insert.gap) "
                "or narrow it"
            )
        if y1 > silo.fill_height:
            raise GeometryError(
                f"insert's top at y = {y1:g} sits above the fill (silo.fill_height = "
                f"{silo.fill_height:g}); it must be buried in the grains"
            )

    def _polygon_points(self) -> NDArray[np.float64]:
        if not self.vertices:
            raise GeometryError("insert.shape 'polygon' needs insert.vertices, a list of [x, y]")
        return np.asarray(self.vertices, dtype=float).reshape(-1, 2)

    def _validate_polygon(self) -> None:
        pts = self._polygon_points()
        if len(pts) < 3:
            raise GeometryError(f"insert.vertices has {len(pts)} points; a polygon needs at least 3")
        if self.width is not None or self.height is not None:
            raise GeometryError("a polygon's size comes from insert.vertices: omit width and height")
        if abs(_signed_area(pts)) <= 1e-12 * max(np.ptp(pts, axis=0).max(), 1.0) ** 2:
            raise GeometryError("insert.vertices enclose no area")
        n = len(pts)
        ends = np.roll(pts, -1, axis=0)
        crossing = segments_cross(pts[:, None], ends[:, None], pts[None, :], ends[None, :])
        # neighbouring edges share a corner and do not count
        crossing &= np.triu(np.ones((n, n), dtype=bool), 2)
        crossing[0, n - 1] = False
        if crossing.any():
            i, j = (int(k) for k in np.argwhere(crossing)[0])
            raise GeometryError(
                f"insert.vertices: edges {i}-{(i + 1) % n} and {j}-{(j + 1) % n} "
                "cross; the outline must not intersect itself"
            )


@dataclass(frozen=True)
class Scene:
    """A silo with its inserts, validated as a whole."""

    silo: Silo = field(default_factory=Silo)
    insert: Insert = field(default_factory=Insert)
    """The insert, or the first of several."""
    more_inserts: tuple[Insert, ...] = ()
    """The inserts after the first (a configuration's `inserts: [...]`)."""

    def validate(self) -> None:
        self.silo.validate()
        if self.silo.is_3d and (self.insert.shape != "none" or self.more_inserts):
            raise GeometryError(
                f"insert.shape = {self.insert.shape!r}: a 3d bin takes no insert in this version; set insert.shape "
                "to none (and give no inserts list)"
            )
        if self.more_inserts and any(i.shape == "none" for i in (self.insert, *self.more_inserts)):
            raise GeometryError("inserts: shape 'none' cannot be one of several inserts; leave it out of the list")
        for number, insert in enumerate((self.insert, *self.more_inserts), start=1):
            try:
                insert.validate(self.silo)
            except GeometryError as exc:
                if not self.more_inserts:
                    raise
                raise GeometryError(f"inserts[{number}]: {exc}") from None
        inserts = self.inserts
        for i in range(len(inserts)):
            for j in range(i + 1, len(inserts)):
                if outlines_overlap(inserts[i].outline(), inserts[j].outline()):
                    raise GeometryError(
                        f"inserts[{i + 1}] ({inserts[i].shape} at x = {inserts[i].x:g}) and inserts[{j + 1}] "
                        f"({inserts[j].shape} at x = {inserts[j].x:g}) overlap; move them apart (insert x, top or gap)"
                    )

    @property
    def inserts(self) -> tuple[Insert, ...]:
        """Every insert, the first first; none for shape 'none'."""
        return tuple(i for i in (self.insert, *self.more_inserts) if i.shape != "none")

    @property
    def has_insert(self) -> bool:
        return self.insert.shape != "none"

    def insert_gaps(self) -> list[tuple[int, int, float]]:
        """(i, j, distance) of each pair of inserts (numbered from 1)."""
        inserts = self.inserts
        return [
            (i + 1, j + 1, polyline_distance(inserts[i].outline(), inserts[j].outline(), closed=True, closed_b=True))
            for i in range(len(inserts))
            for j in range(i + 1, len(inserts))
        ]

    @property
    def cut(self) -> bool:
        """Whether the mesh has surfaces cut out of the box (an insert or hopper walls)."""
        return self.has_insert or self.silo.has_hopper

    def insert_clearance(self) -> float:
        """The inserts' least distance to the base (the flat base or the
        hopper walls, across the orifice too): what the mesh must resolve."""
        base = self.silo.base_outline()
        return min((polyline_distance(i.outline(), base, closed=True) for i in self.inserts), default=math.inf)


def cell_size(silo: Silo, cells_across: int) -> float:
    """Uniform cell size for `cells_across` cells over the silo's width, validated."""
    if not isinstance(cells_across, int) or cells_across <= 0:
        raise GeometryError(f"resolution = {cells_across!r} must be a positive whole number of cells")
    dx = silo.width / cells_across
    across_orifice = silo.orifice / dx
    if across_orifice < MIN_CELLS_ACROSS_ORIFICE - 1e-9:
        needed = math.ceil(MIN_CELLS_ACROSS_ORIFICE * silo.width / silo.orifice)
        raise GeometryError(
            f"resolution = {cells_across} cells across puts {across_orifice:.2f} cells across "
            f"the orifice; at least {MIN_CELLS_ACROSS_ORIFICE} are needed (resolution >= {needed})"
        )
    return dx


def polyline_distance(
    a: NDArray[np.float64], b: NDArray[np.float64], closed: bool = False, closed_b: bool = False
) -> float:
    """The least distance between polyline `a` (a closed polygon if
    `closed`) and polyline `b` (closed if `closed_b`), which do not cross."""

    def segments(points: NDArray[np.float64], loop: bool) -> tuple[NDArray, NDArray]:
        ends = np.roll(points, -1, axis=0) if loop else points[1:]
        return (points if loop else points[:-1]), ends

    def nearest(points: NDArray, starts: NDArray, ends: NDArray) -> float:
        edge = ends - starts
        length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), 1e-300)
        rel = points[:, None, :] - starts[None, :, :]
        t = np.clip(np.einsum("pij,ij->pi", rel, edge) / length2, 0.0, 1.0)
        gap = rel - t[:, :, None] * edge[None, :, :]
        return float(np.sqrt(np.einsum("pij,pij->pi", gap, gap)).min())

    a, b = np.asarray(a, float), np.asarray(b, float)
    return min(nearest(a, *segments(b, closed_b)), nearest(b, *segments(a, closed)))


def outlines_overlap(a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    """Whether two closed polygons share area: an edge of one crosses an
    edge of the other, or one lies inside the other."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    p, p2 = a, np.roll(a, -1, axis=0)
    q, q2 = b, np.roll(b, -1, axis=0)

    if segments_cross(p[:, None], p2[:, None], q[None, :], q2[None, :]).any():
        return True
    return _inside(a[0], b) or _inside(b[0], a)


def _inside(point: NDArray[np.float64], polygon: NDArray[np.float64]) -> bool:
    """Even-odd rule: whether `point` is inside the closed `polygon`."""
    x, y = point
    xs, ys = polygon[:, 0], polygon[:, 1]
    xs2, ys2 = np.roll(xs, -1), np.roll(ys, -1)
    straddle = (ys > y) != (ys2 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross_x = xs + (y - ys) * (xs2 - xs) / (ys2 - ys)
    return bool(np.count_nonzero(straddle & (x < cross_x)) % 2)


def mirrored(points: NDArray[np.float64], axis: float) -> NDArray[np.float64]:
    """`points` (rows of x, y, ...) reflected in the vertical line x = `axis`."""
    image = np.array(points, dtype=float)
    image[:, 0] = 2 * axis - image[:, 0]
    return image


def _clip_left(polygon: NDArray[np.float64], axis: float) -> NDArray[np.float64]:
    """The part of a closed polygon with x <= axis (Sutherland-Hodgman)."""
    kept = []
    n = len(polygon)
    for i in range(n):
        a, b = polygon[i], polygon[(i + 1) % n]
        a_in, b_in = a[0] <= axis, b[0] <= axis
        if a_in:
            kept.append(a)
        if a_in != b_in:
            t = (axis - a[0]) / (b[0] - a[0])
            kept.append(a + t * (b - a))
    return np.asarray(kept, dtype=float).reshape(-1, 2)


def _require_positive(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise GeometryError(f"{name} = {value!r} must be a positive number")


def _signed_area(pts: NDArray[np.float64]) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _overlaps(a0: float, a1: float, b0: float, b1: float) -> bool:
    return a0 < b1 and b0 < a1


def turn(o: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Twice the signed area of the triangle o, a, b (points in the last
    axis, broadcast over the others): > 0 where o -> a -> b turns left."""
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def segments_cross(p1: NDArray, p2: NDArray, q1: NDArray, q2: NDArray) -> NDArray[np.bool_]:
    """Whether segment p1-p2 crosses q1-q2 (strictly, broadcast as turn)."""
    return (turn(q1, q2, p1) * turn(q1, q2, p2) < 0) & (turn(p1, p2, q1) * turn(p1, p2, q2) < 0)
