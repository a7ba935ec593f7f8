"""The `pysilo` command: a thin shell over the Python API."""

from __future__ import annotations

import argparse
import logging
import math
import sys
import time
from pathlib import Path

from . import __version__, mesh_error, pipeline, walls
from . import case as case_module
from . import config as config_module
from . import post as post_module
from . import run as run_module
from .config import ConfigError
from .foam import FoamError
from .incline import incline
from .results import Results


def _positive(kind: type, name: str):
    def parse(text: str):
        value = kind(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be > 0, got {text}")
        return value

    return parse


def _incline(args: argparse.Namespace) -> int:
    case = case_module.fresh_folder(Path(args.case), args.force)
    start = time.perf_counter()
    result = incline(case, args.tan_theta, cells_in_layer=args.cells)
    wall = time.perf_counter() - start
    print(
        f"incline tan(theta)={args.tan_theta}, {args.cells} cells in the 20 d layer: "
        f"surface velocity {result.u[-1]:.4f} (analytic {result.u_exact[-1]:.4f}), "
        f"relative L2 error {100 * result.l2_error:.2f}%, wall time {wall:.1f} s"
    )
    return 0


def _config(args: argparse.Namespace) -> config_module.RunConfig:
    """The configuration file (if any) with the command line's overrides."""
    data: dict = {}
    if args.config:
        path = Path(args.config)
        if not path.is_file():
            raise ConfigError(f"configuration file {path} does not exist")
        data = config_module.read_mapping(path)
    if args.shape is not None:
        if "inserts" in data:
            raise ConfigError(
                f"--shape {args.shape} sets the one insert, but {args.config} lists several (inserts); "
                "change their shapes in the file"
            )
        insert = data.setdefault("insert", {})
        insert["shape"] = args.shape
        insert.pop("vertices", None)
    if args.resolution is not None:
        data.setdefault("mesh", {})["cells_across"] = args.resolution
    if args.end_time is not None:
        data.setdefault("run", {})["end_time"] = args.end_time
    if args.model is not None:
        data.setdefault("run", {})["model"] = args.model
    for item in args.set or []:
        config_module.apply_setting(data, item)
    return config_module.from_mapping(data)


def _mesh(args: argparse.Namespace) -> int:
    config = _config(args)
    _say_domain(config)
    start = time.perf_counter()
    folder = case_module.write_case(config, Path(args.case), force=args.force)
    quality = case_module.mesh_quality(config, folder)
    measure = "volume" if config.scene.silo.axisymmetric or config.scene.silo.is_3d else "area"
    print(
        f"{folder}: {quality.cells} cells, checkMesh {'OK' if quality.ok else 'FAILED'}, "
        f"max non-orthogonality {quality.max_non_orthogonality:.1f}, insert {measure} "
        f"{quality.insert_area:.3f} (error {100 * quality.insert_area_error:.3f}%), "
        f"silo {measure} error {100 * quality.area_error:.2g}%, {time.perf_counter() - start:.1f} s"
    )
    return 0 if quality.ok else 1


def _head_name(results: Results) -> str:
    """What the head left out of Q's window was (post.flow_rate)."""
    return "the switch's transient" if results.spin_up_end else "a start-up overshoot"


def _above_insert(results: Results) -> str:
    """The static share above the insert (without one, above the silo's
    mid-height about its axis: post.above_insert_regions), or why there is none."""
    share = results.static_fraction.above_insert
    where = "the insert" if results.config.scene.has_insert else "mid-height (no insert)"
    if math.isnan(share):
        return f"no grains left above {where}"
    return f"above {where} {share:.4f}"


def _print_results(folder: Path, results: Results) -> None:
    q, s, cost = results.flow_rate, results.static_fraction, results.cost
    print(
        f"{folder}: Q = {q.Q:.3f} +- {q.uncertainty:.3f} (fit over t in "
        f"[{q.window[0]:.1f}, {q.window[1]:.1f}]"
        + (f", {_head_name(results)} from t = {q.overshoot[0]:.1f} left out" if q.overshoot else "")
        + f"); static fraction {s.total:.4f} "
        f"({_above_insert(results)}"
        + "".join(f"; above insert {k} {share:.4f}" for k, share in enumerate(s.above_each, start=1))
        + f", elsewhere {s.rest:.4f}) at t = {s.time:g}; "
        f"{results.cells} cells ({results.config.domain} domain)"
        + (f", {cost.steps} steps on {cost.ranks} rank(s), wall time {cost.wall_time:.0f} s" if cost else "")
    )
    error = mesh_error.estimate(results.config)
    if error.signed is not None:
        corrected = error.corrected(q.Q)
        spread = error.corrected_uncertainty(q.Q, q.uncertainty)
        print(
            f"  mesh error: {error.describe()}; the converged mesh's Q: {corrected:.2f} +- {spread:.2f}"
            " (pysilo run --converged measures it)"
        )
    else:
        print(f"  mesh error: {error.reason}")
    if results.spin_up_end > 0:
        shared = (
            f", in a spin-up shared with the study's other cases of this scene ({cost.shared_spin_up_steps} steps, "
            f"wall time {cost.shared_spin_up_wall_time:.0f} s, not counted above)"
            if cost and cost.shared_spin_up_steps
            else ""
        )
        print(
            f"  the base model ran to t = {results.spin_up_end:g} before {results.model} took over "
            f"(run.spin_up){shared}"
        )
    if results.config.start:
        print(f"  start: {results.config.start}")
    if results.config.material is not None:
        from .engineering import summary

        print(summary(results))
    if results.wall_stress:
        peaks = walls.largest(results.wall_stress)
        print(
            "  the side walls' largest normal stress (p / (rho_s g d)): "
            + ", ".join(f"{name} {p:.2f} at y = {y:g}" for name, (p, y) in peaks.items())
        )
    print(f"  pictures: {', '.join(str(folder / p) for p in results.pictures)}")


def _say_domain(config: config_module.RunConfig) -> None:
    if config.scene.silo.is_3d:
        if config.domain == "full":
            return
        planes = " and ".join(
            {"x": "across the width's middle", "z": "across the depth's middle"}[p] for p in config.symmetry_planes
        )
        print(
            f"{config.domain} domain: the bin is its own mirror image {planes}, so only a {config.domain} is meshed; "
            "Q (a volume per time), the static fractions and the pictures are the whole bin's "
            "(mesh.half=false for the full domain)"
        )
    elif config.scene.silo.axisymmetric:
        print(
            "axisymmetric: the half domain turned about the axis as a wedge; Q (a volume per time) and the "
            "static fractions (by volume) are the whole silo's"
        )
    elif config.mesh.half:
        print(
            "half domain: the scene is its own mirror image, so only its left half is meshed; "
            "Q, the static fractions and the pictures are the whole silo's (mesh.half=false for the full domain)"
        )


def _run(args: argparse.Namespace) -> int:
    if args.converged:
        return _run_converged(args)
    config = None if args.resume else _config(args)
    if config is not None:
        _say_domain(config)
    silo = pipeline.run_silo(
        config,
        Path(args.case),
        ranks=args.np,
        resume=args.resume,
        force=args.force,
        progress=not args.quiet,
    )
    if silo.record.status == "converged":
        print(
            f"{silo.folder}: Q converged within {silo.config.stop_tolerance:g}; "
            f"stopped at t = {silo.record.reached_time:g}"
        )
    if silo.interrupted:
        print(f"{silo.folder}: interrupted at t = {silo.record.reached_time:g}; continue with --resume")
        return 130
    _print_results(silo.folder, silo.results)
    return 0


def _run_converged(args: argparse.Namespace) -> int:
    from . import converged

    if args.resume:
        raise ConfigError("--converged resumes by itself (a finished mesh is reused): give the same command again")
    config = _config(args)
    folder = Path(args.case)
    if not args.force and (folder / case_module.CONFIG_NAME).is_file():
        saved = config_module.load(folder / case_module.CONFIG_NAME)
        if saved.to_mapping() != config.to_mapping():
            raise ConfigError(f"{folder} holds another configuration's case; --force replaces it")
    converged.check(config)
    _say_domain(config)
    result = converged.run_converged(config, folder, ranks=args.np, force=args.force, progress=not args.quiet)
    for mesh in result.runs:
        start = f"from the first mesh's flow at t = {mesh.start:g}, " if mesh.start else ""
        print(
            f"{mesh.folder}: {mesh.edge_refinement} edge level(s), {start}Q = {mesh.Q:.3f} +- {mesh.uncertainty:.3f} "
            f"over t in [{result.window[0]:g}, {result.window[1]:g}]; {mesh.cells} cells, {mesh.steps} steps, "
            f"wall time {mesh.wall_time:.0f} s"
        )
    model = f"; the error model from the first mesh alone: {result.error_model_Q:.2f}" if result.error_model_Q else ""
    print(
        f"{folder}: converged Q = {result.Q:.3f} +- {result.uncertainty:.3f} ({result.method}); the first mesh "
        f"{100 * result.first_mesh_error:+.1f}%{model}; cost {result.wall_time:.0f} s wall, "
        f"{result.cost_ratio:.1f} times the first mesh's; {folder / converged.CONVERGED_NAME}"
    )
    return 0


def _post(args: argparse.Namespace) -> int:
    folder = Path(args.case)
    results = post_module.post_process(folder)
    _print_results(folder, results)
    return 0


def _study(args: argparse.Namespace) -> int:
    from . import study as study_module

    overrides = {}
    if args.resolution is not None:
        overrides["mesh.cells_across"] = args.resolution
    if args.end_time is not None:
        overrides["run.end_time"] = args.end_time
    study = study_module.load_study(args.study, overrides)
    directory = Path(args.dir or f"runs/study-{study.name}")
    start = time.perf_counter()
    table = study_module.run_study(
        study, directory, jobs=args.jobs, ranks=args.np, scheduler=args.scheduler, progress=not args.quiet
    )
    wall = time.perf_counter() - start
    shown = study_module.shown_columns(
        table,
        leave_out=(
            "steps",
            "shared_spin_up_wall_time",
            "shared_spin_up_steps",
            "cells_across",
            "Q_mesh_error",
            "Q_converged_uncertainty",
            "Q_dt_error",
            "mesh_error_note",
        ),
    )
    print(table[shown].to_string(index=False))
    failed = int((table["status"] != "completed").sum())
    print(
        f"{directory}: {len(table)} cases, {failed} not completed, wall time {wall:.0f} s; "
        f"table {directory / 'table.csv'} and .parquet"
    )
    return 0 if failed == 0 else 1


def _optimise(args: argparse.Namespace) -> int:
    from . import optimise

    optimisation = optimise.load_optimisation(args.file)
    if args.trials is not None:
        optimisation.trials = args.trials
    directory = Path(args.dir or f"runs/optimise-{optimisation.name}")
    start = time.perf_counter()
    table = optimise.run_optimisation(
        optimisation, directory, jobs=args.jobs, ranks=args.np, scheduler=args.scheduler, progress=not args.quiet
    )
    wall = time.perf_counter() - start
    shown = ["trial", *(d.key for d in optimisation.space)]
    shown += [
        c
        for c in (
            "status",
            "Q",
            "Q_converged",
            "Q_ratio",
            "feasible",
            optimisation.goal.minimise,
            "wall_time",
            "reason",
        )
    ]
    print(table[[c for c in shown if c in table.columns]].to_string(index=False))
    best = optimise.best(table, optimisation.goal)
    what = "the Pareto front" if optimisation.goal.pareto else "the best designs"
    print(f"{what}:" if not best.empty else "no design met the goal")
    if not best.empty:
        print(best[[c for c in shown if c in best.columns]].to_string(index=False))
    ran = int(table.status.isin(["completed", "failed"]).sum())
    print(
        f"{directory}: {ran} cases run (the no-insert reference among them), wall time {wall:.0f} s; "
        f"table {directory / 'table.csv'}; resume with the same command"
    )
    return 0


def _animate(args: argparse.Namespace) -> int:
    path = post_module.animate(Path(args.case), Path(args.out) if args.out else None, args.field, fps=args.fps)
    print(f"animation: {path}")
    return 0


def _batch(args: argparse.Namespace) -> int:
    from . import batch

    config_module.load(Path(args.config))  # refused here, not on the cluster
    script = batch.write_script(args.config, args.case, args.np, args.scheduler, args.hours, args.out)
    print(f"{script}: a {args.scheduler} job of {args.np} rank(s), {args.hours:g} h; submitted again, it resumes")
    if args.submit:
        print(batch.submit(script, args.scheduler))
    return 0


def _report(args: argparse.Namespace) -> int:
    from .report import build_report

    page = build_report(Path(args.dir))
    print(f"report: {page}")
    return 0


def _add_case_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", nargs="?", help="configuration file (.yaml or .toml)")
    parser.add_argument("--shape", help="insert shape (overrides the file)")
    parser.add_argument("--resolution", type=int, help="cells across the silo (default 128)")
    parser.add_argument("--end-time", type=float, help="simulated end time")
    parser.add_argument("--model", help="rheology: base | dilatancy | nonlocal | both")
    parser.add_argument(
        "--set",
        action="append",
        metavar="SECTION.NAME=VALUE",
        help="any configuration key, e.g. --set insert.gap=10 --set silo.fill_height=100",
    )
    parser.add_argument("--case", default="runs/silo", help="case folder (default runs/silo)")
    parser.add_argument("--force", action="store_true", help="replace an existing case")


def _where_cases_run(parser: argparse.ArgumentParser, folder: str, jobs: int | None, jobs_default: str) -> None:
    """A study's and an optimisation's options: its folder, and where and how its cases run."""
    parser.add_argument("--dir", help=folder)
    at_once = f"cases at once (default {jobs_default})"
    parser.add_argument("--jobs", type=_positive(int, "--jobs"), default=jobs, help=at_once)
    parser.add_argument("--np", type=_positive(int, "--np"), default=1, help="MPI ranks per case")
    parser.add_argument("--scheduler", help="run the cases on this Dask scheduler (tcp://HOST:PORT)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pysilo", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log what each stage does")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--version", action="version", version=f"pysilo {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    mesh = commands.add_parser("mesh", help="write and mesh a silo case, and check the mesh")
    _add_case_options(mesh)
    mesh.set_defaults(run=_mesh)

    run = commands.add_parser("run", help="mesh, run and post-process a silo case")
    _add_case_options(run)
    run.add_argument(
        "--np", type=_positive(int, "--np"), help="MPI ranks (default: one per 5000 cells, up to the cores)"
    )
    run.add_argument("--resume", action="store_true", help="continue an interrupted run")
    run.add_argument(
        "--converged",
        action="store_true",
        help="also run the edge family's next two meshes from this run's flow and extrapolate: the converged Q, "
        "its uncertainty and its cost (the case folder holds all three meshes)",
    )
    run.set_defaults(run=_run)

    post = commands.add_parser("post", help="post-process a finished run again")
    post.add_argument("--case", default="runs/silo", help="case folder")
    post.set_defaults(run=_post)

    study = commands.add_parser("study", help="run a parameter study (a preset or a study file)")
    study.add_argument("study", help="preset (shapes, extensions, sizes) or study file (.yaml)")
    _where_cases_run(study, "study folder (default runs/study-NAME)", None, "cores / --np")
    study.add_argument("--resolution", type=int, help="cells across the silo, for every case")
    study.add_argument("--end-time", type=float, help="simulated end time, for every case")
    study.set_defaults(run=_study)

    optimise = commands.add_parser("optimise", help="search insert designs: least static material at a kept Q")
    optimise.add_argument("file", help="optimisation file (.yaml): base, space, goal, trials, seed")
    _where_cases_run(optimise, "optimisation folder (default runs/optimise-NAME)", 1, "1")
    optimise.add_argument("--trials", type=_positive(int, "--trials"), help="designs to run (overrides the file)")
    optimise.set_defaults(run=_optimise)

    animate = commands.add_parser("animate", help="a GIF of a run's discharge from its written times")
    animate.add_argument("--case", default="runs/silo", help="case folder")
    animate.add_argument("--field", choices=["velocity", "pressure", "static"], default="velocity")
    animate.add_argument("--out", help="the GIF (default CASE/pictures/FIELD.gif)")
    animate.add_argument("--fps", type=_positive(int, "--fps"), default=4, help="frames per second")
    animate.set_defaults(run=_animate)

    batch = commands.add_parser("batch", help="a SLURM or PBS job script for one large case, resumable")
    batch.add_argument("config", help="configuration file (.yaml or .toml)")
    batch.add_argument("--case", default="runs/silo", help="case folder (default runs/silo)")
    batch.add_argument("--np", type=_positive(int, "--np"), required=True, help="MPI ranks")
    batch.add_argument("--scheduler", choices=["slurm", "pbs"], default="slurm")
    batch.add_argument("--hours", type=_positive(float, "--hours"), default=24.0, help="the job's time limit")
    batch.add_argument("--out", help="the script (default CASE.slurm or CASE.pbs beside the case)")
    batch.add_argument("--submit", action="store_true", help="submit it (sbatch or qsub must be on this machine)")
    batch.set_defaults(run=_batch)

    report = commands.add_parser("report", help="an HTML report of a study's or an optimisation's results")
    report.add_argument("dir", help="study or optimisation folder")
    report.set_defaults(run=_report)

    incline = commands.add_parser("incline", help="steady flow down a rough incline against the Bagnold profile")
    incline.add_argument("--tan-theta", type=float, default=0.7, help="slope (default 0.7)")
    incline.add_argument("--cells", type=_positive(int, "--cells"), default=20, help="cells across the layer")
    incline.add_argument("--case", default="runs/incline", help="case folder")
    incline.add_argument("--force", action="store_true", help="replace an existing case")
    incline.set_defaults(run=_incline)

    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.verbose:
        logging.basicConfig(level=logging.INFO, format="pysilo: %(name)s: %(message)s")
    try:
        return args.run(args)
    except (FoamError, ValueError, FileExistsError, run_module.RunError, post_module.PostError) as exc:
        print(f"pysilo: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
