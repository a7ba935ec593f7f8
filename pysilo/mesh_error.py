"""The errors of a run's settings: Q's mesh error (its relative distance
from the converged mesh's Q) and time-step error.

The mesh error of any scene comes from an error model fitted to the mesh
ladders of several scenes (benchmarks/scene_ladders.py,
pysilo/data/scene-ladders.csv): the error sits at the orifice's two edges,
and it follows a power of the smallest cell there (in grain diameters) and
of the orifice's width, with factors for the cylinder and the hopper's
angle (ErrorModel). The
reference silo's own ladder (benchmarks/speed_vs_error.py,
pysilo/data/speed-vs-error.csv) gives the measured error of the meshes it
ran. The time-step error of a maximum dt is its dt -> 0 distance
(benchmarks/timestep_study.py, pysilo/data/timestep-study.csv). The
benchmarks write these tables; their records are docs/validation/."""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .geometry import REFERENCE_ORIFICE, Scene, Silo
from .mesh import MeshSettings
from .numerics import EDGE_FAMILY_MAX_CO

if TYPE_CHECKING:
    from .config import RunConfig

DATA = Path(__file__).resolve().parent / "data"
LADDER = DATA / "speed-vs-error.csv"
SCENE_LADDERS = DATA / "scene-ladders.csv"
TIMESTEP_STUDY = DATA / "timestep-study.csv"

#: The time-step study's variant that runs pysilo's default numerics with
#: the base model; the other models' variants are named after the model
DEFAULT_VARIANT = "granular"


LadderKey = tuple[str, str, int, int, int]

#: The edge family's observed order of convergence on the reference silo
EDGE_FAMILY_ORDER = 1.15


def edge_cell(scene: Scene, mesh: MeshSettings) -> float:
    """The smallest cell at the orifice's edges, in grain diameters: the
    mesh's resolution of the stress singularity where Q's error sits."""
    return scene.silo.width / mesh.cells_across / 2 ** (mesh.orifice_refinement + mesh.edge_refinement)


def edge_ratio(scene: Scene, mesh: MeshSettings) -> float:
    """The smallest cell at the orifice's edges over the orifice's width."""
    return edge_cell(scene, mesh) / scene.silo.orifice


def measured_scene(scene: Scene) -> bool:
    """Whether the ladder's and the time-step study's errors speak for this
    scene: they were measured on the reference silo (its size, fill, orifice
    and flat base) with one insert, and another scene's error is its own."""
    return scene.silo == Silo() and not scene.more_inserts


def _key(shape: str, model: str, cells_across: object, orifice: object, edges: object) -> LadderKey:
    """A ladder row's settings; a column missing from an older ladder reads as 0 levels."""
    return (shape, model, int(cells_across), int(orifice or 0), int(edges or 0))


def _row_key(row: dict[str, str]) -> LadderKey:
    return _key(
        row["shape"], row["model"], row["cells_across"], row.get("orifice_refinement"), row.get("edge_refinement")
    )


@lru_cache(maxsize=4)
def _ladder(path: Path) -> dict[LadderKey, dict[str, str]]:
    """The ladder's rows by their settings (read once per file)."""
    if not path.is_file():
        return {}
    with open(path, newline="") as handle:
        return {_row_key(row): row for row in csv.DictReader(handle)}


@dataclass(frozen=True)
class MeshError:
    """How far a resolution's Q is from the converged mesh's, as the ladder
    measured it for one shape and model."""

    signed: float
    """(Q - Q_reference) / Q_reference"""
    reference: float
    reference_uncertainty: float | None
    kind: str


def mesh_error(
    shape: str,
    model: str,
    cells_across: int,
    orifice_refinement: int = 0,
    edge_refinement: int = 0,
    path: Path = LADDER,
) -> MeshError | None:
    """The ladder's signed mesh error and reference for these settings, or
    None where it did not run them (or predates the signed column)."""
    row = _ladder(Path(path)).get(_key(shape, model, cells_across, orifice_refinement, edge_refinement))
    if row is None or not row.get("Q_signed_error") or not row.get("reference_Q"):
        return None
    uncertainty = row.get("reference_uncertainty")
    return MeshError(
        float(row["Q_signed_error"]),
        float(row["reference_Q"]),
        float(uncertainty) if uncertainty else None,
        row.get("reference", ""),
    )


