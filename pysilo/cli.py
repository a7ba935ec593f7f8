"""The `pysilo` command: a thin shell over the Python API."""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

from . import validation
from .foam import FoamError


def _fresh_case(path: Path, force: bool) -> Path:
    if path.exists() and any(path.iterdir()):
        if not force:
            raise SystemExit(
                f"pysilo: error: case folder {path} already holds a case; "
                "pass --force to replace it"
            )
        shutil.rmtree(path)
    return path


def _positive(kind: type, name: str):
    def parse(text: str):
        value = kind(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be > 0, got {text}")
        return value

    return parse


def _incline(args: argparse.Namespace) -> int:
    case = _fresh_case(Path(args.case), args.force)
    start = time.perf_counter()
    result = validation.incline(case, args.tan_theta, cells_in_layer=args.cells)
    wall = time.perf_counter() - start
    print(
        f"incline tan(theta)={args.tan_theta}, {args.cells} cells in the 20 d layer: "
        f"surface velocity {result.u[-1]:.4f} (analytic {result.u_exact[-1]:.4f}), "
        f"relative L2 error {100 * result.l2_error:.2f}%, wall time {wall:.1f} s"
    )
    return 0


def _silo_box(args: argparse.Namespace) -> int:
    case = _fresh_case(Path(args.case), args.force)
    start = time.perf_counter()
    result = validation.silo_box(case, cells_across=args.cells, end_time=args.end_time)
    wall = time.perf_counter() - start
    window = result.time >= 0.5 * result.time[-1]
    q = result.flow_rate(start=0.5 * result.time[-1])
    print(
        f"silo without insert, {args.cells} cells across, to t={args.end_time}: "
        f"Q = {q:.3f} (area per unit time, fit over t in "
        f"[{result.time[window][0]:.1f}, {result.time[-1]:.1f}]), "
        f"grain mass {result.grain_mass[0]:.1f} -> {result.grain_mass[-1]:.1f}, "
        f"alpha in [{result.alpha_min:.2e}, {result.alpha_max:.6f}], wall time {wall:.1f} s"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pysilo", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    incline = commands.add_parser(
        "incline", help="steady flow down a rough incline against the Bagnold profile"
    )
    incline.add_argument("--tan-theta", type=float, default=0.7, help="slope (default 0.7)")
    incline.add_argument(
        "--cells", type=_positive(int, "--cells"), default=20, help="cells across the layer"
    )
    incline.add_argument("--case", default="runs/incline", help="case folder")
    incline.add_argument("--force", action="store_true", help="replace an existing case")
    incline.set_defaults(run=_incline)

    silo = commands.add_parser("silo-box", help="the reference silo without insert (blockMesh)")
    silo.add_argument(
        "--cells", type=_positive(int, "--cells"), default=128, help="cells across the silo"
    )
    silo.add_argument(
        "--end-time", type=_positive(float, "--end-time"), default=40.0, help="end time"
    )
    silo.add_argument("--case", default="runs/silo-box", help="case folder")
    silo.add_argument("--force", action="store_true", help="replace an existing case")
    silo.set_defaults(run=_silo_box)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (FoamError, ValueError) as exc:
        print(f"pysilo: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
