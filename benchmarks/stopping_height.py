#!/usr/bin/env python3
"""The nonlocal model's stopping height h_stop(theta) on a rough incline: the
1D boundary-value problem (pysilo.fluidity.stopping_height) against
granularInterFoam, and the curve's fit to Pouliquen's form

    h_stop = A d (tan theta_2 - tan theta)/(tan theta - tan theta_1).

For each angle of --angles: the 1D h_stop (with the air's weight on the
layer, as the solver has it), then solver runs started from the local
model's steady profile at (1 - margin) and (1 + margin) h_stop (the thinner
must stop, the thicker flow; the layer's surface is the top of the mesh, or
with --air-depth air lies above it), and, with --bisect, the solver's own threshold
found by bisection to 1% at each --cells-per-diameter. The fit uses the 1D
h_stop at every angle of --curve.

    .venv/bin/python benchmarks/stopping_height.py --angles 0.7 0.8 0.9 \\
        --bisect --cells-per-diameter 2 4
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import solver_cases  # noqa: E402

from pysilo import fluidity  # noqa: E402
from pysilo.rheology import MuIParameters  # noqa: E402

AIR_DEPTH = 5.0


def pouliquen(tan_theta, A, tan_1, tan_2):
    return A * (tan_2 - tan_theta) / (tan_theta - tan_1)


def solver_threshold(
    folder: Path, tan_theta: float, h_stop: float, cells_per_diameter: float, end_time: float, air_depth: float
) -> tuple[float, float, int]:
    """The solver's h_stop by bisection between 0.7 and 1.3 times the 1D one."""
    thin, thick = 0.7 * h_stop, 1.3 * h_stop
    runs = 0
    for depth, must_flow in ((thin, False), (thick, True)):
        outcome = solver_cases.incline_stops(
            folder / f"d{depth:.4f}", tan_theta, depth, cells_per_diameter, end_time, air_depth=air_depth
        )
        runs += 1
        if outcome.flows != must_flow:
            return math.nan, math.nan, runs
    while thick / thin > 1.01:
        middle = math.sqrt(thin * thick)
        outcome = solver_cases.incline_stops(
            folder / f"d{middle:.4f}", tan_theta, middle, cells_per_diameter, end_time, air_depth=air_depth
        )
        runs += 1
        if outcome.flows:
            thick = middle
        else:
            thin = middle
    return thin, thick, runs


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--angles", type=float, nargs="+", default=[0.7, 0.8, 0.9], help="tan(theta) to run")
    parser.add_argument(
        "--curve",
        type=float,
        nargs="+",
        default=[0.66, 0.68, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05],
        help="tan(theta) of the 1D curve",
    )
    parser.add_argument("--margin", type=float, default=0.2, help="the layers' distance from h_stop")
    parser.add_argument("--cells-per-diameter", type=float, nargs="+", default=[2.0])
    parser.add_argument("--end-time", type=float, default=1500.0)
    parser.add_argument("--bisect", action="store_true", help="find the solver's own threshold")
    parser.add_argument(
        "--air-depth", type=float, default=0.0, help="air above the layer in the solver runs (0: a bare surface)"
    )
    parser.add_argument("--dir", type=Path, default=Path("runs/stopping-height"))
    args = parser.parse_args()
    params = MuIParameters()

    def surface_pressure(tan_theta: float) -> float:
        return solver_cases.surface_pressure_of_air(tan_theta, AIR_DEPTH, params)

    print("1D h_stop (fluidity.stopping_height, under the weight of 5 d of air):")
    print(f"{'tan':>6} {'h_stop/d':>9} {'s':>5}")
    curve = {}
    for tan_theta in sorted(set(args.curve) | set(args.angles)):
        start = time.perf_counter()
        stop = fluidity.stopping_height(tan_theta, params, surface_pressure(tan_theta))
        curve[tan_theta] = stop.depth
        print(f"{tan_theta:6.3f} {stop.depth:9.3f} {time.perf_counter() - start:5.1f}")

    angles = np.array([t for t in sorted(curve) if t in args.curve])
    heights = np.array([curve[t] for t in angles])
    (A, tan_1, tan_2), covariance = curve_fit(pouliquen, angles, heights, p0=(1.0, params.mu_s, 1.1))
    fitted = pouliquen(angles, A, tan_1, tan_2)
    spread = np.sqrt(np.diag(covariance))
    print(
        f"\nPouliquen's form: A = {A:.3f} +- {spread[0]:.3f}, tan theta_1 = {tan_1:.4f} +- {spread[1]:.4f} "
        f"(mu_s {params.mu_s}), tan theta_2 = {tan_2:.4f} +- {spread[2]:.4f} (mu_s + dmu {params.mu_s + params.dmu}); "
        f"largest deviation {np.max(np.abs(fitted / heights - 1)):.1%}"
    )

    surface = f"{args.air_depth:g} d of air above" if args.air_depth else "a bare surface"
    print(f"\ngranularInterFoam, layers at 1 -+ {args.margin} h_stop, started on the local profile, {surface}:")
    print(f"{'tan':>6} {'cells/d':>7} {'depth':>8} {'cells':>5} {'u_surface':>10} {'u_local':>8} {'flows':>6} {'s':>5}")
    failures = 0
    for tan_theta in args.angles:
        for cells_per_diameter in args.cells_per_diameter:
            for factor in (1 - args.margin, 1 + args.margin):
                depth = factor * curve[tan_theta]
                start = time.perf_counter()
                outcome = solver_cases.incline_stops(
                    args.dir / f"t{tan_theta}" / f"c{cells_per_diameter}" / f"d{depth:.4f}",
                    tan_theta,
                    depth,
                    cells_per_diameter,
                    args.end_time,
                    air_depth=args.air_depth,
                )
                failures += outcome.flows != (factor > 1)
                print(
                    f"{tan_theta:6.3f} {cells_per_diameter:7.1f} {depth:8.3f} {outcome.cells_in_layer:5d} "
                    f"{outcome.surface_velocity:10.4g} {outcome.local_surface_velocity:8.3f} "
                    f"{str(outcome.flows):>6} {time.perf_counter() - start:5.1f}"
                )
    if args.bisect:
        print("\nthe solver's threshold (bisection to 1%):")
        print(f"{'tan':>6} {'cells/d':>7} {'1D h_stop':>9} {'solver':>15} {'against 1D':>10} {'runs':>4}")
        for tan_theta in args.angles:
            for cells_per_diameter in args.cells_per_diameter:
                thin, thick, runs = solver_threshold(
                    args.dir / f"t{tan_theta}" / f"bisect-c{cells_per_diameter}",
                    tan_theta,
                    curve[tan_theta],
                    cells_per_diameter,
                    args.end_time,
                    args.air_depth,
                )
                middle = math.sqrt(thin * thick)
                print(
                    f"{tan_theta:6.3f} {cells_per_diameter:7.1f} {curve[tan_theta]:9.3f} "
                    f"{thin:7.3f}-{thick:7.3f} {middle / curve[tan_theta] - 1:+10.1%} {runs:4d}"
                )
    print(f"\n{failures} of the flow/stop checks failed")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
