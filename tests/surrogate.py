"""A design landscape interpolated from a measured grid (tests/data/diamond-grid.csv,
written by benchmarks/sampler_landscape.py): the optimiser's samplers are
compared and tested on it without running a silo."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.interpolate import RegularGridInterpolator

from pysilo import optimise

GRID_TABLE = Path(__file__).resolve().parent / "data" / "diamond-grid.csv"


@dataclass
class Landscape:
    """Q and the static fraction over insert width and gap (cubic between
    the measured points); the goal: least static fraction at Q >= kept of the
    no-insert Q."""

    widths: np.ndarray
    gaps: np.ndarray
    q: np.ndarray
    static: np.ndarray
    q_empty: float
    kept: float = 0.95

    @classmethod
    def from_table(cls, table: pd.DataFrame, kept: float = 0.95) -> Landscape:
        widths, gaps = np.unique(table.width), np.unique(table.gap)
        ordered = table.sort_values(["width", "gap"])
        shape = (len(widths), len(gaps))
        return cls(
            widths,
            gaps,
            ordered.Q.to_numpy().reshape(shape),
            ordered.static_fraction.to_numpy().reshape(shape),
            float(table.Q_empty.iloc[0]),
            kept,
        )

    @classmethod
    def measured(cls, kept: float = 0.95) -> Landscape:
        return cls.from_table(pd.read_csv(GRID_TABLE), kept)

    def __post_init__(self) -> None:
        axes = (self.widths, self.gaps)
        self._q = RegularGridInterpolator(axes, self.q, method="cubic")
        self._static = RegularGridInterpolator(axes, self.static, method="cubic")

    def __call__(self, width: float, gap: float) -> tuple[float, float]:
        point = [[width, gap]]
        return float(self._q(point)[0]), float(self._static(point)[0])

    @property
    def grid_best(self) -> float:
        """The measured grid's best feasible static fraction."""
        feasible = self.q >= self.kept * self.q_empty
        return float(self.static[feasible].min())

    def value(self, width: float, gap: float) -> float:
        """The design's static fraction where it keeps the flow, else inf."""
        q, static = self(width, gap)
        return static if q >= self.kept * self.q_empty else math.inf

    def best_so_far(self, designs: list[tuple[float, float]]) -> np.ndarray:
        return np.minimum.accumulate([self.value(w, g) for w, g in designs])

    def search(self, kind: str, seed: int, budget: int, startup: int | None = None) -> list[tuple[float, float]]:
        """The designs the optimiser's sampler `kind` asks for, in order, told
        the surrogate's answers as the optimiser tells them (the flow a
        constraint)."""
        import optuna
        from optuna.distributions import FloatDistribution

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        startup = startup if startup is not None else max(3, budget // 3)
        space = {
            "width": FloatDistribution(float(self.widths[0]), float(self.widths[-1])),
            "gap": FloatDistribution(float(self.gaps[0]), float(self.gaps[-1])),
        }
        designs = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # optuna's experimental-feature notes (the QMC sampler)
            study = optuna.create_study(sampler=optimise.make_sampler(seed, startup, kind))
            for _ in range(budget):
                trial = study.ask(space)
                width, gap = trial.params["width"], trial.params["gap"]
                q, static = self(width, gap)
                trial.set_constraint("flow", self.kept - q / self.q_empty)
                study.tell(trial, static)
                designs.append((width, gap))
        return designs

    def regular_designs(self, budget: int) -> list[tuple[float, float]]:
        """A regular n x m grid of at most `budget` designs over the space."""
        n = int(math.isqrt(budget))
        m = budget // n
        return [
            (float(w), float(g))
            for w in np.linspace(self.widths[0], self.widths[-1], n)
            for g in np.linspace(self.gaps[0], self.gaps[-1], m)
        ]
