#!/usr/bin/env python3
"""Beverloo's law in three dimensions: a cylindrical bin (silo.geometry 3d,
silo.section circle) with circular outlets of several diameters D on one
mesh, Q (the volume rate) fitted to C (D - k d)^b. Beverloo's b is 5/2.
Finished runs are reused.

    .venv/bin/python benchmarks/beverloo_3d.py --dir runs/bench-beverloo-3d --record

Output: <dir>/D<diameter>/ (the runs), the record docs/validation/beverloo-3d.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402
from beverloo import fit  # noqa: E402

from pysilo import config, pipeline  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.execution import run_all  # noqa: E402
from pysilo.markdown import table  # noqa: E402

#: The bin: 36 across, 40 high, filled to 34
BIN = {"geometry": "3d", "section": "circle", "width": 36.0, "height": 40.0, "fill_height": 34.0}


def one(job: tuple[float, int, float, Path]) -> dict:
    diameter, cells_across, end_time, folder = job
    if not results_module.has_results(folder):
        data = {
            "silo": {**BIN, "orifice": diameter},
            "insert": {"shape": "none"},
            "mesh": {"cells_across": cells_across, "orifice_refinement": 0},
            "run": {"end_time": end_time, "stop_tolerance": 0},
        }
        pipeline.run_silo(config.from_mapping(data), folder, ranks=1, force=True, progress=False)
    r = results_module.load(folder)
    return {
        "silo.orifice": diameter,
        "Q": r.flow_rate.Q,
        "Q_uncertainty": r.flow_rate.uncertainty,
        "window": f"{r.flow_rate.window[0]:.1f} to {r.flow_rate.window[1]:.1f}",
        "cells": r.cells,
        "wall_time": r.cost.wall_time if r.cost else float("nan"),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diameters", type=float, nargs="+", default=[6.0, 8.0, 10.0, 12.0])
    parser.add_argument("--cells-across", type=int, default=72, help="cells across the bin's diameter")
    parser.add_argument("--end-time", type=float, default=20.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-beverloo-3d"))
    parser.add_argument("--record", action="store_true", help="write docs/validation/beverloo-3d.md")
    args = parser.parse_args()

    jobs = [(d, args.cells_across, args.end_time, args.dir / f"D{d:g}") for d in args.diameters]
    rows = pd.DataFrame(run_all(one, jobs, args.jobs, name="outlets", label=lambda j: f"D = {j[0]:g}"))
    (c, k, b), (dc, dk, db), residuals = fit(rows, exponent=2.5)
    dx = BIN["width"] / args.cells_across
    lines = [
        f"A cylindrical bin {BIN['width']:g} across and {BIN['height']:g} high, filled to {BIN['fill_height']:g}, "
        f"with a centred circular outlet of diameter D; one mesh (cells of {dx:g} d along the outlet's arc and "
        f"across the rings, the quarter domain), base model from rest to t = {args.end_time:g}, Q (the whole "
        "bin's volume rate) over each run's steady window. Fitted, weighted by Q: Q = C (D - k d)^b.",
        "",
        *table(
            ["D", "Q", "window", "cells", "wall time (s)", "residual"],
            [
                [
                    f"{r['silo.orifice']:g}",
                    f"{r.Q:.2f} +- {r.Q_uncertainty:.2f}",
                    r.window,
                    r.cells,
                    f"{r.wall_time:.0f}",
                    f"{100 * e:+.2f}%",
                ]
                for (_, r), e in zip(rows.iterrows(), residuals)
            ],
        ),  # fmt: skip
        "",
        f"b = {b:.3f} +- {db:.3f} (Beverloo: 2.5), k = {k:.2f} +- {dk:.2f} d, C = {c:.3f} +- {dc:.3f}.",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if args.record:
        (record.RECORDS / "beverloo-3d.md").write_text(
            record.header("Beverloo's law in a 3d cylindrical bin") + "\n" + text
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
