#!/usr/bin/env python3
"""Where a time step's wall time goes: OpenFOAM's own profiling (controlDict
`profiling { active yes; }`) of granularInterFoam on the default case, per
model, with the solver's named scopes (phase fraction, dilatancy, viscosity
and fluidity, momentum, pressure correctors) and OpenFOAM's own (the linear
solves, the function objects, the writes).

    .venv/bin/python benchmarks/step_profile.py --models base nonlocal dilatancy --span 4
    .venv/bin/python benchmarks/step_profile.py --models base --geometries planar axisymmetric --shape none
    .venv/bin/python benchmarks/step_profile.py --models base --set numerics.n_correctors=3 --root runs/step-profile-nc3

Each model runs the default configuration (the diamond, the default mesh and
domain); an extension starts after a base spin-up of --spin-up and only its
own part is profiled. Prints, per model, the steps, the wall time per step and
per cell and step, and each scope's share of the run.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pysilo import case, config  # noqa: E402
from pysilo.fields import times  # noqa: E402

PROFILING = "\nprofiling\n{\n    active yes;\n    cpuInfo no;\n    memInfo no;\n    sysInfo no;\n}\n"

#: the scopes shown, as (label, description pattern); shares are of the
#: time loop (the run less its start-up)
SCOPES = [
    ("phase fraction (MULES)", r"^granular: phase fraction$"),
    ("  dilatancy", r"^granular: dilatancy$"),
    ("viscosity (and fluidity)", r"^granular: viscosity$"),
    ("  fluidity solve", r"^fvMatrix::solve\.fluidity$"),
    ("momentum equation", r"^granular: momentum equation$"),
    ("pressure correctors", r"^granular: pressure correctors$"),
    ("  p_rgh solves", r"^fvMatrix::solve\.p_rgh$"),
    ("function objects", r"^functionObjects\.execute\(\)$"),
    ("writes", r"^objectRegistry::writeObject$"),
]


def read_profile(path: Path) -> list[dict[str, object]]:
    """The triggers of an OpenFOAM uniform/profiling file."""
    triggers = []
    for block in re.finditer(r"trigger\d+\s*\{([^}]*)\}", path.read_text()):
        entry: dict[str, object] = {}
        for key, value in re.findall(r"(\w+)\s+(\"[^\"]*\"|[^;]+);", block.group(1)):
            entry[key] = value.strip('"')
        triggers.append(entry)
    return triggers


def total(triggers: list[dict[str, object]], pattern: str) -> tuple[float, int]:
    """Seconds and calls of the triggers whose description matches."""
    chosen = [t for t in triggers if re.search(pattern, str(t.get("description", "")))]
    return sum(float(t["totalTime"]) for t in chosen), int(sum(float(t["calls"]) for t in chosen))


def profile(
    model: str, span: float, spin_up: float, root: Path, geometry: str, shape: str | None, settings: list[str]
) -> dict[str, object]:
    folder = root / (model if geometry == "planar" else f"{model}-{geometry}")
    extension = model != "base"
    data: dict[str, dict[str, object]] = {
        "run": {"model": model, "end_time": spin_up + span if extension else span, "stop_tolerance": 0},
        "silo": {"geometry": geometry},
    }
    if shape is not None:
        data["insert"] = {"shape": shape}
    if extension:
        data["run"]["spin_up"] = spin_up
    for item in settings:
        config.apply_setting(data, item)
    cfg = config.from_mapping(data)
    case.write_case(cfg, folder, force=True)
    for control in (folder / "system" / "controlDict", folder / case.EXTENSION_DIR / "system" / "controlDict"):
        if control.is_file():
            control.write_text(control.read_text() + PROFILING)
    record = spin_up.run_configured(folder, progress=False)
    last = times(folder)[-1]
    triggers = read_profile(folder / last / "uniform" / "profiling")
    loop, _ = total(triggers, r"^time\.run\(\)")  # the time loop, without the start-up
    steps = int(record.steps)
    own_steps = steps
    if extension:
        # record.steps counts the spin-up's steps too; the profile is the extension's
        own_steps = int(
            round(total(triggers, r"^granular: momentum equation$")[1] / max(1, cfg.numerics.n_outer_correctors))
        )
    shares = {label: total(triggers, pattern)[0] / loop for label, pattern in SCOPES}
    return {
        "model": model if geometry == "planar" else f"{model} ({geometry[:5]})",
        "cells": cells(folder),
        "steps": own_steps,
        "loop": loop,
        "shares": shares,
        "domain": cfg.domain,
    }


def cells(folder: Path) -> int:
    from pysilo.fields import cell_volumes

    return int(cell_volumes(folder).size)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--models", nargs="+", default=["base", "nonlocal", "dilatancy"])
    parser.add_argument("--span", type=float, default=4.0, help="simulated time profiled per model")
    parser.add_argument("--spin-up", type=float, default=15.0, help="base spin-up of the extensions")
    parser.add_argument("--geometries", nargs="+", default=["planar"], choices=["planar", "axisymmetric"])
    parser.add_argument("--shape", default=None, help="the insert (default: the default case's)")
    parser.add_argument("--root", type=Path, default=Path("runs/step-profile"))
    parser.add_argument(
        "--set", action="append", default=[], metavar="SECTION.NAME=VALUE", help="a configuration key for every model"
    )
    args = parser.parse_args()
    rows = [
        profile(model, args.span, args.spin_up, args.root, geometry, args.shape, args.set)
        for geometry in args.geometries
        for model in args.models
    ]
    print(f"{'':28s}" + "".join(f"{r['model']:>14s}" for r in rows))
    print(f"{'domain, cells':28s}" + "".join(f"{r['domain'] + ' ' + str(r['cells']):>14s}" for r in rows))
    print(f"{'steps profiled':28s}" + "".join(f"{r['steps']:14d}" for r in rows))
    print(f"{'ms per step':28s}" + "".join(f"{1e3 * r['loop'] / r['steps']:14.2f}" for r in rows))
    print(f"{'us per cell and step':28s}" + "".join(f"{1e6 * r['loop'] / r['steps'] / r['cells']:14.3f}" for r in rows))
    for label, _ in SCOPES:
        print(f"{label:28s}" + "".join(f"{100 * r['shares'][label]:13.1f}%" for r in rows))
    rest = [1 - sum(r["shares"][lbl] for lbl, _ in SCOPES if not lbl.startswith("  ")) for r in rows]
    print(f"{'rest (Courant numbers, ...)':28s}" + "".join(f"{100 * x:13.1f}%" for x in rest))
    return 0


if __name__ == "__main__":
    sys.exit(main())