def scene_mesh_error(scene: Scene, model: str, mesh: MeshSettings, path: Path = LADDER) -> MeshError | None:
    """The ladder's mesh error of a run's scene, model and mesh; None for a
    scene the ladder did not measure (measured_scene) or settings it did not run."""
    if not measured_scene(scene):
        return None
    return mesh_error(scene.insert.shape, model, mesh.cells_across, mesh.orifice_refinement, mesh.edge_refinement, path)


#: The models whose Q has a mesh error model: the nonlocal ones have no
#: converging mesh family (docs/extensions.md), the dilatant ones' was not run
MODELLED = ("base",)

_NO_FAMILY = {
    "nonlocal": "the nonlocal model has no converging mesh family (its Q rises by 2% to 3% per edge level; "
    "docs/extensions.md), so its mesh error cannot be estimated",
    "both": "the nonlocal fluidity has no converging mesh family (docs/extensions.md), so the mesh error of "
    "both cannot be estimated",
    "dilatancy": "the dilatancy model has no converging mesh family: on the reference silo its Q rises by 4.3% "
    "and 6.6% over the first two edge levels (docs/validation/scene-ladders.md), so its mesh error cannot be "
    "estimated",
}


@dataclass(frozen=True)
class ErrorModel:
    """Q's signed mesh error in terms of the smallest cell at the orifice's
    edges h (in grain diameters), the orifice's width W, the hopper's
    half-angle theta and the geometry:
    error = (amplitude + hopper s + hopper_squared s**2) (1 + axisymmetric [cylinder])
    h**order (W / W_0)**-width_exponent, s = (90 - theta) / 45, W_0 the
    reference orifice; fitted to the ladders' fit scenes, with its range and
    its own error."""

    amplitude: float
    hopper: float
    hopper_squared: float
    axisymmetric: float
    order: float
    width_exponent: float
    cell_range: tuple[float, float]
    orifice_range: tuple[float, float]
    orifice_share_range: tuple[float, float]
    """The orifice's width over the silo's width, as the fit scenes had it."""
    hopper_angle_range: tuple[float, float]
    min_insert_gap: float
    """The lowest insert's height above the orifice in orifice widths, the smallest the fit had."""
    fit_residual: float
    """The largest |predicted - measured| error on the fit's rows."""
    held_out_residual: float | None
    """The same on the held-out scene's rows (None: none measured)."""
    scenes: tuple[str, ...]

    @property
    def uncertainty(self) -> float:
        """What a prediction's error is taken to be: the larger of the two residuals."""
        return max(self.fit_residual, self.held_out_residual or 0.0)

    @property
    def coefficients(self) -> tuple[float, ...]:
        return (
            self.amplitude,
            self.hopper,
            self.hopper_squared,
            self.axisymmetric,
            self.order,
            self.width_exponent,
        )

    def predict(self, cell: float, orifice: float, axisymmetric: bool, hopper_angle: float) -> float:
        return float(
            _law(np.array([[cell, orifice, 1.0 if axisymmetric else 0.0, hopper_angle]]), *self.coefficients)[0]
        )


def _law(
    x: NDArray, amplitude: float, hopper: float, hopper_squared: float, axisymmetric: float, order: float, width: float
) -> NDArray:
    cell, orifice, cylinder, angle = x.T
    slope = (90.0 - angle) / 45.0
    return (
        (amplitude + hopper * slope + hopper_squared * slope**2)
        * (1 + axisymmetric * cylinder)
        * cell**order
        * (orifice / REFERENCE_ORIFICE) ** -width
    )


