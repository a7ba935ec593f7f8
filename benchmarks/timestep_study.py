#!/usr/bin/env python3
"""Q and the static fraction against the maximum time step, granularInterFoam
beside stock interFoam with the same muI library, at one or more resolutions.

Variants (--variants):
  interFoam                    stock interFoam, momentum predictor off
  interFoam-predictor          stock interFoam, momentum predictor on
  granular                     granularInterFoam at pysilo's defaults (predictor off,
                               SIMPLEC with consistentMaxRatio 1e4, 2 pressure correctors)
  granular-ncorr3              the defaults with 3 pressure correctors
  granular-tight               the defaults with the tight linear solvers (TIGHT: 3 pressure
                               correctors, 2 MULES corrections, DIC-smoothed pressure, its first
                               correctors to 1% and the last to 1e-8);
                               the variants below run with them, and are judged against it
  granular-piso                predictor off, PISO (interFoam's coupling)
  granular-tight-ncorr2        the tight linear solvers with 2 pressure correctors
  granular-bounded             PISO, the step bounded by maxViscousNo 40
  granular-simplec10           SIMPLEC with pimpleFoam's mobility cap of 10
  granular-predictor           predictor on, PISO, the whole mu(I) stress implicit
  granular-predictor-bounded   the same, the step bounded by maxViscousNo 40
  dilatancy, nonlocal, both    granularInterFoam's defaults with that model, after
                               a base-model spin-up to t = 15 (the extension study's);
                               with -tight, with the tight linear solvers
  nonlocal-openfoam-ddt        the nonlocal model with OpenFOAM's ddtCorr coefficient
                               (its default is 1); -outer2, -outer3: with 2 or 3
                               outer correctors
  nonlocal-outer2, -outer3     the nonlocal model's defaults with 2 or 3 outer
                               correctors; nonlocal-outer3-corr1: 3 outer
                               correctors of one pressure corrector each;
                               nonlocal-ncorr2: 2 pressure correctors

Each (variant, resolution, max dt) is one run of the reference silo (or the
narrow one). Per variant and resolution the table gives Q, its fit
uncertainty, the spread of the outflow rates in 2.5-unit bins over the
second half of Q's fit window (largest less smallest, over their mean) and
the standard deviation of the outflow sampled every step over the same half
(over its mean: an oscillation faster than a bin), the static fraction,
steps, the mean step, wall time and wall time per unit of simulated time; Q's error against the dt -> 0 value of the
granular variant at that resolution (a model variant's against its own) (first order from its two smallest
steps where its three smallest are monotone, else its smallest step's Q),
and for each variant the largest max dt whose Q is within 1% of it.
Finished runs are reused (an interrupted study resumes). Writes
<dir>/timestep_study.csv and, with --docs, the record
docs/validation/timestep-study.md and pysilo/data/timestep-study.csv, where
the runs of this invocation replace the same (variant, mesh, max dt) and the
docs' other rows are kept.

    .venv/bin/python benchmarks/timestep_study.py --resolutions 128 --half \\
        --end-time 40 --dts 0.1 0.05 0.02 0.01 0.005 0.0025 --jobs 2 \\
        --variants interFoam granular granular-simplec:0.1,0.05,0.02 \\
        granular-predictor-bounded:0.02 interFoam-predictor:0.02,0.005 \\
        --docs
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402
import solver_cases  # noqa: E402

from pysilo import case, config, post, run, spin_up  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.execution import run_all  # noqa: E402
from pysilo.fields import binned_outflow, function_object_table  # noqa: E402
from pysilo.mesh_error import UNRECORDED_MAX_CO  # noqa: E402
from pysilo.numerics import silo_numerics  # noqa: E402
from pysilo.study import SPIN_UP  # noqa: E402

SILOS = {
    "narrow": {"silo": solver_cases.NARROW_SILO},
    "reference": {},
}

#: The linear solvers' settings the rows marked "tight" ran with: three
#: pressure correctors (those before the last to 1% of their initial
#: residual), two MULES corrections, the pressure DIC-smoothed to 1e-8 (the
#: defaults are two correctors, the first to a fifth, one MULES correction
#: and Gauss-Seidel, docs/accuracy.md)
TIGHT = {
    "n_correctors": 3,
    "n_alpha_correctors": 2,
    "pressure_smoother": "DIC",
    "pressure_tolerance": 1e-8,
    "pressure_rel_tol": 0.01,
}

#: variant -> (solver, numerics overrides)
VARIANTS = {
    "granular": ("granularInterFoam", {}),
    "granular-ncorr3": ("granularInterFoam", {"n_correctors": 3}),
    "granular-tight": ("granularInterFoam", TIGHT),
    "interFoam": ("interFoam", {**TIGHT, "momentum_predictor": False}),
    "interFoam-predictor": ("interFoam", {**TIGHT, "momentum_predictor": True}),
    "granular-piso": ("granularInterFoam", {**TIGHT, "consistent": False}),
    "granular-tight-ncorr2": ("granularInterFoam", {**TIGHT, "n_correctors": 2}),
    "granular-bounded": ("granularInterFoam", {**TIGHT, "consistent": False, "max_viscous_number": 40.0}),
    "granular-simplec10": ("granularInterFoam", {**TIGHT, "consistent": True, "consistent_max_ratio": 10.0}),
    "granular-predictor": ("granularInterFoam", {**TIGHT, "momentum_predictor": True, "consistent": False}),
    "granular-predictor-bounded": (
        "granularInterFoam",
        {**TIGHT, "momentum_predictor": True, "consistent": False, "max_viscous_number": 40.0},
    ),
}

#: variants that run another model than base, at its default numerics (or
#: those with the tight linear solvers); each is its own time-step reference
#: (the study rows' Q_dt_error of that model)
MODEL_VARIANTS = {
    "dilatancy": "dilatancy",
    "nonlocal": "nonlocal",
    "both": "both",
    "dilatancy-tight": "dilatancy",
    "nonlocal-tight": "nonlocal",
    "both-tight": "both",
}
#: nonlocal variants judged against the nonlocal model's own small-step
#: limit, and their numerics: OpenFOAM's ddtCorr coefficient instead of the
#: nonlocal model's 1, and with either coefficient the fluidity solved again
#: in each of 2 or 3 outer correctors
MODEL_COUPLINGS = {
    "nonlocal-openfoam-ddt": {"ddt_phi_coeff": None},
    "nonlocal-openfoam-ddt-outer2": {"ddt_phi_coeff": None, "n_outer_correctors": 2},
    "nonlocal-openfoam-ddt-outer3": {"ddt_phi_coeff": None, "n_outer_correctors": 3},
    "nonlocal-outer2": {"n_outer_correctors": 2},
    "nonlocal-outer3": {"n_outer_correctors": 3},
    "nonlocal-outer3-corr1": {"n_outer_correctors": 3, "n_correctors": 1},
    "nonlocal-ncorr2": {"n_correctors": 2},
}
MODEL_VARIANTS.update(dict.fromkeys(MODEL_COUPLINGS, "nonlocal"))
VARIANTS.update(
    {
        name: ("granularInterFoam", TIGHT if name.endswith("-tight") else MODEL_COUPLINGS.get(name, {}))
        for name in MODEL_VARIANTS
    }
)
# its rows were measured with OpenFOAM's coefficient
VARIANTS["nonlocal-tight"] = ("granularInterFoam", {**TIGHT, "ddt_phi_coeff": None})

_TIGHT_TEXT = (
    "3 pressure correctors (the first two to 1% of their initial residual), 2 MULES corrections, "
    "the pressure DIC-smoothed to 1e-8"
)
DESCRIPTIONS = {
    "granular": "granularInterFoam at pysilo's defaults: predictor off, SIMPLEC with consistentMaxRatio 1e4, "
    "2 pressure correctors (the first to a fifth of its initial residual), 1 MULES correction, "
    "the pressure Gauss-Seidel-smoothed to 1e-8",
    "granular-ncorr3": "the defaults with 3 pressure correctors",
    "granular-tight": f"the defaults with the tight linear solvers: {_TIGHT_TEXT}",
    "interFoam": "stock interFoam with the muI library, momentum predictor off (PISO), the tight linear solvers",
    "interFoam-predictor": "stock interFoam, momentum predictor on, the tight linear solvers",
    "granular-piso": "granularInterFoam with PISO (interFoam's coupling), predictor off, the tight linear solvers",
    "granular-tight-ncorr2": "the tight linear solvers with 2 pressure correctors",
    "granular-bounded": "PISO, the step bounded by maxViscousNo 40, the tight linear solvers",
    "granular-simplec10": "SIMPLEC with pimpleFoam's mobility cap of 10, the tight linear solvers",
    "granular-predictor": "predictor on, PISO, the whole mu(I) stress implicit, the tight linear solvers",
    "granular-predictor-bounded": "predictor on, PISO, the step bounded by maxViscousNo 40, the tight linear solvers",
    **{
        name: f"granularInterFoam's defaults, model {model}, after a base spin-up to t = {SPIN_UP:g}"
        + (f", with the tight linear solvers ({_TIGHT_TEXT})" if name.endswith("-tight") else "")
        for name, model in MODEL_VARIANTS.items()
    },
    "nonlocal-openfoam-ddt": "the nonlocal model with OpenFOAM's ddtCorr coefficient (numerics.ddt_phi_coeff "
    "null) instead of its default 1, judged against nonlocal",
    "nonlocal-openfoam-ddt-outer2": "the same with 2 outer correctors (the fluidity solved in each)",
    "nonlocal-openfoam-ddt-outer3": "the same with 3 outer correctors",
    "nonlocal-outer2": "the nonlocal model's defaults with 2 outer correctors (the fluidity solved in each)",
    "nonlocal-outer3": "the nonlocal model's defaults with 3 outer correctors",
    "nonlocal-outer3-corr1": "the nonlocal model's defaults with 3 outer correctors of one pressure corrector each",
    "nonlocal-ncorr2": "the nonlocal model's defaults with 2 pressure correctors instead of 3",
    "nonlocal-tight": f"the nonlocal model with the tight linear solvers ({_TIGHT_TEXT}) and OpenFOAM's "
    "ddtCorr coefficient, after a base spin-up to t = 15",
}

#: the variant whose dt -> 0 value a coupling variant's error is measured
#: against: the variants with the tight linear solvers against the tight defaults
REFERENCES = {
    name: "granular" if name in ("granular", "granular-ncorr3") else "granular-tight"
    for name in VARIANTS
    if name not in MODEL_VARIANTS
}

REFERENCE_VARIANT = "granular"
TOLERANCE = 0.01
#: the width of the bins whose outflow rates the bin_spread column compares
SPREAD_BIN = 2.5


def bin_spread(t: np.ndarray, mass: np.ndarray, window: tuple[float, float], width: float = SPREAD_BIN) -> float:
    """The outflow rates -dM/dt in bins of `width` over the second half of
    `window`, Q's fit window: their range over their mean. An oscillating or
    drifting rate shows here, where the fitted Q and its uncertainty average
    it away; the first half is left out, where an extension may still be
    settling after its switch."""
    start = 0.5 * (window[0] + window[1])
    edges = np.arange(start, window[1] + 1e-9, width)
    if len(edges) < 3:
        return float("nan")
    rates = binned_outflow(t, mass, edges, width)
    return float((rates.max() - rates.min()) / rates.mean())


def outflow_oscillation(flow: np.ndarray, window: tuple[float, float]) -> float:
    """The standard deviation of the orifice's outflow, sampled every step
    (the case's `outflow` function object: rows of time and flux), over the
    second half of `window`, relative to its mean: an oscillation of a
    period shorter than a bin, which bin_spread averages away."""
    start = 0.5 * (window[0] + window[1])
    samples = flow[(flow[:, 0] >= start) & (flow[:, 0] <= window[1]), 1]
    if len(samples) < 2:
        return float("nan")
    return float(np.std(samples) / abs(np.mean(samples)))


def one_run(job: tuple) -> dict:
    variant, cells, dt, args = job
    solver, numerics = VARIANTS[variant]
    levels = args["orifice_refinement"]
    folder = Path(args["dir"]) / (
        f"{variant}-{cells}"
        + (f"-orifice{levels}" if levels else "")
        + f"-dt{dt:g}"
        + ("-scaled-co" if args.get("scale_co") else "")
    )
    row = {"variant": variant, "solver": solver, "cells_across": cells, "orifice_refinement": levels, "max_dt": dt}
    results_file = folder / results_module.RESULTS_NAME
    data = {
        **SILOS[args["silo"]],
        "insert": {"shape": args["shape"]},
        "mesh": {"cells_across": cells, "half": args["half"], "orifice_refinement": levels},
        "run": {"end_time": args["end_time"]},
        "numerics": {**numerics, "max_delta_t": dt},
    }
    if variant in MODEL_VARIANTS:
        data["run"].update(model=MODEL_VARIANTS[variant], spin_up=SPIN_UP)
    if args.get("scale_co"):
        # both limits of the step halve together: where the Courant limit
        # binds (the nonlocal models), max dt alone leaves the step as it is
        defaults = silo_numerics(MODEL_VARIANTS.get(variant, "base"))
        data["numerics"]["max_co"] = defaults.max_co * dt / defaults.max_delta_t
        data["numerics"]["max_alpha_co"] = defaults.max_alpha_co * dt / defaults.max_delta_t
    configured = config.from_mapping(data)
    # the step is the smaller of max dt and the Courant limit's: the study's
    # error columns look a row up by both
    row["max_co"] = configured.numerics.max_co
    try:
        if not results_file.is_file() and args.get("no_run"):
            row["status"] = "not run"
            return row
        if not results_file.is_file():
            case.write_case(configured, folder, force=True, solver=solver)
            record = (
                spin_up.run_configured(folder, progress=False)
                if variant in MODEL_VARIANTS
                else run.run_case(folder, progress=False, solver=solver)
            )
            post.post_process(folder, record)
        results = results_module.load(folder)
    except (run.RunError, post.PostError, OSError, ValueError) as exc:
        row["status"] = f"failed: {str(exc).splitlines()[0][:160]}"
        return row
    cost = results.cost
    t, mass = post.whole_silo_mass(folder, configured)
    row.update(
        Q=results.flow_rate.Q,
        Q_uncertainty=results.flow_rate.uncertainty,
        bin_spread=bin_spread(t, mass, results.flow_rate.window),
        outflow_std=outflow_oscillation(function_object_table(folder, "outflow"), results.flow_rate.window),
        static_fraction=results.static_fraction.total,
        steps=cost.steps,
        mean_dt=args["end_time"] / cost.steps,
        wall_time=cost.wall_time,
        wall_per_unit_time=cost.wall_time / args["end_time"],
        status="completed",
    )
    return row


def first_order_limit(group: pd.DataFrame) -> tuple[float | None, str]:
    """Q at dt -> 0, first order in dt from the two smallest mean steps, when
    the three smallest look first order (the slopes dQ/dt of the two pairs
    within a factor 1.4 of each other); otherwise the smallest step's Q, and
    which of the two it is."""
    done = group[group.status == "completed"].sort_values("mean_dt")
    if len(done) < 2:
        return None, "none"
    (dt1, q1), (dt2, q2) = done[["mean_dt", "Q"]].iloc[:2].to_numpy()
    if dt2 <= dt1 * 1.05 or len(done) < 3:
        return float(q1), "smallest step"
    dt3, q3 = done[["mean_dt", "Q"]].iloc[2].to_numpy()
    slope_fine, slope_coarse = (q2 - q1) / (dt2 - dt1), (q3 - q2) / (dt3 - dt2)
    if slope_coarse == 0 or not 1 / 1.4 <= slope_fine / slope_coarse <= 1.4:
        return float(q1), "smallest step; the steps are not in the first-order range"
    return float(q1 - dt1 * slope_fine), "first-order extrapolation"


def _judge(
    table: pd.DataFrame, level: pd.Series, name: str, reference: str, judged: list[str]
) -> tuple[list[str], dict[str, float | None]]:
    """Fill Q_dt0 and error of the `judged` variants' rows on the mesh
    `level` (a mask of table) against `reference`'s dt -> 0 value; the
    summary lines, and each variant's largest max dt within TOLERANCE."""
    ref = table[level & (table.variant == reference)]
    q0, how = first_order_limit(ref) if len(ref) else (None, "none")
    if q0 is None:
        return [f"{name}: no dt -> 0 value ({reference} needs two steps)"], {}
    lines = [f"{name}: reference Q ({how}, {reference}) = {q0:.4f}"]
    largest: dict[str, float | None] = {}
    mask = level & table.variant.isin(judged)
    table.loc[mask, "Q_dt0"] = q0
    table.loc[mask, "error"] = (table.loc[mask, "Q"] - q0) / q0
    for variant, group in table[mask & (table.status == "completed")].groupby("variant"):
        own, _ = first_order_limit(group)
        # the reference run itself does not count
        others = group[group.Q != q0] if how.startswith("smallest") else group
        within = others[(others.Q - q0).abs() <= TOLERANCE * q0]
        largest[variant] = float(within.max_dt.max()) if len(within) else None
        own_text = f"{own:.4f}" if own is not None else "-"
        lines.append(f"  {variant}: own dt -> 0 value {own_text}")
        lines.append(
            f"  {variant}: largest max dt within {TOLERANCE:.0%}: "
            + (f"{largest[variant]:g}" if largest[variant] else "none of those run")
        )
    return lines, largest


def summarise(table: pd.DataFrame) -> tuple[pd.DataFrame, list[str]]:
    table = table.copy()
    lines = []
    if "Q" not in table:
        return table, ["no run completed"]
    if "orifice_refinement" not in table:
        table["orifice_refinement"] = 0
    table["orifice_refinement"] = table.orifice_refinement.fillna(0).astype(int)
    for (cells, levels), at_level in table.groupby(["cells_across", "orifice_refinement"]):
        largest: dict[str, float | None] = {}
        level = (table.cells_across == cells) & (table.orifice_refinement == levels)
        name = f"{cells} across" + (f" + {levels} orifice levels" if levels else "")
        present = set(at_level.variant)
        for reference in (
            *dict.fromkeys(REFERENCES.values()),
            *(v for v in MODEL_VARIANTS if v not in MODEL_COUPLINGS),
        ):
            # a model variant is measured against its own small-step limit;
            # a coupling variant against its family's default
            if reference in MODEL_VARIANTS:
                judged = [
                    reference,
                    *sorted(v for v in present if v in MODEL_COUPLINGS and MODEL_VARIANTS[v] == reference),
                ]
            else:
                judged = sorted(v for v in present if REFERENCES.get(v) == reference)
            if not judged or (reference in MODEL_VARIANTS and reference not in present):
                continue
            judged_lines, judged_largest = _judge(table, level, name, reference, judged)
            lines += judged_lines
            largest.update(judged_largest)
        if largest.get("granular-tight") and largest.get("interFoam"):
            lines.append(
                "  ratio granular-tight / interFoam of those steps: "
                f"{largest['granular-tight'] / largest['interFoam']:.2f}"
            )
    return table, lines


def markdown(table: pd.DataFrame, lines: list[str], args: argparse.Namespace) -> str:
    cols = [
        "variant",
        "cells_across",
        "orifice_refinement",
        "max_dt",
        "max_co",
        "mean_dt",
        "Q",
        "Q_uncertainty",
        "bin_spread",
        "outflow_std",
        "error",
        "static_fraction",
        "steps",
        "wall_time",
        "wall_per_unit_time",
        "status",
    ]
    out = [
        record.header("Time-step study"),
        "Rows of earlier invocations (other meshes, variants and steps) are kept in the table, with the "
        "settings they ran at; this invocation's runs replace the same (variant, mesh, max dt).",
        "",
        f"Silo: {args.silo}, insert {args.shape}, {'half domain, ' if args.half else ''}t = 0 to {args.end_time:g}.",
        f"Error: against the reference Q of `{REFERENCE_VARIANT}` at the same resolution (a variant with the "
        "tight linear solvers against `granular-tight`'s); a model variant's (dilatancy, nonlocal, both) "
        "against its own (below the table).",
        "Wall times are as measured, with up to five runs sharing the machine's 2 cores: they do not "
        "compare between rows.",
        "",
        "Variants:",
        "",
        *[f"- `{name}`: {DESCRIPTIONS[name]}" for name in sorted(set(table.variant))],
        "",
        "| " + " | ".join(cols) + " |",
        "|" + "---|" * len(cols),
    ]
    for _, r in table.sort_values(["cells_across", "orifice_refinement", "variant", "max_dt"]).iterrows():
        cells = []
        for c in cols:
            v = r.get(c)
            if isinstance(v, float) and pd.isna(v):
                cells.append("")
            elif c == "error":
                cells.append(f"{v:+.2%}")
            elif c in ("bin_spread", "outflow_std"):
                cells.append(f"{v:.2%}")
            elif isinstance(v, float):
                cells.append(f"{v:.4g}")
            else:
                cells.append(str(v))
        out.append("| " + " | ".join(cells) + " |")
    out += ["", *[f"- {line.strip()}" for line in lines], ""]
    return "\n".join(out)


RUN_KEY = ["variant", "cells_across", "orifice_refinement", "max_dt", "max_co"]


def merge_into(previous: Path, table: pd.DataFrame) -> pd.DataFrame:
    """The docs' table with this invocation's runs in place of the same (variant, mesh, max dt)."""
    if not previous.is_file():
        return table
    kept = pd.read_csv(previous)
    kept["orifice_refinement"] = kept.orifice_refinement.fillna(0).astype(int)
    kept["max_co"] = kept.get("max_co", pd.Series(index=kept.index, dtype=float)).fillna(UNRECORDED_MAX_CO)
    if "steps" in kept:
        kept["steps"] = kept.steps.astype("Int64")

    def keys(frame: pd.DataFrame) -> pd.Series:
        return frame[RUN_KEY].round({"max_dt": 9, "max_co": 9}).astype(str).agg("|".join, axis=1)

    kept = kept[~keys(kept).isin(set(keys(table)))]
    return pd.concat([kept, table], ignore_index=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--silo", choices=SILOS, default="reference")
    parser.add_argument("--shape", default="none")
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128])
    parser.add_argument("--half", action="store_true", help="half domain (symmetric scenes)")
    parser.add_argument(
        "--orifice-refinement",
        type=int,
        nargs="+",
        default=[0],
        help="levels of refinement at the orifice (each a separate set of runs)",
    )
    parser.add_argument("--end-time", type=float, default=40.0)
    parser.add_argument("--dts", type=float, nargs="+", default=[0.1, 0.05, 0.02, 0.01, 0.005])
    parser.add_argument(
        "--variants",
        nargs="+",
        default=["interFoam", "granular"],
        metavar="VARIANT[:DT,DT...]",
        help=f"any of {', '.join(VARIANTS)}; after a colon, that variant's own max dts instead of --dts",
    )
    parser.add_argument(
        "--scale-co",
        action="store_true",
        help="scale the Courant limits with max dt (max Co = its default x max dt / the default max dt)",
    )
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--dir", default="runs/bench-timestep")
    parser.add_argument(
        "--docs",
        action="store_true",
        help="write the record docs/validation/timestep-study.md and pysilo/data/timestep-study.csv",
    )
    parser.add_argument(
        "--no-run",
        action="store_true",
        help="only tabulate the runs already finished (to table several invocations' runs together)",
    )
    args = parser.parse_args()

    shared = {
        "dir": args.dir,
        "silo": args.silo,
        "shape": args.shape,
        "half": args.half,
        "end_time": args.end_time,
        "no_run": args.no_run,
        "scale_co": args.scale_co,
    }
    plan = []
    for spec in args.variants:
        name, _, own = spec.partition(":")
        if name not in VARIANTS:
            parser.error(f"--variants: {name!r} is unknown; allowed: {', '.join(VARIANTS)}")
        try:
            dts = [float(x) for x in own.split(",")] if own else args.dts
        except ValueError:
            parser.error(f"--variants: {spec!r}: the steps after ':' must be numbers separated by commas")
        plan += [(name, dt) for dt in sorted(dts)]
    jobs = [
        (v, n, dt, {**shared, "orifice_refinement": k})
        for k in args.orifice_refinement
        for n in args.resolutions
        for v, dt in plan
    ]
    rows = run_all(one_run, jobs, args.jobs, name="time-step study", label=lambda job: f"{job[0]} {job[1]} dt {job[2]}")
    table = pd.DataFrame(rows)
    table = table[table.status != "not run"]
    table, lines = summarise(table)
    root = Path(args.dir)
    root.mkdir(parents=True, exist_ok=True)
    table.to_csv(root / "timestep_study.csv", index=False)
    with pd.option_context("display.width", 220, "display.max_columns", 30):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print("\n".join(lines))
    if args.docs:
        merged, merged_lines = summarise(merge_into(record.PACKAGE_DATA / "timestep-study.csv", table))
        merged.to_csv(record.PACKAGE_DATA / "timestep-study.csv", index=False)
        record.RECORDS.mkdir(parents=True, exist_ok=True)
        (record.RECORDS / "timestep-study.md").write_text(markdown(merged, merged_lines, args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
