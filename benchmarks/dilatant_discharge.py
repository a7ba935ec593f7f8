#!/usr/bin/env python3
"""The dilatancy over a full discharge: the grain mass balance, and the
step-to-step alternation of the heaps' pressure late in the discharge.

1. The narrow silo (46.875 wide, 40 across, full domain) filled to 20,
   from rest to t = 120 at the dilatancy's default numerics: grain mass
   lost, out through the orifice, their difference, what the bounds on
   rho_1 added (the solver's log), and the rate at the start and the end.
2. From its state at --at, a few steps written one by one under variants
   (the defaults, three outer correctors, OpenFOAM's ddtCorr coefficient,
   max dt 0.02, the base model): how many of the bulk's cells have a
   pressure that alternates from step to step by more than 1.
3. The same count in a steady discharge (the narrow silo filled to 50, at
   t = 30).

    .venv/bin/python benchmarks/dilatant_discharge.py [--dir runs/bench-dilatant-discharge]

A finished discharge in --dir is reused.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from foamlib import FoamFile

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

# noqa: E402
import solver_cases  # noqa: E402

from pysilo.fields import latest_time, read_field  # noqa: E402
from pysilo.numerics import silo_numerics  # noqa: E402

NARROW = dict(solver_cases.NARROW_SILO, cells_across=40)
NUMERICS = silo_numerics("dilatancy")


def discharge(case: Path, fill: float, end: float) -> solver_cases.SiloBoxResult | None:
    """Runs the narrow silo unless `case` already holds its end time."""
    if (case / f"{end:g}").is_dir():
        return None
    if case.exists():
        shutil.rmtree(case)
    settings = dict(NARROW, fill_height=fill)
    return solver_cases.silo_box(case, **settings, end_time=end, model="dilatancy", numerics=NUMERICS)


def bounds_added(case: Path) -> tuple[float, int]:
    lines = (case / "log.solver").read_text().splitlines()
    added = [float(line.split()[-1]) for line in lines if "added by the bounds" in line]
    return float(np.sum(added)), len(added)


def mass_balance(case: Path) -> None:
    mass = solver_cases.function_object_table(case, "grainMass")
    flow = solver_cases.function_object_table(case, "outflow")
    t, m = mass[:, 0], mass[:, 1]
    out = np.sum(np.interp(t, flow[:, 0], flow[:, 1])[1:] * np.diff(t))
    lost = m[0] - m[-1]

    def rate(a: float, b: float) -> float:
        ma, mb = np.interp([a, b], t, m)
        return (ma - mb) / (b - a)

    added, steps = bounds_added(case)
    print(f"fill {m[0]:.1f}: lost {lost:.3f}, out {out:.3f}, apart {(out - lost) / lost:+.1e} of the loss")
    print(f"the bounds on rho_1 added {added:+.2e} over {steps} steps")
    print(f"rate t = 0 to 10: {rate(0, 10):.3f}, t = 100 to 120: {rate(100, 120):.3f}")


Variant = Callable[[Path], None]


def _set(path: str, *keys_value) -> Variant:
    *keys, value = keys_value

    def apply(case: Path) -> None:
        FoamFile(case / path)[tuple(keys)] = value

    return apply


def _no_ddt_coefficient(case: Path) -> None:
    del FoamFile(case / "system" / "fvSolution")["PIMPLE", "ddtPhiCoeff"]


def _step(dt: float) -> Variant:
    def apply(case: Path) -> None:
        control = FoamFile(case / "system" / "controlDict")
        control["maxDeltaT"] = dt
        control["deltaT"] = dt

    return apply


VARIANTS: dict[str, list[Variant]] = {
    "defaults (max dt 0.005, c = 1)": [],
    "3 outer correctors": [_set("system/fvSolution", "PIMPLE", "nOuterCorrectors", 3)],
    "OpenFOAM's ddtCorr coefficient": [_no_ddt_coefficient],
    "max dt 0.02": [_step(0.02)],
    "base model": [_set("constant/transportProperties", "dilatancy", "active", False)],
}


def alternation(source: Path, time: str, steps: int, work: Path, variant: list[Variant]) -> str:
    """Continues `source` from `time` for `steps` steps, each written: the
    bulk cells whose p alternates in sign of change over the last four
    steps by more than 1, and the bulk's median step-to-step change."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    for name in ("constant", "system", time):
        shutil.copytree(source / name, work / name)
    control = FoamFile(work / "system" / "controlDict")
    control["writeControl"] = "timeStep"
    control["writeInterval"] = 1
    for apply in variant:
        apply(work)
    dt = float(FoamFile(work / "system" / "controlDict")["maxDeltaT"])
    control["endTime"] = float(time) + steps * dt * 1.001
    solver_cases.solve(work)
    times = sorted((d.name for d in work.iterdir() if d.name.replace(".", "").isdigit()), key=float)[-5:]
    p = np.array([read_field(work, "p", t) for t in times])
    bulk = read_field(work, "alpha.granular", times[-1]) >= 0.5
    change = np.diff(p, axis=0)
    alternating = np.all(change[:-1] * change[1:] < 0, axis=0) & (np.abs(change).min(axis=0) > 1)
    return (
        f"{np.sum(alternating & bulk)} of {bulk.sum()} bulk cells alternate by > 1; "
        f"median |dp| per step {np.median(np.abs(change[-1][bulk])):.2g}, median p {np.median(p[-1][bulk]):.3g}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-dilatant-discharge"))
    parser.add_argument("--at", default="30", help="a written time of the discharge to continue from")
    parser.add_argument("--steps", type=int, default=10)
    args = parser.parse_args()

    full = args.dir / "discharge"
    discharge(full, fill=20.0, end=120.0)
    print("Full discharge, narrow silo filled to 20, from rest to t = 120, the dilatancy's defaults")
    mass_balance(full)

    print(f"\nContinued from t = {args.at} for {args.steps} steps, each written")
    for name, variant in VARIANTS.items():
        print(f"  {name}: {alternation(full, args.at, args.steps, args.dir / 'continued', variant)}")

    steady = args.dir / "steady"
    discharge(steady, fill=50.0, end=30.0)
    print("\nSteady discharge, narrow silo filled to 50, continued from t = 30")
    print(f"  defaults: {alternation(steady, latest_time(steady), args.steps, args.dir / 'continued', [])}")


if __name__ == "__main__":
    main()
