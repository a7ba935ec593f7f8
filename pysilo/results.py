"""A run's results as one typed object, and the one place that writes and
reads them (results.json in the case folder)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from . import config as config_module
from . import mesh_error
from .config import RunConfig

RESULTS_NAME = "results.json"


@dataclass(frozen=True)
class FlowRate:
    """Q fitted over a steady window, with its uncertainty: the larger of the
    fit's standard error and half the difference of the two halves' rates."""

    Q: float
    uncertainty: float
    window: tuple[float, float]
    first_half: float
    second_half: float
    fit_standard_error: float
    overshoot: tuple[float, float] | None = None
    """The transient left out ahead of the window (from, to), if any: a
    start-up overshoot from rest, the switch's transient after a spin-up."""

    @property
    def settled_span(self) -> float:
        """How long the rate has been within the band: the window and the
        transient left out ahead of it."""
        start = self.overshoot[0] if self.overshoot else self.window[0]
        return self.window[1] - start

    @property
    def halves_difference(self) -> float:
        return abs(self.first_half - self.second_half) / max(abs(self.Q), 1e-300)


@dataclass(frozen=True)
class StaticFraction:
    """Share of the grains slower than post.STATIC_SPEED at `time`: in all,
    above the insert (above any of several), and elsewhere."""

    time: float
    total: float
    above_insert: float
    rest: float
    above_each: tuple[float, ...] = ()
    """With several inserts, the share above each (in the order given)."""
    zones: dict[str, float] = field(default_factory=dict)
    """The static grains by where they sit (post.static_zones), each a share
    of all the grains: above_insert, corners, walls, elsewhere."""
    wall_moving_share: float = float("nan")
    """The share of the grains next to the walls that move: the flow
    pattern's criterion (engineering.MASS_FLOW_WALL_SHARE)."""


@dataclass
class RunRecord:
    """One run of the solver on a case (run.run_case): how far it got and what it cost."""

    case: str
    ranks: int
    start_time: float
    end_time: float
    reached_time: float
    steps: int
    wall_time: float
    status: str
    """'completed', 'converged' (stopped once Q had converged), 'interrupted'
    or 'diverged'."""

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class Cost:
    """What the run cost (RunRecord's figures)."""

    steps: int
    wall_time: float
    ranks: int = 1
    status: str = "completed"
    reached_time: float | None = None
    #: A spin-up that this run continued and that ran once for all the
    #: cases sharing it (a study's): its steps and wall time, which `steps`
    #: and `wall_time` leave out (0: none, or the run's own, counted in them)
    shared_spin_up_steps: int = 0
    shared_spin_up_wall_time: float = 0.0


@dataclass(frozen=True)
class Results:
    """Q, the static fractions, the pictures (paths relative to the case) and
    the cost of one run, with the configuration that made them."""

    config: RunConfig
    flow_rate: FlowRate
    static_fraction: StaticFraction
    cells: int
    pictures: tuple[str, ...]
    cost: Cost | None = None
    spin_up_end: float = 0.0
    """When the extension took over from the base model's spin-up (0: none)."""
    fill_bulk: float = float("nan")
    """The grains at the start, the whole silo's, as a bulk area (planar,
    per unit depth) or volume (axisymmetric) at phi_max, as Q counts them."""
    bulk_at_static: float = float("nan")
    """The same at the static fraction's time."""
    wall_stress: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    """Per side wall, (y, normal stress) up its middle line at the static
    fraction's time (walls.wall_stress)."""

    @property
    def model(self) -> str:
        return self.config.model

    def to_mapping(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "config": self.config.to_mapping(),
            "model": self.model,
            # Q and the static fractions are the whole silo's on either
            "domain": self.config.domain,
            "rheology": asdict(self.config.rheology),
            "flow_rate": {
                **asdict(self.flow_rate),
                "window": list(self.flow_rate.window),
                "halves_difference": self.flow_rate.halves_difference,
            },
            "static_fraction": asdict(self.static_fraction),
            "cells": self.cells,
            "pictures": list(self.pictures),
            "spin_up_end": self.spin_up_end,
            "start": self.config.start,
            "fill_bulk": self.fill_bulk,
            "bulk_at_static": self.bulk_at_static,
            "wall_stress": {name: [list(point) for point in points] for name, points in self.wall_stress.items()},
        }
        error = mesh_error.estimate(self.config)
        data["mesh_error"] = {
            **asdict(error),
            "Q_converged": error.corrected(self.flow_rate.Q),
            "Q_converged_uncertainty": error.corrected_uncertainty(self.flow_rate.Q, self.flow_rate.uncertainty),
        }
        if self.config.material is not None:
            from .engineering import engineering

            data["engineering"] = asdict(engineering(self))
        if self.cost is not None:
            data["cost"] = asdict(self.cost)
        return data

    @classmethod
    def from_mapping(cls, data: dict[str, Any]) -> Results:
        q = dict(data["flow_rate"])
        q.pop("halves_difference", None)
        q["window"] = tuple(q["window"])
        if q.get("overshoot") is not None:
            q["overshoot"] = tuple(q["overshoot"])
        cost = data.get("cost")
        return cls(
            config=config_module.from_mapping(data["config"]),
            flow_rate=FlowRate(**q),
            static_fraction=_static_fraction(data["static_fraction"]),
            cells=int(data["cells"]),
            pictures=tuple(data["pictures"]),
            cost=None if cost is None else Cost(**{k: cost[k] for k in Cost.__dataclass_fields__ if k in cost}),
            spin_up_end=float(data.get("spin_up_end", 0.0)),
            fill_bulk=float(data.get("fill_bulk", float("nan"))),
            bulk_at_static=float(data.get("bulk_at_static", float("nan"))),
            wall_stress={
                name: [(float(y), float(p)) for y, p in points] for name, points in data.get("wall_stress", {}).items()
            },
        )

    def save(self, case: Path) -> Path:
        path = Path(case) / RESULTS_NAME
        path.write_text(json.dumps(self.to_mapping(), indent=2))
        return path


def _static_fraction(data: dict[str, Any]) -> StaticFraction:
    values = dict(data)
    values["above_each"] = tuple(values.get("above_each", ()))
    return StaticFraction(**values)


def has_results(case: Path) -> bool:
    return (Path(case) / RESULTS_NAME).is_file()


def load(case: Path) -> Results:
    """The results a finished run wrote into `case`."""
    path = Path(case) / RESULTS_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: the run in {case} has not been post-processed")
    return Results.from_mapping(json.loads(path.read_text()))