@lru_cache(maxsize=4)
def error_model(path: Path = SCENE_LADDERS) -> ErrorModel | None:
    """The error model fitted (least squares in the error itself, so that
    every row counts in percentage points) to the rows of the ladders' fit
    scenes on the default mesh and one edge level (the finest level's error
    is the extrapolation's own), or None without a table."""
    from scipy.optimize import least_squares

    if not Path(path).is_file():
        return None
    with open(path, newline="") as handle:
        rows = [r for r in csv.DictReader(handle) if r.get("Q_signed_error") and int(r["edge_refinement"]) <= 1]
    fit_rows = [r for r in rows if r["role"] == "fit"]
    if len(fit_rows) < 6:
        return None

    def unpack(chosen: list[dict[str, str]]) -> tuple[NDArray, NDArray]:
        x = np.array(
            [
                [
                    float(r["edge_ratio"]) * float(r["orifice"]),
                    float(r["orifice"]),
                    1.0 if r["geometry"] == "axisymmetric" else 0.0,
                    float(r["hopper_angle"]),
                ]
                for r in chosen
            ]
        )
        return x, np.array([float(r["Q_signed_error"]) for r in chosen])

    x, e = unpack(fit_rows)
    # a term is fitted only where the fit scenes can tell it: the hopper's
    # linear one from two angles, its square from three, the cylinder's from one
    angles = len(set(x[:, 3]))
    free = np.array([True, angles >= 2, angles >= 3, np.ptp(x[:, 2]) > 0, True, np.ptp(x[:, 1]) > 0])
    start = np.array([-0.6, 0.5, 0.0, 0.0, EDGE_FAMILY_ORDER, 0.0])

    def full(v: NDArray) -> NDArray:
        out = start.copy()
        out[free] = v
        out[~free] = 0.0
        return out

    def residual(v: NDArray) -> NDArray:
        return _law(x, *full(v)) - e

    v = least_squares(residual, start[free], xtol=1e-12, ftol=1e-12, gtol=1e-12).x
    amplitude, hopper, hopper_squared, axisymmetric, order, width = (float(c) for c in full(v))
    cells = x[:, 0]
    model = ErrorModel(
        amplitude=amplitude,
        hopper=hopper,
        hopper_squared=hopper_squared,
        axisymmetric=axisymmetric,
        order=order,
        width_exponent=width,
        cell_range=(float(cells.min()) / 2, float(cells.max())),
        orifice_range=(float(x[:, 1].min()), float(x[:, 1].max())),
        orifice_share_range=(
            min(float(r["orifice_share"]) for r in fit_rows),
            max(float(r["orifice_share"]) for r in fit_rows),
        ),
        hopper_angle_range=(float(x[:, 3].min()), 90.0),
        min_insert_gap=min(float(r["insert_gap"]) for r in fit_rows),
        fit_residual=float(np.abs(residual(v)).max()),
        held_out_residual=None,
        scenes=tuple(sorted({r["scene"] for r in fit_rows})),
    )
    held = [r for r in rows if r["role"] == "held-out"]
    if held:
        hx, he = unpack(held)
        predicted = _law(hx, *model.coefficients)
        model = dataclasses.replace(model, held_out_residual=float(np.abs(predicted - he).max()))
    return model


def insert_gap(scene: Scene) -> float:
    """The lowest insert's height above the orifice, in orifice widths (inf: none)."""
    if not scene.has_insert:
        return math.inf
    return min(insert.bottom for insert in scene.inserts) / scene.silo.orifice


@dataclass(frozen=True)
class ErrorEstimate:
    """A run's mesh error: `signed` = (Q - Q_converged) / Q_converged with
    its `uncertainty` (a fraction), and what it rests on; or, where there is
    none, the `reason`."""

    signed: float | None
    uncertainty: float | None
    basis: str
    reason: str = ""

    def corrected(self, q: float) -> float | None:
        """The converged Q this error implies."""
        return None if self.signed is None else q / (1 + self.signed)

    def corrected_uncertainty(self, q: float, q_uncertainty: float) -> float | None:
        """The corrected Q's uncertainty: the run's own and the error's, added."""
        if self.signed is None or self.uncertainty is None:
            return None
        corrected = q / (1 + self.signed)
        return q_uncertainty / (1 + self.signed) + corrected * self.uncertainty / (1 + self.signed)

    def describe(self) -> str:
        if self.signed is None:
            return f"not estimated: {self.reason}"
        return f"{100 * self.signed:+.1f}% +- {100 * self.uncertainty:.1f}% ({self.basis})"


