#!/usr/bin/env python3
"""`pysilo run --converged` on scenes whose converged Q the scene ladders
measured with three meshes run from rest: its Q against the ladder's, and
its cost against the first mesh's. Finished runs are reused.

    .venv/bin/python benchmarks/converged_scenes.py --dir runs/bench-converged --record

Output: <dir>/<scene>/ (the runs), the record docs/validation/converged.md.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import config, converged, mesh_error  # noqa: E402
from pysilo.markdown import table  # noqa: E402

#: Scene name (as in benchmarks/scene_ladders.py) -> its configuration
SCENES = {
    "reference": {"insert": {"shape": "none"}},
    "axisymmetric": {"insert": {"shape": "none"}, "silo": {"geometry": "axisymmetric"}},
}


def ladder_reference(scene: str, path: Path = mesh_error.SCENE_LADDERS) -> tuple[float, float, str] | None:
    """The scene ladder's converged Q, its uncertainty and how it was taken."""
    with open(path, newline="") as handle:
        for row in csv.DictReader(handle):
            if row["scene"] == scene and row.get("reference_Q"):
                return float(row["reference_Q"]), float(row["reference_uncertainty"]), row["reference"]
    return None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    parser.add_argument("--dir", type=Path, default=Path("runs/bench-converged"))
    parser.add_argument("--record", action="store_true", help="write docs/validation/converged.md")
    args = parser.parse_args()

    rows = []
    for scene in args.scenes:
        result = converged.run_converged(config.from_mapping(SCENES[scene]), args.dir / scene, ranks=1, progress=False)
        reference = ladder_reference(scene)
        first, finer, finest = result.runs
        rows.append(
            [
                scene,
                " / ".join(f"{r.Q:.3f}" for r in result.runs),
                f"{result.window[0]:g} to {result.window[1]:g}",
                f"{result.Q:.2f} +- {result.uncertainty:.2f}",
                f"{result.order:.2f}",
                f"{reference[0]:.2f} +- {reference[1]:.2f}" if reference else "",
                f"{100 * (result.Q / reference[0] - 1):+.2f}%" if reference else "",
                " / ".join(f"{r.wall_time:.0f}" for r in result.runs),
                f"{result.cost_ratio:.1f}",
            ]
        )
        print(f"{scene}: {result.Q:.3f} +- {result.uncertainty:.3f} ({result.method}); cost {result.cost_ratio:.1f}")
    text = (
        "Each scene's default case (base model, default mesh, automatic stop) with `--converged` on one rank: "
        "the first mesh, then one and two more edge levels (max Co "
        f"{converged.EDGE_FAMILY_MAX_CO:g}) from the first mesh's settled flow, "
        f"{converged.RELAXATION:g} to adjust and {converged.MEASURE:g} measured; the three meshes' Q over that "
        "stretch, extrapolated at their own order. The ladder's converged Q is three meshes run from rest, Q "
        "over t in [15, 30] ([scene ladders](scene-ladders.md)).\n\n"
        + "\n".join(
            table(
                [
                    "scene",
                    "Q of the three meshes",
                    "window",
                    "converged Q",
                    "order",
                    "the ladder's",
                    "against it",
                    "wall time of each (s)",
                    "cost, times the first mesh's",
                ],
                rows,
            )
        )
        + "\n"
    )
    print(text)
    if args.record:
        (record.RECORDS / "converged.md").write_text(record.header("The converged Q on request") + "\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
