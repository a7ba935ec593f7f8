#!/usr/bin/env python3
"""The 3d bin: the quarter domain against the full one, an eccentric outlet
(the half domain), and the cost of a 3d cell and step against the planar
silo's, on one rank and on two. Finished runs are reused.

    .venv/bin/python benchmarks/bin_validation.py --dir runs/bench-bin --record

Output: <dir>/<case>/ (the runs), the record docs/validation/bin.md.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import case, config, pipeline, run, walls  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.fields import cell_count  # noqa: E402
from pysilo.markdown import table  # noqa: E402

#: The small bin of tests/test_bin.py: 24 x 24 across, 36 high, filled to 30, a square outlet of 8
SMALL_BIN = {"geometry": "3d", "width": 24.0, "height": 36.0, "fill_height": 30.0, "orifice": 8.0}
BASE = {"insert": {"shape": "none"}, "mesh": {"cells_across": 24, "orifice_refinement": 0}}
CASES = {
    "quarter": {"silo": SMALL_BIN},
    "full": {"silo": SMALL_BIN, "mesh": {"half": False}},
    "eccentric": {"silo": {**SMALL_BIN, "outlet_x": 4.0}},
}
#: Fixed steps for the cost: the same number of steps of the same size in 2D and 3D
FIXED_STEPS = {"numerics": {"adjust_time_step": False, "delta_t": 0.02}, "run": {"end_time": 4.0}}


def merged(*parts: dict) -> dict:
    out: dict = {}
    for part in parts:
        for key, value in part.items():
            out[key] = {**out.get(key, {}), **value} if isinstance(value, dict) else value
    return out


def discharge(name: str, end_time: float, root: Path) -> results_module.Results:
    folder = root / name
    if not results_module.has_results(folder):
        data = merged(BASE, CASES[name], {"run": {"end_time": end_time, "stop_tolerance": 0}})
        pipeline.run_silo(config.from_mapping(data), folder, ranks=1, force=True, progress=False)
    return results_module.load(folder)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-bin"))
    parser.add_argument("--end-time", type=float, default=15.0)
    parser.add_argument("--record", action="store_true", help="write docs/validation/bin.md")
    args = parser.parse_args()

    found = {name: discharge(name, args.end_time, args.dir) for name in CASES}
    quarter, full = found["quarter"], found["full"]
    rows = []
    for name, r in found.items():
        q, s = r.flow_rate, r.static_fraction
        rows.append(
            [
                name,
                r.config.domain,
                r.cells,
                f"{q.Q:.2f} +- {q.uncertainty:.2f}",
                f"{100 * (q.Q / full.flow_rate.Q - 1):+.2f}%",
                f"{s.total:.4f}",
                " / ".join(f"{walls.largest(r.wall_stress)[w][0]:.2f}" for w in ("left", "right", "front")),
                f"{r.cost.wall_time:.0f}" if r.cost else "",
            ]
        )
    costs = []
    planar = merged({"insert": {"shape": "none"}}, FIXED_STEPS)
    for label, data, ranks in (
        ("planar reference silo, default mesh", planar, 1),
        ("3d bin, full domain", merged(BASE, CASES["full"], FIXED_STEPS), 1),
        ("3d bin, full domain", merged(BASE, CASES["full"], FIXED_STEPS), 2),
    ):
        folder = args.dir / "cost" / f"{label.split(',')[0].replace(' ', '-')}-np{ranks}"
        written = case.write_case(config.from_mapping(data), folder, force=True)
        r = run.run_case(written, ranks=ranks, progress=False)
        cells = cell_count(written)
        costs.append((label, ranks, cells, r.steps, r.wall_time, 1e6 * r.wall_time * ranks / (cells * r.steps)))
    per_planar = costs[0][5]
    cost_rows = [
        [label, ranks, cells, steps, f"{wall:.1f}", f"{per:.2f}", f"{per / per_planar:.2f}"]
        for label, ranks, cells, steps, wall, per in costs
    ]
    speedup = costs[1][4] / costs[2][4]
    text = "\n".join(
        [
            f"A bin 24 x 24 across and 36 high, filled to 30, with a square outlet of 8 (one cell a grain, no "
            f"refinement), base model from rest to t = {args.end_time:g}; Q is the whole bin's volume rate, against "
            "the full domain's. The eccentric outlet lies against the wall at x = 0 (its centre at x = 4), and its "
            "bin is meshed as the half mirrored across the depth. The walls' normal stress (p / (rho_s g d)) up "
            "their middle lines at t = 15, its largest on each: the left wall is the one the eccentric outlet "
            "lies against.",
            "",
            *table(
                [
                    "case",
                    "domain",
                    "cells",
                    "Q",
                    "against the full domain",
                    "static fraction",
                    "largest wall stress, left / right / front",
                    "wall time (s)",
                ],
                rows,
            ),
            "",
            f"The cost of a cell and step at fixed steps (200 of 0.02), one run after the other; core-microseconds "
            f"per cell and step (wall time times ranks), against the planar silo's. The 3d bin's speed-up on two "
            f"ranks: {speedup:.2f}.",
            "",
            *table(
                ["case", "ranks", "cells", "steps", "wall time (s)", "core-us per cell and step", "against planar"],
                cost_rows,
            ),
            "",
        ]
    )
    print(text)
    print(f"quarter against full: {100 * (quarter.flow_rate.Q / full.flow_rate.Q - 1):+.2f}%")
    if args.record:
        pictures = args.dir / "eccentric" / "pictures"
        for name, copy in (
            ("static_3d.png", "bin-eccentric-static.png"),
            ("wall_stress.png", "bin-eccentric-walls.png"),
        ):
            shutil.copy(pictures / name, record.RECORDS / copy)
        text += (
            "\nThe eccentric outlet's static grains and its walls' normal stress at t = 15:\n\n"
            "![static grains](bin-eccentric-static.png) ![wall stress](bin-eccentric-walls.png)\n"
        )
        (record.RECORDS / "bin.md").write_text(record.header("The 3d bin") + "\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
