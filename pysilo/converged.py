"""A converged Q on request: the scene on its own mesh (the case folder,
as `pysilo run` writes it) and on the edge family's next level (its
`finer` folder) (one more level of cells around the orifice's edges,
at the family's Courant limit), extrapolated at the order the scene ladders observed.

The mesh error sits at the orifice's two edges and falls as a power of
their smallest cell (docs/accuracy.md), so two meshes of that family and
the order measured on the scene ladders (their median) give the converged
Q; its uncertainty is the spread of the orders the ladders observed, plus
the two runs' own."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import statistics
from dataclasses import asdict, dataclass
from pathlib import Path

from . import mesh_error, pipeline, run
from . import results as results_module
from .config import ConfigError, RunConfig
from .numerics import EDGE_FAMILY_MAX_CO

CONVERGED_NAME = "converged.json"
#: The finer mesh's case, inside the run's own case folder
FINER = "finer"


@dataclass(frozen=True)
class MeshRun:
    """One mesh of the pair: its edge levels, Q, and what it cost."""

    folder: str
    edge_refinement: int
    Q: float
    uncertainty: float
    steps: int
    wall_time: float
    cells: int


@dataclass(frozen=True)
class ConvergedQ:
    """The extrapolated Q with its uncertainty, the two runs, and the cost
    (wall time of both against the coarser run's alone)."""

    Q: float
    uncertainty: float
    order: float
    order_range: tuple[float, float]
    runs: tuple[MeshRun, MeshRun]
    error_model_Q: float | None
    """The error model's converged Q from the coarser run alone, to compare."""

    @property
    def wall_time(self) -> float:
        return sum(r.wall_time for r in self.runs)

    @property
    def cost_ratio(self) -> float:
        return self.wall_time / self.runs[0].wall_time if self.runs[0].wall_time > 0 else math.nan

    def to_mapping(self) -> dict:
        return {
            **asdict(self),
            "order_range": list(self.order_range),
            "runs": [asdict(r) for r in self.runs],
            "wall_time": self.wall_time,
            "cost_ratio": self.cost_ratio,
        }


def family_orders(path: Path = mesh_error.SCENE_LADDERS) -> list[float]:
    """The orders the scene ladders observed where three levels gave them
    (empty where the table is missing)."""
    if not Path(path).is_file():
        return []
    with open(path, newline="") as handle:
        return sorted(
            {
                float(r["order"])
                for r in csv.DictReader(handle)
                if r.get("order") and r.get("reference") == "three-level Richardson"
            }
        )


def order_range(path: Path = mesh_error.SCENE_LADDERS) -> tuple[float, float]:
    """The smallest and largest order the scene ladders observed (the
    reference silo's family order where the table is missing)."""
    orders = family_orders(path) or [mesh_error.EDGE_FAMILY_ORDER]
    return orders[0], orders[-1]


def family_order(path: Path = mesh_error.SCENE_LADDERS) -> float:
    """The order the two meshes are extrapolated at: the median of the
    ladders' observed orders, as their two-level scenes are."""
    orders = family_orders(path)
    return float(statistics.median(orders)) if orders else mesh_error.EDGE_FAMILY_ORDER


def extrapolate(coarse: float, fine: float, order: float) -> float:
    """The converged Q of two meshes whose smallest cells differ by 2."""
    return fine + (fine - coarse) / (2**order - 1)


def finer_config(config: RunConfig) -> RunConfig:
    """The edge family's next mesh: one more edge level, at its Courant limit."""
    mesh = dataclasses.replace(config.mesh, edge_refinement=config.mesh.edge_refinement + 1)
    numerics = dataclasses.replace(config.numerics, max_co=min(config.numerics.max_co, EDGE_FAMILY_MAX_CO))
    return dataclasses.replace(config, mesh=mesh, numerics=numerics).validate()


def check(config: RunConfig) -> None:
    """Refuse, before anything runs, a configuration the edge family does not converge."""
    if config.model not in mesh_error.MODELLED:
        raise ConfigError(f"--converged with run.model = {config.model!r}: {mesh_error.estimate(config).reason}")
    if config.mesh.orifice_refinement < 1:
        raise ConfigError(
            "--converged refines the orifice's edges, which needs mesh.orifice_refinement >= 1 "
            f"(got {config.mesh.orifice_refinement})"
        )
    if config.mesh.edge_refinement and config.numerics.max_co > EDGE_FAMILY_MAX_CO + 1e-12:
        raise ConfigError(
            f"--converged: numerics.max_co = {config.numerics.max_co:g} is above the edge family's "
            f"{EDGE_FAMILY_MAX_CO:g} on a mesh with edge levels; leave it unset"
        )
    model = mesh_error.error_model()
    angle = config.scene.silo.hopper_angle
    if model is not None and angle < model.hopper_angle_range[0] - 1e-9:
        raise ConfigError(
            f"--converged with silo.hopper_angle = {angle:g}: the edge family converges at a known order only "
            f"from {model.hopper_angle_range[0]:g} to 90 degrees (on a 45-degree hopper Q falls and rises again "
            "with the edge levels; docs/accuracy.md), so two meshes do not give the converged Q there"
        )
    finer_config(config)  # the finer mesh's own checks


def _one(config: RunConfig, folder: Path, *, ranks: int | None, force: bool, progress: bool) -> MeshRun:
    """Run (or reuse, or resume) one mesh of the pair in `folder`."""
    if force or not results_module.has_results(folder):
        resume = run.can_resume(folder) and not force
        silo = pipeline.run_silo(
            None if resume else config, folder, ranks=ranks, resume=resume, force=force, progress=progress
        )
        if silo.interrupted:
            raise KeyboardInterrupt
    results = results_module.load(folder)
    cost = results.cost
    return MeshRun(
        folder=str(folder),
        edge_refinement=results.config.mesh.edge_refinement,
        Q=results.flow_rate.Q,
        uncertainty=results.flow_rate.uncertainty,
        steps=cost.steps if cost else 0,
        wall_time=cost.wall_time if cost else 0.0,
        cells=results.cells,
    )


def run_converged(
    config: RunConfig,
    folder: Path | str,
    *,
    ranks: int | None = None,
    force: bool = False,
    progress: bool = True,
) -> ConvergedQ:
    """Run `config` in `folder` (as `pysilo run` would) and its finer edge
    mesh in `folder`/finer, extrapolate, and write `folder`/converged.json.
    A finished mesh is reused and an interrupted one resumed; `force`
    runs both again."""
    check(config)
    folder = Path(folder)
    if not force and is_done(folder):
        return load(folder)
    coarse = _one(config, folder, ranks=ranks, force=force, progress=progress)
    fine = _one(finer_config(config), folder / FINER, ranks=ranks, force=force, progress=progress)
    p = family_order()
    low, high = order_range()
    q = extrapolate(coarse.Q, fine.Q, p)
    spread = 0.5 * abs(extrapolate(coarse.Q, fine.Q, low) - extrapolate(coarse.Q, fine.Q, high))
    uncertainty = spread + fine.uncertainty * (1 + 1 / (2**p - 1)) + coarse.uncertainty / (2**p - 1)
    result = ConvergedQ(
        Q=q,
        uncertainty=uncertainty,
        order=p,
        order_range=(low, high),
        runs=(coarse, fine),
        error_model_Q=mesh_error.estimate(config).corrected(coarse.Q),
    )
    (folder / CONVERGED_NAME).write_text(json.dumps(result.to_mapping(), indent=2))
    return result


def is_done(folder: Path | str) -> bool:
    return (Path(folder) / CONVERGED_NAME).is_file()


def load(folder: Path | str) -> ConvergedQ:
    """The converged Q that run_converged wrote into `folder`."""
    data = json.loads((Path(folder) / CONVERGED_NAME).read_text())
    runs = tuple(MeshRun(**r) for r in data["runs"])
    return ConvergedQ(
        Q=data["Q"],
        uncertainty=data["uncertainty"],
        order=data["order"],
        order_range=tuple(data["order_range"]),
        runs=runs,  # type: ignore[arg-type]
        error_model_Q=data.get("error_model_Q"),
    )