def estimate(config: RunConfig, ladders: Path = SCENE_LADDERS, ladder: Path = LADDER) -> ErrorEstimate:
    """The mesh error of a run's configuration: the reference silo's ladder
    (`ladder`) where it ran these settings, else the error model fitted to
    the scene ladders (`ladders`) inside its range; the reason where
    neither speaks for the run."""
    scene, mesh = config.scene, config.mesh
    if scene.silo.is_3d:
        return ErrorEstimate(
            None, None, "", "a 3d bin's mesh error is not estimated: no mesh ladder of a 3d bin has been run"
        )
    if config.model not in MODELLED:
        return ErrorEstimate(None, None, "", _NO_FAMILY.get(config.model, f"no mesh family for {config.model}"))
    if mesh.edge_refinement and config.numerics.max_co > EDGE_FAMILY_MAX_CO + 1e-12:
        return ErrorEstimate(
            None,
            None,
            "",
            f"numerics.max_co = {config.numerics.max_co:g} is above the edge family's {EDGE_FAMILY_MAX_CO:g}: "
            "Q is 1% to 5% low from the step alone (docs/accuracy.md)",
        )
    measured = scene_mesh_error(scene, config.model, mesh, ladder)
    model = error_model(Path(ladders))
    if measured is not None and measured.reference_uncertainty is not None:
        return ErrorEstimate(
            measured.signed,
            measured.reference_uncertainty / measured.reference,
            f"measured on this silo's mesh ladder, {measured.kind}",
        )
    if model is None:
        return ErrorEstimate(None, None, "", "the error model's table (pysilo/data/scene-ladders.csv) is missing")
    cell = edge_cell(scene, mesh)
    orifice = scene.silo.orifice
    share = orifice / scene.silo.width
    outside = []
    if not model.cell_range[0] * (1 - 1e-9) <= cell <= model.cell_range[1] * (1 + 1e-9):
        outside.append(
            f"the smallest cell at the orifice's edges is {cell:.4f} d, the model's range "
            f"{model.cell_range[0]:.4f} to {model.cell_range[1]:.4f} d"
        )
    if not model.orifice_range[0] * (1 - 1e-9) <= orifice <= model.orifice_range[1] * (1 + 1e-9):
        outside.append(
            f"silo.orifice = {orifice:g} d, the model's range {model.orifice_range[0]:g} to "
            f"{model.orifice_range[1]:g} d"
        )
    if not model.orifice_share_range[0] * (1 - 1e-9) <= share <= model.orifice_share_range[1] * (1 + 1e-9):
        outside.append(
            f"the orifice is {share:.3f} of the silo's width, the model's range "
            f"{model.orifice_share_range[0]:.3f} to {model.orifice_share_range[1]:.3f}"
        )
    if scene.silo.hopper_angle < model.hopper_angle_range[0] - 1e-9:
        outside.append(
            f"silo.hopper_angle = {scene.silo.hopper_angle:g}, the model's range {model.hopper_angle_range[0]:g} to 90"
        )
    gap = insert_gap(scene)
    if gap < model.min_insert_gap * (1 - 1e-9):
        outside.append(
            f"an insert is {gap:.1f} orifice widths above the orifice, the model's closest {model.min_insert_gap:.1f}"
        )
    if outside:
        return ErrorEstimate(None, None, "", "outside the error model's range: " + "; ".join(outside))
    return ErrorEstimate(
        model.predict(cell, orifice, scene.silo.axisymmetric, scene.silo.hopper_angle),
        model.uncertainty,
        "the mesh-error model fitted to the scene ladders, docs/accuracy.md",
    )


#: The Courant limit of a time-step study row that does not name its own:
#: the rows measured before the column was kept ran at the base model's
UNRECORDED_MAX_CO = 0.5


@lru_cache(maxsize=4)
def _timestep_study(path: Path) -> dict[tuple[str, int, int, float, float], float]:
    if not path.is_file():
        return {}
    with open(path, newline="") as handle:
        return {
            (
                row["variant"],
                int(row["cells_across"]),
                int(float(row.get("orifice_refinement") or 0)),
                round(float(row["max_dt"]), 12),
                round(float(row.get("max_co") or UNRECORDED_MAX_CO), 12),
            ): float(row["error"])
            for row in csv.DictReader(handle)
            if row.get("error") not in (None, "")
        }


def known_dt_error(
    cells_across: int,
    max_delta_t: float,
    model: str = "base",
    orifice_refinement: int = 0,
    path: Path = TIMESTEP_STUDY,
    max_co: float = UNRECORDED_MAX_CO,
) -> float | None:
    """Q's measured signed relative time-step error of pysilo's default
    numerics with this model at this resolution (and levels of orifice
    refinement), maximum dt and Courant limit, or None where the study did
    not run it: the step is set by both limits, so an error measured at one
    Courant limit says nothing of another's."""
    variant = DEFAULT_VARIANT if model == "base" else model
    key = (
        variant,
        int(cells_across),
        int(orifice_refinement),
        round(float(max_delta_t), 12),
        round(float(max_co), 12),
    )
    return _timestep_study(Path(path)).get(key)
