#!/usr/bin/env python3
"""Cost per time step: granularInterFoam with the mu(I) base model against
stock interFoam with a Newtonian granular phase, on the same mesh, same
fixed time step and same number of steps; both run at the same time (one
core each), so the ratio is measured under the same load.

    .venv/bin/python benchmarks/step_cost.py --resolution 128 --steps 400
"""

from __future__ import annotations

import argparse
import re
import sys
import threading
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pysilo import case, config, run  # noqa: E402


def make_case(folder: Path, resolution: int, steps: int, dt: float, newtonian_nu: float | None) -> Path:
    data = {
        "insert": {"shape": "none"},
        "mesh": {"cells_across": resolution},
        "run": {"end_time": steps * dt},
        "numerics": {"adjust_time_step": False, "delta_t": dt},
    }
    stock = newtonian_nu is not None
    solver = "interFoam" if stock else "granularInterFoam"
    case.write_case(config.from_mapping(data), folder, force=True, solver=solver)
    if stock:
        transport = folder / "constant" / "transportProperties"
        text = transport.read_text()
        text = re.sub(
            r"transportModel\s+muI;\s*muICoeffs\s*\{[^}]*\}",
            f"transportModel  Newtonian;\n    nu              {newtonian_nu};",
            text,
            count=1,
        )
        transport.write_text(text)
    return folder


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--dt", type=float, default=0.01)
    parser.add_argument("--nu", type=float, default=1.0, help="the Newtonian grains' kinematic viscosity")
    parser.add_argument("--root", type=Path, default=Path("runs/step-cost"))
    args = parser.parse_args()

    granular = make_case(args.root / "granularInterFoam-muI", args.resolution, args.steps, args.dt, None)
    stock = make_case(args.root / "interFoam-Newtonian", args.resolution, args.steps, args.dt, args.nu)
    records = {}

    def go(name: str, folder: Path, solver: str) -> None:
        records[name] = run.run_case(folder, progress=False, solver=solver)

    threads = [
        threading.Thread(target=go, args=("granularInterFoam, muI", granular, "granularInterFoam")),
        threading.Thread(target=go, args=("interFoam, Newtonian", stock, "interFoam")),
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    per_step = {name: r.wall_time / r.steps for name, r in records.items()}
    for name, r in records.items():
        print(f"{name:24s} {r.steps} steps, {r.wall_time:.1f} s, {1e3 * per_step[name]:.2f} ms per step")
    ratio = per_step["granularInterFoam, muI"] / per_step["interFoam, Newtonian"]
    print(f"cost per step, granularInterFoam (muI) / interFoam (Newtonian): {ratio:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
