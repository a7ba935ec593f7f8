#!/usr/bin/env python3
"""Q and the static fraction against the maximum time step, for
granularInterFoam and for stock interFoam with the same muI library.

Prints a table (and writes it as CSV beside the runs): solver, momentum
predictor, max dt, Q +- its uncertainty, the static fraction, steps, wall
time, wall time per unit of simulated time, and Q's departure from a
first-order dt -> 0 extrapolation of the two smallest steps.

    .venv/bin/python benchmarks/timestep_study.py --silo narrow --dts 0.01 0.02 0.05 0.1
    .venv/bin/python benchmarks/timestep_study.py --silo reference --resolution 128 --end-time 80
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pysilo import case, config, foam, post, run  # noqa: E402

SILOS = {
    # 46.875 d wide, the reference orifice on 8 cells at 40 across: seconds per run
    "narrow": {"silo": {"width": 46.875, "height": 60.9375, "fill_height": 50.0}},
    "reference": {},
}


def one_run(args, solver: str, predictor: bool, dt: float, root: Path) -> dict:
    data = {
        **SILOS[args.silo],
        "insert": {"shape": args.shape, **({"top": 35.0} if args.silo == "narrow" and args.shape != "none" else {})},
        "mesh": {"cells_across": args.resolution},
        "run": {"end_time": args.end_time},
        "numerics": {"momentum_predictor": predictor, "max_delta_t": dt},
    }
    folder = root / f"{solver}-{'mp' if predictor else 'nomp'}-dt{dt:g}"
    c = config.from_mapping(data)
    case.write_case(c, folder, force=True)
    if solver != "granularInterFoam":
        control = folder / "system" / "controlDict"
        text = re.sub(r"^application\s+\S+;", f"application     {solver};", control.read_text(), flags=re.M)
        text = text.replace(
            "startFrom", f'libs            ("{foam.environment().viscosity_library}");\n\nstartFrom', 1
        )
        control.write_text(text)
    row = {"solver": solver, "predictor": predictor, "max_dt": dt}
    try:
        record = run.run_case(folder, progress=False, solver=solver)
        results = post.post_process(folder, cost=record.to_dict())
        row.update(
            Q=results["flow_rate"]["Q"],
            Q_uncertainty=results["flow_rate"]["uncertainty"],
            static_fraction=results["static_fraction"]["total"],
            steps=record.steps,
            wall_time=record.wall_time,
            wall_per_unit_time=record.wall_time / args.end_time,
            status="completed",
        )
    except (run.RunError, post.PostError) as exc:
        row.update(status=f"failed: {str(exc).splitlines()[0][:120]}")
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--silo", choices=SILOS, default="narrow")
    parser.add_argument("--shape", default="none")
    parser.add_argument("--resolution", type=int, default=40)
    parser.add_argument("--end-time", type=float, default=30.0)
    parser.add_argument("--dts", type=float, nargs="+", default=[0.01, 0.02, 0.05, 0.1])
    parser.add_argument("--solvers", nargs="+", default=["granularInterFoam", "interFoam"])
    parser.add_argument("--predictor", choices=["off", "on", "both"], default="off")
    parser.add_argument("--dir", default="runs/bench-timestep")
    args = parser.parse_args()

    root = Path(args.dir)
    predictors = {"off": [False], "on": [True], "both": [False, True]}[args.predictor]
    rows = [
        one_run(args, solver, predictor, dt, root)
        for solver in args.solvers for predictor in predictors for dt in sorted(args.dts)
    ]
    table = pd.DataFrame(rows)
    for (solver, predictor), group in table[table.status == "completed"].groupby(["solver", "predictor"]):
        group = group.sort_values("max_dt")
        if len(group) >= 2:
            (dt1, q1), (dt2, q2) = group[["max_dt", "Q"]].iloc[:2].to_numpy()
            q0 = q1 - dt1 * (q2 - q1) / (dt2 - dt1)  # first order in dt
            mask = (table.solver == solver) & (table.predictor == predictor)
            table.loc[mask, "Q_dt0"] = q0
            table.loc[mask, "error_vs_dt0"] = (table.loc[mask, "Q"] - q0) / q0
    root.mkdir(parents=True, exist_ok=True)
    table.to_csv(root / "timestep_study.csv", index=False)
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
