#!/usr/bin/env python3
"""Parallel speed-up and peak memory: the reference silo run serially and on
N MPI ranks, one after the other (each alone on the machine), for the same
fixed number of time steps.

    .venv/bin/python benchmarks/parallel_speedup.py --resolution 256 --ranks 2 --end-time 4

Peak memory is the largest resident set of the serial solver process
(getrusage of the children, measured before any parallel run).
"""

from __future__ import annotations

import argparse
import resource
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pysilo import case, config, run  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=int, default=256)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--shape", default="none")
    parser.add_argument("--end-time", type=float, default=4.0)
    parser.add_argument("--root", type=Path, default=Path("runs/parallel-speedup"))
    args = parser.parse_args()

    data = {
        "insert": {"shape": args.shape},
        "mesh": {"cells_across": args.resolution},
        "run": {"end_time": args.end_time},
        "numerics": {"adjust_time_step": False, "delta_t": 0.02},
    }
    records = {}
    for ranks in (1, args.ranks):
        folder = case.write_case(config.from_mapping(data), args.root / f"np{ranks}", force=True)
        records[ranks] = run.run_case(folder, ranks=ranks, progress=False)
        if ranks == 1:
            peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    for ranks, r in records.items():
        print(f"{ranks} rank(s): {r.steps} steps, {r.wall_time:.1f} s, {1e3 * r.wall_time / r.steps:.1f} ms per step")
    speedup = records[1].wall_time / records[args.ranks].wall_time
    print(f"speed-up on {args.ranks} ranks at {args.resolution} across ({args.shape}): {speedup:.2f}")
    print(f"peak resident memory of the serial solver: {peak_mb:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
