#!/usr/bin/env python3
"""The optimiser's samplers compared at equal budgets on a measured landscape.

1. The 5 x 5 grid of benchmarks/optimise_vs_grid.py (the reference silo
   with the diamond, width 5 to 30, gap 2.34375 to 60, base model, default
   mesh, automatic stop) and the no-insert silo, run as one study (reused
   where done). Its table is written to tests/data/diamond-grid.csv, which
   the optimiser's tests read.
2. The surrogate: Q and the static fraction interpolated (cubic) over width
   and gap. The goal is the optimiser's default one: least static fraction
   at Q >= 0.95 of the no-insert Q.
3. Each sampler searches the surrogate for --budget designs over --seeds
   seeds: optuna's random sampler, its quasi-random (Sobol) one, TPE with
   the optimiser's settings (optimise.sampler), and a regular grid of as
   many designs. Printed and recorded: the designs each needed to reach the
   grid's best feasible static fraction (median and quartiles; a search
   that never reaches it counts as budget + 1) and the best found after
   12 designs.

    .venv/bin/python benchmarks/sampler_landscape.py [--jobs 2] [--seeds 20] [--budget 25] [--record]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import study as study_module  # noqa: E402
from pysilo.markdown import table as markdown_table  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from surrogate import Landscape  # noqa: E402

WIDTHS = (5.0, 30.0)
GAPS = (2.34375, 60.0)
KEPT = 0.95
GRID_TABLE = Path(__file__).resolve().parent.parent / "tests" / "data" / "diamond-grid.csv"
SAMPLERS = ("random", "sobol", "tpe", "grid")


def measured_grid(root: Path, jobs: int) -> pd.DataFrame:
    """The 5 x 5 grid and the no-insert silo (width 0), run or reused."""
    widths = [float(v) for v in np.linspace(*WIDTHS, 5)]
    gaps = [float(v) for v in np.linspace(*GAPS, 5)]
    cases = [{"insert.width": w, "insert.gap": g} for w in widths for g in gaps]
    cases.append({"insert.shape": "none"})
    study = study_module.Study("diamond-grid", {"insert": {"shape": "diamond", "top": None}}, explicit=cases)
    table = study_module.run_study(study, root, jobs=jobs)
    if not (table.status == "completed").all():
        failed = table[table.status != "completed"]
        raise SystemExit(f"grid cases not completed: {failed[['case', 'status', 'reason']].to_string()}")
    empty = table[table["insert.shape"] == "none"].iloc[0]
    grid = table[table["insert.shape"] != "none"]
    return pd.DataFrame(
        {
            "width": grid["insert.width"].astype(float),
            "gap": grid["insert.gap"].astype(float),
            "Q": grid.Q,
            "Q_uncertainty": grid.Q_uncertainty,
            "static_fraction": grid.static_fraction,
            "Q_empty": float(empty.Q),
            "static_fraction_empty": float(empty.static_fraction),
        }
    ).sort_values(["width", "gap"])


def searches(landscape: Landscape, sampler: str, seeds: int, budget: int) -> np.ndarray:
    """Best feasible static fraction after each design, one row a seed."""
    rows = []
    for seed in range(seeds):
        if sampler == "grid":
            designs = landscape.regular_designs(budget)
            rows.append(landscape.best_so_far(designs))
            continue
        rows.append(landscape.best_so_far(landscape.search(sampler, seed, budget)))
    return np.array(rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--budget", type=int, default=25)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-sampler-grid"))
    parser.add_argument("--record", action="store_true", help="write docs/validation/optimiser-samplers.md")
    args = parser.parse_args()

    grid = measured_grid(args.dir, args.jobs)
    GRID_TABLE.parent.mkdir(parents=True, exist_ok=True)
    grid.to_csv(GRID_TABLE, index=False)
    landscape = Landscape.from_table(grid, kept=KEPT)
    target = landscape.grid_best
    print(f"no-insert Q {landscape.q_empty:.3f}; the grid's best feasible static fraction {target:.5f}")

    rows = []
    for sampler in SAMPLERS:
        best = searches(landscape, sampler, args.seeds, args.budget)
        reached = np.where(best <= target, np.arange(1, args.budget + 1), args.budget + 1).min(axis=1)
        at_12 = best[:, min(12, args.budget) - 1]
        q1, median, q3 = np.percentile(reached, [25, 50, 75])
        rows.append(
            [
                sampler,
                f"{median:g}",
                f"{q1:g} to {q3:g}",
                f"{np.mean(reached <= args.budget):.0%}",
                f"{np.median(at_12):.5f}",
                f"{np.percentile(at_12, 25):.5f} to {np.percentile(at_12, 75):.5f}",
            ]
        )
    header = [
        "sampler",
        "designs to the grid's best (median)",
        "quartiles",
        f"seeds reaching it within {args.budget}",
        "best after 12 (median)",
        "quartiles",
    ]
    seeds = "one (a regular grid has no seed)" if args.seeds == 1 else f"{args.seeds}"
    lines = [
        f"The surrogate of the measured 5 x 5 grid (cubic in width and gap; {len(grid)} runs of the reference "
        f"silo with the diamond, base model, default mesh): least static fraction at Q >= {KEPT:g} of the "
        f"no-insert Q ({landscape.q_empty:.3f}). The grid's best feasible design: static fraction {target:.5f}. "
        f"Budget {args.budget} designs, {seeds} seeds; the regular grid is the same for every seed. A search that "
        f"never reaches the grid's best counts as {args.budget + 1} designs.",
        "",
        *markdown_table(header, rows),
    ]
    # the optimiser's default budget: do the designs after the random start beat it?
    budget, startup = 12, max(3, 12 // 3)
    for sampler in ("tpe", "random"):
        wins = 0
        for seed in range(args.seeds):
            values = [landscape.value(w, g) for w, g in landscape.search(sampler, seed, budget, startup)]
            wins += min(values[startup:]) < min(values[:startup])
        lines.append(
            f"\nAt {budget} designs, the first {startup} random: with {sampler}, the last {budget - startup} beat the "
            f"first {startup} in {wins} of {args.seeds} seeds."
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if args.record:
        (record.RECORDS / "optimiser-samplers.md").write_text(
            record.header("The optimiser's samplers on the measured landscape") + "\n" + text
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
