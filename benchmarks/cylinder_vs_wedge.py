#!/usr/bin/env python3
"""The 3d cylindrical bin against the axisymmetric wedge: the same cylinder
(diameter, height, fill, a centred circular outlet) on meshes of the same
cell size, refined together; each family's converged Q by Richardson (at the
cell sizes' own ratios) where it has three levels. Finished runs are reused.

    .venv/bin/python benchmarks/cylinder_vs_wedge.py --dir runs/bench-cylinder --record

Output: <dir>/<geometry>-<cells>/ (the runs), the record docs/validation/cylinder-wedge.md.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import config, pipeline  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.execution import run_all  # noqa: E402
from pysilo.markdown import table  # noqa: E402

#: The cylinder: 24 across, 36 high, filled to 30, an outlet of diameter 8
CYLINDER = {"width": 24.0, "height": 36.0, "fill_height": 30.0, "orifice": 8.0}
GEOMETRIES = {"3d": {"geometry": "3d", "section": "circle"}, "wedge": {"geometry": "axisymmetric"}}


def one(job: tuple[str, int, float, Path]) -> results_module.Results | str:
    """The run's results, or why it failed (the rest carry on)."""
    try:
        return _run(job)
    except Exception as exc:  # noqa: BLE001 - recorded in the table
        return f"{type(exc).__name__}: {str(exc).splitlines()[0]}"


def _run(job: tuple[str, int, float, Path]) -> results_module.Results:
    geometry, cells_across, end_time, folder = job
    if not results_module.has_results(folder):
        data = {
            "silo": {**CYLINDER, **GEOMETRIES[geometry]},
            "insert": {"shape": "none"},
            "mesh": {"cells_across": cells_across, "orifice_refinement": 0},
            "run": {"end_time": end_time, "stop_tolerance": 0},
        }
        pipeline.run_silo(config.from_mapping(data), folder, ranks=1, force=True, progress=False)
    return results_module.load(folder)


#: Below this observed order three meshes are taken as not yet converging (the edge family's lowest is 0.8)
MIN_ORDER = 0.5


def extrapolated(sizes: list[float], values: list[float]) -> tuple[float, float] | None:
    """Q(h) = Q0 - c h^p through three meshes of cell sizes `sizes` (any
    ratios): (Q0, p), or None where the steps do not shrink as a power."""
    (h0, h1, h2), (q0, q1, q2) = sizes, values
    target = (q1 - q0) / (q2 - q1) if q2 != q1 else math.inf
    if not 0 < target < math.inf:
        return None

    def ratio(p: float) -> float:
        return (h0**p - h1**p) / (h1**p - h2**p)

    low, high = 0.05, 6.0
    if not min(ratio(low), ratio(high)) <= target <= max(ratio(low), ratio(high)):
        return None
    for _ in range(200):
        middle = 0.5 * (low + high)
        if (ratio(middle) - target) * (ratio(low) - target) > 0:
            low = middle
        else:
            high = middle
    p = 0.5 * (low + high)
    c = (q1 - q0) / (h0**p - h1**p)
    return q0 + c * h0**p, p


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cells", type=int, nargs="+", default=[24, 48, 96], help="cells across the diameter")
    parser.add_argument("--end-time", type=float, default=15.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-cylinder"))
    parser.add_argument("--record", action="store_true", help="write docs/validation/cylinder-wedge.md")
    args = parser.parse_args()

    # the costliest first, so that the cheap ones fill the other core
    jobs = [(g, n, args.end_time, args.dir / f"{g}-{n}") for n in sorted(args.cells, reverse=True) for g in GEOMETRIES]
    found = dict(zip([(g, n) for g, n, _, _ in jobs], run_all(one, jobs, args.jobs, name="meshes")))
    rows, converged = [], {}
    failures = {key: r for key, r in found.items() if isinstance(r, str)}
    for n in sorted(args.cells):
        cyl, wedge = found[("3d", n)], found[("wedge", n)]
        if ("3d", n) in failures or ("wedge", n) in failures:
            why = failures.get(("3d", n)) or failures.get(("wedge", n))
            rows.append([n, f"{CYLINDER['width'] / n:g}", f"failed: {why}", "", "", "", ""])
            continue
        rows.append(
            [
                n,
                f"{CYLINDER['width'] / n:g}",
                f"{cyl.flow_rate.Q:.2f} +- {cyl.flow_rate.uncertainty:.2f}",
                cyl.cells,
                f"{cyl.cost.wall_time:.0f}" if cyl.cost else "",
                f"{wedge.flow_rate.Q:.2f} +- {wedge.flow_rate.uncertainty:.2f}",
                f"{100 * (cyl.flow_rate.Q / wedge.flow_rate.Q - 1):+.2f}%",
            ]
        )
    levels = sorted(n for n in args.cells if ("3d", n) not in failures and ("wedge", n) not in failures)
    notes = []
    if len(levels) >= 3:
        for g in GEOMETRIES:
            qs = [found[(g, n)].flow_rate.Q for n in levels[-3:]]
            converged[g] = extrapolated([CYLINDER["width"] / n for n in levels[-3:]], qs)
            if converged[g] is not None and converged[g][1] < MIN_ORDER:
                notes.append(
                    f"- {g}: Q by level {', '.join(f'{q:.2f}' for q in qs)}: its steps shrink as order "
                    f"{converged[g][1]:.2f}, too slowly to extrapolate (not yet in the asymptotic range)"
                )
                converged[g] = None
                continue
            notes.append(
                f"- {g}: converged Q {converged[g][0]:.1f}, order {converged[g][1]:.2f} (Richardson over "
                f"{', '.join(str(n) for n in levels[-3:])} across)"
                if converged[g]
                else f"- {g}: Q by level {', '.join(f'{q:.2f}' for q in qs)} does not converge monotonically"
            )
        if all(converged.values()):
            notes.append(
                "- the 3d bin against the wedge, converged: "
                f"{100 * (converged['3d'][0] / converged['wedge'][0] - 1):+.1f}%"
            )
    text = "\n".join(
        [
            f"A cylinder {CYLINDER['width']:g} across and {CYLINDER['height']:g} high, filled to "
            f"{CYLINDER['fill_height']:g}, with a centred circular outlet of diameter {CYLINDER['orifice']:g}; base "
            f"model from rest to t = {args.end_time:g}, Q (the whole cylinder's volume rate) over each run's steady "
            "window. The 3d bin is its quarter O-grid (cells of the given size along the outlet's arc and across "
            "the rings), the wedge the axisymmetric silo's (square cells of that size).",
            "",
            *table(
                ["cells across", "cell (d)", "3d bin Q", "cells", "wall time (s)", "wedge Q", "3d against wedge"], rows
            ),
            "",
            *notes,
            "",
        ]
    )
    print(text)
    if args.record:
        (record.RECORDS / "cylinder-wedge.md").write_text(
            record.header("The 3d cylindrical bin against the axisymmetric wedge") + "\n" + text
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
