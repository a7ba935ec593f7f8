"""Each extension against the base model: per case, the ratio of its Q to the
base model's and the change of its static fractions; across cases, the
ratio's mean and spread, and whether the cases agree within their
uncertainties.

Plain tables in and out (a study's table, `study.collect`), so the report,
the docs and a notebook read the same numbers.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .markdown import table as markdown_table

#: a case's ratio departs from the others' mean by more than this many of its
#: own standard uncertainties: it breaks the pattern
OUTLIER_SCORE = 3.0


def ratios(done: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """One row per case (the `keys` that name it, e.g. insert.shape) and
    extension: Q_ratio = Q / Q_base with its uncertainty from both fits, and
    the static fractions' differences from the base model's."""
    base = done[done.model == "base"].set_index(keys)
    rows = []
    for model in sorted(set(done.model) - {"base"}):
        extension = done[done.model == model].set_index(keys)
        for key in extension.index.intersection(base.index):
            b, e = base.loc[key], extension.loc[key]
            ratio = e.Q / b.Q
            relative = np.hypot(e.Q_uncertainty / e.Q, b.Q_uncertainty / b.Q)
            rows.append(
                {
                    **dict(zip(keys, key if isinstance(key, tuple) else (key,))),
                    "model": model,
                    "Q": e.Q,
                    "Q_base": b.Q,
                    "Q_ratio": ratio,
                    "Q_ratio_uncertainty": ratio * relative,
                    "static_above_insert_change": e.static_above_insert - b.static_above_insert,
                    "static_rest_change": e.static_rest - b.static_rest,
                }
            )
    return pd.DataFrame(rows)


def spread(per_case: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """Per extension, across cases: the ratio's mean, its standard deviation,
    the cases' median uncertainty, and the case furthest from the others
    (its ratio's distance from the mean of the rest, in its own combined
    uncertainty). The pattern holds where that score is below OUTLIER_SCORE."""
    rows = []
    for model, group in per_case.groupby("model"):
        r = group.Q_ratio.to_numpy(float)
        u = group.Q_ratio_uncertainty.to_numpy(float)
        scores = np.full(len(r), np.nan)
        for i in range(len(r)):
            rest = np.delete(r, i)
            if len(rest) >= 2:
                rest_error = np.std(rest, ddof=1) / np.sqrt(len(rest))
                scores[i] = abs(r[i] - rest.mean()) / np.hypot(u[i], rest_error)
        worst = int(np.nanargmax(scores)) if np.isfinite(scores).any() else None
        rows.append(
            {
                "model": model,
                "cases": len(r),
                "Q_ratio_mean": float(r.mean()),
                "Q_ratio_std": float(np.std(r, ddof=1)) if len(r) > 1 else float("nan"),
                "Q_ratio_median_uncertainty": float(np.median(u)),
                "furthest": None if worst is None else " ".join(str(group.iloc[worst][k]) for k in keys),
                "furthest_score": float("nan") if worst is None else float(scores[worst]),
                "static_above_insert_change_mean": float(group.static_above_insert_change.mean()),
                "static_rest_change_mean": float(group.static_rest_change.mean()),
            }
        )
    result = pd.DataFrame(rows)
    if not result.empty:
        result["pattern_holds"] = result.furthest_score.fillna(0.0) < OUTLIER_SCORE
    return result


def _percent(value: float) -> str:
    return "" if value is None or not np.isfinite(value) else f"{100 * value:+.2f}%"


def _shared(row: pd.Series, cost: str, unit: str = "") -> str:
    """` + N shared`: the part of a case's cost in a spin-up it shared with
    other cases (run once for all of them), or nothing."""
    shared = row.get(f"shared_spin_up_{cost}")
    return f" + {shared:.0f}{unit} shared" if shared is not None and pd.notna(shared) and shared > 0 else ""


def markdown(done: pd.DataFrame, per_case: pd.DataFrame, summary: pd.DataFrame, keys: list[str]) -> str:
    """The cases, the ratios and their spread as Markdown tables, for docs/."""
    cases = markdown_table(
        [*keys, "model", "Q", "+-", "dt error", "mesh error", "static", "above insert", "elsewhere", "wall time"]
        + ["steps", "cells"],
        (
            [*(row[k] for k in keys), row.model, f"{row.Q:.3f}", f"{row.Q_uncertainty:.3f}"]
            + [_percent(row.get("Q_dt_error")), _percent(row.get("Q_mesh_error"))]
            + [f"{row.static_fraction:.4f}", f"{row.static_above_insert:.4f}", f"{row.static_rest:.4f}"]
            + [f"{row.wall_time:.0f} s{_shared(row, 'wall_time', ' s')}", f"{row.steps:.0f}{_shared(row, 'steps')}"]
            + [f"{row.cells:.0f}"]
            for _, row in done.sort_values([*keys, "model"]).iterrows()
        ),
    )
    ratios = markdown_table(
        [*keys, "model", "Q", "Q base", "Q / Q base", "static above, change", "elsewhere, change"],
        (
            [*(row[k] for k in keys), row.model, f"{row.Q:.3f}", f"{row.Q_base:.3f}"]
            + [f"{row.Q_ratio:.4f} +- {row.Q_ratio_uncertainty:.4f}"]
            + [f"{row.static_above_insert_change:+.3f}", f"{row.static_rest_change:+.3f}"]
            for _, row in per_case.iterrows()
        ),
    )
    spread = markdown_table(
        ["model", "cases", "mean Q / Q base", "std across cases", "median uncertainty", "furthest case (score)"],
        (
            [row.model, row.cases, f"{row.Q_ratio_mean:.4f}", f"{row.Q_ratio_std:.4f}"]
            + [f"{row.Q_ratio_median_uncertainty:.4f}", f"{row.furthest} ({row.furthest_score:.1f})"]
            for _, row in summary.iterrows()
        ),
    )
    lines = [*cases, "", *ratios, "", *spread]
    return "\n".join(lines) + "\n"
