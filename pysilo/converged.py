"""A converged Q on request: the scene on its own mesh (the case folder, as
`pysilo run` writes it) and on the edge family's next two levels (one and
two more levels of cells around the orifice's edges, at the family's
Courant limit), extrapolated at the order the three meshes give.

The mesh error sits at the orifice's two edges and falls as a power of
their smallest cell (docs/accuracy.md), whose order depends on the scene
(0.8 to 1.7 on the scene ladders), so three meshes are needed for the
scene's own order. The finer meshes start from the first mesh's settled
flow (mapped onto them) rather than from rest: they run RELAXATION for the
flow at the refined edges to adjust and MEASURE more, and all three meshes'
Q is taken over that last stretch. On the reference silo that costs a
third of running the finer meshes from rest and leaves them 0.2% to 0.3%
low (MAPPED_START_BIAS), which the uncertainty carries."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import shutil
import statistics
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import case as case_module
from . import foam, mesh_error, pipeline, post, run
from . import results as results_module
from .config import ConfigError, RunConfig
from .fields import binned_outflow, cell_count, complete_field_times
from .numerics import EDGE_FAMILY_MAX_CO

CONVERGED_NAME = "converged.json"
#: The finer meshes' cases, inside the run's own case folder
FINER = ("finer", "finest")
#: A finer mesh's record, once it has run and been measured
MESH_RUN_NAME = "mesh_run.json"
#: Simulated time a finer mesh runs from the first mesh's flow before its Q
#: counts, and the time its Q is measured over
RELAXATION = 5.0
MEASURE = 5.0
#: A finer mesh started from the first mesh's flow runs low by this share
#: over the measured stretch (the reference silo, against the same mesh
#: from rest: 0.23% at one edge level, 0.30% at two)
MAPPED_START_BIAS = 0.003


@dataclass(frozen=True)
class MeshRun:
    """One mesh: its edge levels, Q over the common window with the fit's
    uncertainty, where it started (0: from rest) and what it cost."""

    folder: str
    edge_refinement: int
    Q: float
    uncertainty: float
    start: float
    steps: int
    wall_time: float
    cells: int


@dataclass(frozen=True)
class ConvergedQ:
    """The extrapolated Q with its uncertainty, the three meshes, and the
    cost (wall time of all against the first mesh's alone)."""

    Q: float
    uncertainty: float
    order: float
    window: tuple[float, float]
    runs: tuple[MeshRun, ...]
    error_model_Q: float | None
    """The error model's converged Q from the first mesh alone, to compare."""
    method: str
    """How Q was extrapolated: the three meshes' own order, or (where they
    do not converge monotonically) the two finest at the ladders' median."""

    @property
    def wall_time(self) -> float:
        return sum(r.wall_time for r in self.runs)

    @property
    def cost_ratio(self) -> float:
        return self.wall_time / self.runs[0].wall_time if self.runs[0].wall_time > 0 else math.nan

    @property
    def first_mesh_error(self) -> float:
        """The first mesh's Q against the converged Q, over the same window."""
        return self.runs[0].Q / self.Q - 1

    def to_mapping(self) -> dict:
        return {
            **asdict(self),
            "window": list(self.window),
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
    """The ladders' median observed order: a two-level scene's."""
    orders = family_orders(path)
    return float(statistics.median(orders)) if orders else mesh_error.EDGE_FAMILY_ORDER


def extrapolate(coarse: float, fine: float, order: float) -> float:
    """The converged Q of two meshes whose smallest cells differ by 2."""
    return fine + (fine - coarse) / (2**order - 1)


def richardson(coarse: float, fine: float, finest: float) -> tuple[float, float] | None:
    """The converged Q and the order of three meshes whose smallest cells
    halve from one to the next; None where the steps do not shrink
    monotonically (no order to take)."""
    first, second = fine - coarse, finest - fine
    if first * second <= 0 or abs(second) >= abs(first):
        return None
    order = math.log2(first / second)
    return extrapolate(fine, finest, order), order


def finer_config(config: RunConfig, levels: int = 1, end_time: float | None = None) -> RunConfig:
    """The edge family's mesh `levels` above `config`'s, at its Courant
    limit; to `end_time` without an automatic stop where given."""
    mesh = dataclasses.replace(config.mesh, edge_refinement=config.mesh.edge_refinement + levels)
    numerics = dataclasses.replace(config.numerics, max_co=min(config.numerics.max_co, EDGE_FAMILY_MAX_CO))
    finer = dataclasses.replace(config, mesh=mesh, numerics=numerics)
    if end_time is not None:
        finer = dataclasses.replace(finer, end_time=end_time, stop_tolerance=0.0)
    return finer.validate()


#: The shortest run.end_time the first mesh can have: a settled flow for the
#: finer meshes to start from, and RELAXATION + MEASURE after it
MIN_END_TIME = 2 * (RELAXATION + MEASURE)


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
    if config.end_time < MIN_END_TIME:
        raise ConfigError(
            f"--converged with run.end_time = {config.end_time:g}: the finer meshes start from the first mesh's "
            f"settled flow and run {RELAXATION + MEASURE:g} more, which needs run.end_time >= {MIN_END_TIME:g}"
        )
    model = mesh_error.error_model()
    angle = config.scene.silo.hopper_angle
    if model is not None and angle < model.hopper_angle_range[0] - 1e-9:
        raise ConfigError(
            f"--converged with silo.hopper_angle = {angle:g}: the edge family converges at a known order only "
            f"from {model.hopper_angle_range[0]:g} to 90 degrees (on a 45-degree hopper Q falls and rises again "
            "with the edge levels; docs/accuracy.md), so the meshes do not give the converged Q there"
        )
    finer_config(config, len(FINER))  # the finest mesh's own checks


def _first(
    config: RunConfig, folder: Path, *, ranks: int | None, force: bool, progress: bool
) -> results_module.Results:
    """Run (or reuse, or resume) the scene's own mesh in `folder`."""
    if force or not results_module.has_results(folder):
        resume = run.can_resume(folder) and not force
        silo = pipeline.run_silo(
            None if resume else config, folder, ranks=ranks, resume=resume, force=force, progress=progress
        )
        if silo.interrupted:
            raise KeyboardInterrupt
    return results_module.load(folder)


#: The first mesh's rate, in bins of SETTLED_BIN, must stay within
#: SETTLED_TOLERANCE of its mean over the finer meshes' span: a finer mesh's
#: Q is compared with the first's over the same stretch, which holds only
#: where the discharge is steady there
SETTLED_BIN = 2.5
SETTLED_TOLERANCE = 0.01


def start_time(folder: Path, config: RunConfig, results: results_module.Results) -> str:
    """The first mesh's written time the finer meshes start from: the first
    inside its steady window after which its rate stays settled for
    RELAXATION + MEASURE."""
    span = RELAXATION + MEASURE
    t, mass = post.whole_silo_mass(folder, config)
    written = complete_field_times(folder)
    for name in written:
        start = float(name)
        if start < results.flow_rate.window[0] - 1e-9 or start + span > t[-1] + 1e-9:
            continue
        rate = binned_outflow(t, mass, start + np.arange(0.0, span + 1e-9, SETTLED_BIN), SETTLED_BIN)
        if np.ptp(rate) <= SETTLED_TOLERANCE * abs(rate.mean()):
            return name
    raise ConfigError(
        f"{folder}: the first mesh's outflow rate does not stay within {SETTLED_TOLERANCE:.0%} for "
        f"{span:g} after any written time from its steady window's start (t = {results.flow_rate.window[0]:g}) "
        f"to its end (t = {t[-1]:g}), so the finer meshes have no steady discharge to start from; raise "
        "run.end_time (or lower run.stop_tolerance) and run again with --force"
    )


def _mapped(folder: Path) -> Path:
    return folder / "mapped"


def _finer(
    config: RunConfig, folder: Path, first: Path, start: str, *, ranks: int | None, force: bool, progress: bool
) -> run.RunRecord | None:
    """Run (or reuse, or resume) a finer mesh in `folder`, started from the
    first mesh's flow at `start`; None where it had run."""
    if not force and (folder / MESH_RUN_NAME).is_file():
        return None
    if force or not _mapped(folder).is_file():
        case_module.write_case(config, folder, force=True)
        field_files = [f for f in (folder / "0").iterdir() if f.is_file()]
        (folder / start).mkdir()
        for f in field_files:
            shutil.copy(f, folder / start / f.name)
        # consistent: the meshes share the domain and differ at the edges only
        foam.run(["mapFields", str(first.resolve()), "-sourceTime", start, "-consistent"], folder, "mapFields")
        _mapped(folder).write_text(start)
    if ranks is None:
        ranks = run.ranks_for(cell_count(folder))
    record = run.run_case(folder, ranks=ranks, resume=True, progress=progress)
    if record.status == "interrupted":
        raise KeyboardInterrupt
    return record


def _measure(folder: Path, config: RunConfig, window: tuple[float, float]) -> tuple[float, float]:
    phi_rho_s = config.rheology.phi_max * config.rheology.rho_s
    t, mass = post.whole_silo_mass(folder, config)
    rate = post.rate_over(t, mass, phi_rho_s, window)
    return rate.Q, rate.uncertainty


def run_converged(
    config: RunConfig,
    folder: Path | str,
    *,
    ranks: int | None = None,
    force: bool = False,
    progress: bool = True,
) -> ConvergedQ:
    """Run `config` in `folder` (as `pysilo run` would) and its two finer
    edge meshes in `folder`/finer and `folder`/finest from its flow,
    extrapolate, and write `folder`/converged.json. A finished mesh is
    reused and an interrupted one resumed; `force` runs them all again."""
    check(config)
    folder = Path(folder)
    if not force and is_done(folder):
        return load(folder)
    results = _first(config, folder, ranks=ranks, force=force, progress=progress)
    start = start_time(folder, config, results)
    window = (float(start) + RELAXATION, float(start) + RELAXATION + MEASURE)
    q, u = _measure(folder, config, window)
    cost = results.cost
    runs = [
        MeshRun(
            str(folder),
            config.mesh.edge_refinement,
            q,
            u,
            0.0,
            cost.steps if cost else 0,
            cost.wall_time if cost else 0.0,
            results.cells,
        )
    ]
    for levels, name in enumerate(FINER, start=1):
        finer = finer_config(config, levels, end_time=window[1])
        where = folder / name
        record = _finer(finer, where, folder, start, ranks=ranks, force=force, progress=progress)
        if record is None:
            runs.append(MeshRun(**json.loads((where / MESH_RUN_NAME).read_text())))
            continue
        q, u = _measure(where, finer, window)
        mesh = MeshRun(
            str(where),
            finer.mesh.edge_refinement,
            q,
            u,
            float(start),
            record.steps,
            record.wall_time,
            cell_count(where),
        )
        (where / MESH_RUN_NAME).write_text(json.dumps(asdict(mesh), indent=2))
        runs.append(mesh)
    result = _extrapolated(runs, window, mesh_error.estimate(config).corrected(results.flow_rate.Q))
    (folder / CONVERGED_NAME).write_text(json.dumps(result.to_mapping(), indent=2))
    return result


def _extrapolated(runs: list[MeshRun], window: tuple[float, float], error_model_Q: float | None) -> ConvergedQ:
    """The three meshes' converged Q; its uncertainty their own carried
    through the extrapolation, the mapped start's bias on the finer meshes
    and (where they give no order) the spread over the ladders' orders."""
    values = [r.Q for r in runs]
    three = richardson(*values)
    if three is not None:
        q, order = three
        spread = 0.0
        method = f"three meshes, their own order {order:.2f}"

        def again(v: list[float]) -> float:
            answer = richardson(*v)
            return answer[0] if answer is not None else q
    else:
        order = family_order()
        low, high = order_range()
        q = extrapolate(values[1], values[2], order)
        spread = 0.5 * abs(extrapolate(values[1], values[2], low) - extrapolate(values[1], values[2], high))
        method = (
            f"the three meshes' Q ({', '.join(f'{v:.3f}' for v in values)}) do not converge monotonically: "
            f"the two finest at the ladders' median order {order:.2f}"
        )

        def again(v: list[float]) -> float:
            return extrapolate(v[1], v[2], order)

    squares = 0.0
    for k, r in enumerate(runs):
        step = 1e-4 * max(abs(r.Q), 1e-12)
        moved = list(values)
        moved[k] += step
        squares += ((again(moved) - q) / step * r.uncertainty) ** 2
    # the mapped start's bias is one for the finer meshes: it moves them together
    biased = [v * (1 + MAPPED_START_BIAS) if r.start > 0 else v for v, r in zip(values, runs)]
    bias = abs(again(biased) - q)
    return ConvergedQ(
        Q=q,
        uncertainty=math.sqrt(squares) + bias + spread,
        order=order,
        window=window,
        runs=tuple(runs),
        error_model_Q=error_model_Q,
        method=method,
    )


def is_done(folder: Path | str) -> bool:
    return (Path(folder) / CONVERGED_NAME).is_file()


def load(folder: Path | str) -> ConvergedQ:
    """The converged Q that run_converged wrote into `folder`."""
    data = json.loads((Path(folder) / CONVERGED_NAME).read_text())
    return ConvergedQ(
        Q=data["Q"],
        uncertainty=data["uncertainty"],
        order=data["order"],
        window=tuple(data["window"]),  # type: ignore[arg-type]
        runs=tuple(MeshRun(**r) for r in data["runs"]),
        error_model_Q=data.get("error_model_Q"),
        method=data["method"],
    )
