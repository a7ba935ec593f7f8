#!/usr/bin/env python3
"""Whether a nonlocal model's answer depends on its start: the model from
rest and after base-model spin-ups of several lengths, at its default start
(the state a discharge from rest reaches), and the documented other branch
(A rising after the spin-up, run.continuation). The silo without an
insert, half domain, run to max(30, spin-up + 25) without the automatic
stop. Per start: Q with its fit window, the settled rate (the whole
silo's grain outflow over the last 10 time units, from the grain mass),
the lowest 2-unit rate after the switch (a jam shows there), the static
fraction at the end, steps and wall time. Finished runs are reused.

    .venv/bin/python benchmarks/start_study.py --silo narrow --model both --jobs 2
    .venv/bin/python benchmarks/start_study.py --silo reference --model both --jobs 2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402
import solver_cases  # noqa: E402

from pysilo import case, config, post  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.execution import run_all  # noqa: E402

SILOS = {
    "narrow": {"silo": dict(solver_cases.NARROW_SILO), "mesh": {"cells_across": 40, "orifice_refinement": 0}},
    "reference": {},
}


def starts(spin_ups: list[float]) -> list[tuple[str, float, dict]]:
    """(name, spin-up, run keys) of each start measured."""
    out = [("from rest (the default from rest)", 0.0, {})]
    out += [(f"spin-up to {s:g} (the default after it)", s, {}) for s in spin_ups]
    out += [("spin-up to 15, A rising over 3 (the other branch)", 15.0, {"continuation": 3.0})]
    return out


def one_run(job: tuple[str, str, str, float, dict, Path]) -> dict:
    silo_name, name, model, spin_up, keys, folder = job
    silo = SILOS[silo_name]
    end = max(30.0, spin_up + 25.0)
    data = {
        **{k: dict(v) for k, v in silo.items()},
        "insert": {"shape": "none"},
        "run": {"model": model, "spin_up": spin_up, "end_time": end, "stop_tolerance": 0.0, **keys},
    }
    data.setdefault("mesh", {})["half"] = True
    configured = config.from_mapping(data)
    if not (folder / results_module.RESULTS_NAME).is_file():
        case.write_case(configured, folder, force=True)
        post.post_process(folder, spin_up.run_configured(folder, progress=False))
    results = results_module.load(folder)
    t, mass = post.whole_silo_mass(folder, configured)
    scale = configured.rheology.phi_max * configured.rheology.rho_s
    late = t >= end - 10.0
    settled = -np.polyfit(t[late], mass[late], 1)[0] / scale
    edges = np.arange(spin_up, end - 2.0 + 1e-9, 2.0)
    lowest = float(np.min(-np.diff(np.interp(edges, t, mass)) / 2.0 / scale)) if len(edges) > 1 else float("nan")
    q = results.flow_rate
    return {
        "start": name,
        "Q": q.Q,
        "uncertainty": q.uncertainty,
        "window": q.window,
        "settled": settled,
        "lowest": lowest,
        "static": results.static_fraction.total,
        "end": end,
        "steps": results.cost.steps if results.cost else 0,
        "wall": results.cost.wall_time if results.cost else float("nan"),
        "how": configured.start,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--silo", choices=sorted(SILOS), default="narrow")
    parser.add_argument("--model", choices=["nonlocal", "both"], default="both")
    parser.add_argument("--spin-ups", type=float, nargs="+", default=[5.0, 15.0, 30.0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-start"))
    parser.add_argument("--record", action="store_true", help="write docs/validation/start-MODEL-SILO.md")
    args = parser.parse_args()
    jobs = [
        (
            args.silo,
            name,
            args.model,
            s,
            keys,
            (args.dir / f"{args.silo}-{args.model}-s{s:g}-c{keys.get('continuation', 0):g}"),
        )
        for name, s, keys in starts(args.spin_ups)
    ]
    rows = run_all(one_run, jobs, args.jobs, name="starts", label=lambda job: str(job[-1]))
    default = [r["settled"] for r in rows if "other branch" not in r["start"]]
    spread = (max(default) - min(default)) / np.mean(default)
    lines = [
        "| start | Q | fit window | settled rate | lowest 2-unit rate after the start | static fraction (at t) "
        "| steps | wall time |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['start']} | {r['Q']:.3f} +- {r['uncertainty']:.3f} | {r['window'][0]:.1f} to {r['window'][1]:.1f} "
            f"| {r['settled']:.3f} | {r['lowest']:.2f} | {r['static']:.4f} ({r['end']:g}) | {r['steps']} "
            f"| {r['wall']:.0f} s |"
        )
    body = "\n".join(
        [
            f"`{args.model}` on the {args.silo} silo without an insert, half domain, each start run to "
            "max(30, spin-up + 25) without the automatic stop. Settled rate: the whole silo's grain outflow "
            "over the last 10 time units. The static fraction is taken at each run's end, at a fill that "
            "differs between the starts.",
            "",
            *lines,
            "",
            f"The default starts' settled rates spread by {100 * spread:.2f}% of their mean.",
            "",
            *[f"- {r['start']}: {r['how']}" for r in rows],
        ]
    )
    print(body)
    if args.record:
        path = record.write(f"start-{args.model}-{args.silo}", f"The start of `{args.model}`: {args.silo} silo", body)
        print(f"record: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
