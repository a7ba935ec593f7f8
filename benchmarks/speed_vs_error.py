#!/usr/bin/env python3
"""Speed against error: a resolution ladder of the reference silo.

For each shape and model, runs the silo at each resolution (cells across),
with orifice boxes (--orifice-levels) and levels around the orifice's edges
(--edge-levels, at the Courant number --edge-max-co), then reports wall
time, cells, steps, Q, the static fraction and Q's error against a
reference: the extrapolation of the edge family (Richardson on its three
finest levels and a least-squares Q_inf - C h^p fit, with their spread),
else the uniform ladder's Richardson value; writes a markdown table and a
plot (error against wall time). Finished runs are reused, so an
interrupted ladder resumes.

    .venv/bin/python benchmarks/speed_vs_error.py --shapes none diamond --levels 128 192 \\
        --orifice-levels 1 2 3 --edge-levels 1 2 3 --edge-max-co 0.125 --half --end-time 40 --jobs 2

Cases run at once up to --jobs (each serial). Output: <root>/ladder.csv,
the record docs/validation/speed-vs-error.{md,png} (--docs to change) and
pysilo/data/speed-vs-error.csv (--data); pysilo's study tables and run summaries quote the last
as the mesh error of the resolution each case used.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy.optimize import curve_fit  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import case, config, post, spin_up  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.execution import run_all  # noqa: E402


@dataclass(frozen=True)
class Level:
    shape: str
    model: str
    cells: int
    orifice_levels: int
    edge_levels: int
    max_co: float | None  # None: the model's default numerics
    half: bool
    end_time: float
    spin_up: float
    root: str
    no_run: bool

    @property
    def folder(self) -> Path:
        name = f"{self.shape}-{self.model}-{self.cells}"
        name += f"-orifice{self.orifice_levels}" if self.orifice_levels else ""
        name += f"-edges{self.edge_levels}" if self.edge_levels else ""
        name += f"-co{self.max_co:g}" if self.max_co is not None else ""
        return Path(self.root) / (name + ("-half" if self.half else ""))


def one_level(level: Level) -> dict | None:
    folder = level.folder
    row = {
        "shape": level.shape,
        "model": level.model,
        "cells_across": level.cells,
        "orifice_refinement": level.orifice_levels,
        "edge_refinement": level.edge_levels,
        "max_co": level.max_co,
        "half": level.half,
        "end_time": level.end_time,
    }
    results_file = folder / results_module.RESULTS_NAME
    if not results_file.is_file() and level.no_run:
        return None
    if not results_file.is_file():
        data = {
            "insert": {"shape": level.shape},
            "mesh": {
                "cells_across": level.cells,
                "half": level.half,
                "orifice_refinement": level.orifice_levels,
                "edge_refinement": level.edge_levels,
            },
            "run": {
                "end_time": level.end_time,
                "model": level.model,
                "spin_up": level.spin_up if level.model != "base" else 0.0,
            },
        }
        if level.max_co is not None:
            data["numerics"] = {"max_co": level.max_co}
        case.write_case(config.from_mapping(data), folder, force=True)
        record = spin_up.run_configured(folder, progress=False)  # with the spin-up, if any
        post.post_process(folder, record)
    results = results_module.load(folder)
    row.update(
        Q=results.flow_rate.Q,
        Q_uncertainty=results.flow_rate.uncertainty,
        static_fraction=results.static_fraction.total,
        cells=results.cells,
        steps=results.cost.steps,
        wall_time=results.cost.wall_time,
    )
    return row


def richardson(h: list[float], q: list[float]) -> tuple[float | None, float | None]:
    """Extrapolated Q and observed order from the three finest levels
    (h: cell sizes, any ratios), or (None, None) where not monotone."""
    (h1, q1), (h2, q2), (h3, q3) = sorted(zip(h, q))[:3]  # finest first
    d21, d32 = q2 - q1, q3 - q2
    if d21 == 0 or d32 / d21 <= 0:
        return None, None
    r21, r32 = h2 / h1, h3 / h2
    # solve d32/d21 = r32^p (r21^p - 1)/(r21^p - 1) ... for equal ratios: (r^p)
    p = 1.0
    for _ in range(100):  # fixed point of the general-ratio formula
        p_new = abs(math.log(abs(d32 / d21)) + math.log((r21**p - 1) / (r32**p - 1))) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            break
        p = p_new
    return q1 - d21 / (r21**p - 1), p


@dataclass(frozen=True)
class Reference:
    Q: float
    uncertainty: float | None
    order: float | None
    kind: str


def family_reference(group: pd.DataFrame, edge_base: int) -> Reference | None:
    """The extrapolated Q of the edge family (the finest bulk's rows with
    `edge_base` orifice levels, 0 and more edge levels), or None if it has
    fewer than three members. Two estimates: three-level Richardson on the
    finest three, and the least-squares fit of Q = Q_inf - C h^p to all of
    them; the reference is their mean and its uncertainty half their
    distance plus the finest Q's own uncertainty."""
    family = group[group.orifice_refinement == edge_base]
    if family.edge_refinement.max() <= 0:
        return None
    bulk = family[family.edge_refinement > 0].cells_across.max()
    family = family[family.cells_across == bulk].sort_values("h_min")
    if len(family) < 3:
        return None
    h, q = family.h_min.to_numpy(), family.Q.to_numpy()
    by_richardson, order = richardson(h.tolist(), q.tolist())
    try:
        (q_inf, _, p), _ = curve_fit(
            lambda x, q_inf, c, p: q_inf - c * x**p, h, q, p0=(q[0], (q[-1] - q[0]) / h[-1], 1.0), maxfev=20000
        )
    except RuntimeError:
        q_inf = None
    estimates = [e for e in (by_richardson, q_inf) if e is not None and np.isfinite(e)]
    if not estimates:
        return None
    centre = float(np.mean(estimates))
    spread = 0.5 * (max(estimates) - min(estimates))
    uncertainty = spread + float(family.Q_uncertainty.iloc[0])
    return Reference(centre, uncertainty, order, f"edge family at {bulk}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--shapes", nargs="+", default=["none", "diamond"])
    parser.add_argument("--models", nargs="+", default=["base"])
    parser.add_argument("--levels", nargs="+", type=int, default=[128, 192, 256, 384])
    parser.add_argument(
        "--orifice-levels",
        nargs="*",
        type=int,
        default=[],
        help="also run the coarsest level (or --refined-levels) with these levels of orifice refinement "
        "(against the same reference)",
    )
    parser.add_argument(
        "--refined-levels",
        nargs="*",
        type=int,
        default=None,
        help="the cells-across levels that get --orifice-levels (default: the coarsest)",
    )
    parser.add_argument(
        "--edge-levels",
        nargs="*",
        type=int,
        default=[],
        help="also run --refined-levels with --edge-base orifice levels and these levels around the orifice's "
        "edges (mesh.edge_refinement)",
    )
    parser.add_argument("--edge-base", type=int, default=2, help="orifice levels under --edge-levels")
    parser.add_argument(
        "--edge-max-co",
        type=float,
        default=0.125,
        help="numerics.max_co of the --edge-levels runs: 0.125 converges Q in the step there, the default 0.5 "
        "does not (docs/accuracy.md)",
    )
    parser.add_argument("--spin-up", type=float, default=15.0, help="run.spin_up of the extensions")
    parser.add_argument("--half", action="store_true", help="half domains (symmetric scenes)")
    parser.add_argument("--end-time", type=float, default=40.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--root", type=Path, default=Path("runs/speed-vs-error"))
    parser.add_argument(
        "--docs",
        type=Path,
        default=record.RECORDS,
        help="where the record (docs/validation/speed-vs-error.md, .png) goes; the ladder's table goes to --data",
    )
    parser.add_argument(
        "--data", type=Path, default=record.PACKAGE_DATA, help="where speed-vs-error.csv, which pysilo reads, goes"
    )
    parser.add_argument(
        "--no-run",
        action="store_true",
        help="only tabulate the levels already finished (to table several invocations' runs together)",
    )
    args = parser.parse_args()

    refined_levels = args.refined_levels if args.refined_levels is not None else [min(args.levels)]
    meshes = [(n, 0, 0) for n in sorted(args.levels, reverse=True)]
    meshes += [(n, k, 0) for n in refined_levels for k in args.orifice_levels if k]
    meshes += [(n, args.edge_base, e) for n in refined_levels for e in args.edge_levels if e]
    jobs = [
        Level(
            s,
            m,
            n,
            k,
            e,
            args.edge_max_co if e else None,
            args.half,
            args.end_time,
            args.spin_up,
            str(args.root),
            args.no_run,
        )
        for s in args.shapes
        for m in args.models
        for n, k, e in meshes
    ]
    rows = [row for row in run_all(one_level, jobs, args.jobs, name="mesh ladder") if row is not None]
    table = pd.DataFrame(rows).sort_values(["shape", "model", "orifice_refinement", "cells_across"])

    width = 150.0
    table["h_min"] = width / table.cells_across / 2.0 ** (table.orifice_refinement + table.edge_refinement)
    summaries = []
    for (shape, model), group in table.groupby(["shape", "model"]):
        estimate = family_reference(group, args.edge_base)
        if estimate is None:
            uniform = group[group.orifice_refinement == 0]
            extrapolated, order = (
                richardson((width / uniform.cells_across).tolist(), uniform.Q.tolist())
                if len(uniform) >= 3
                else (None, None)
            )
            finest = uniform.sort_values("cells_across").Q.iloc[-1] if len(uniform) else group.Q.max()
            estimate = Reference(
                extrapolated if extrapolated is not None else finest,
                None,
                order,
                "uniform Richardson" if extrapolated is not None else "finest",
            )
        reference = estimate.Q
        table.loc[group.index, "Q_error"] = (group.Q - reference).abs() / abs(reference)
        table.loc[group.index, "Q_signed_error"] = (group.Q - reference) / abs(reference)
        table.loc[group.index, "reference"] = estimate.kind
        table.loc[group.index, "reference_Q"] = reference
        table.loc[group.index, "reference_uncertainty"] = estimate.uncertainty
        summaries.append((shape, model, estimate))
    args.root.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.root / "ladder.csv", index=False)
    args.docs.mkdir(parents=True, exist_ok=True)
    # what pysilo's study tables quote as the mesh error of a resolution
    # (default numerics only: a row run at a smaller Courant number is a
    # reference, not a setting a study runs)
    default_numerics = table[table.max_co.isna()]
    default_numerics[
        [
            "shape",
            "model",
            "cells_across",
            "orifice_refinement",
            "edge_refinement",
            "half",
            "end_time",
            "Q",
            "Q_error",
            "Q_signed_error",
            "reference",
            "reference_Q",
            "reference_uncertainty",
        ]
    ].to_csv(args.data / "speed-vs-error.csv", index=False)

    lines = [
        f"Reference silo, {'half domain (symmetry plane on the axis)' if args.half else 'full domain'}, "
        f"t = {args.end_time:g}, default numerics unless a Courant number is given; {args.jobs} runs at a time "
        "on the machine's cores. Q's error is against the reference below: the extrapolation of the edge "
        "family (the orifice's boxes, then levels around its two edges) where one was run, else the uniform "
        "ladder's Richardson value.",
        "",
        "| shape | model | cells across | orifice levels | edge levels | max Co | smallest cell | cells | steps | "
        "wall time (s) | Q | +- | error | static fraction |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        co = "" if pd.isna(r.max_co) else f"{r.max_co:g}"
        lines.append(
            f"| {r['shape']} | {r['model']} | {r.cells_across} | {r.orifice_refinement} | {r.edge_refinement} | "
            f"{co} | {r.h_min:.4f} | {r.cells} | {r.steps} | {r.wall_time:.0f} | {r.Q:.3f} | "
            f"{r.Q_uncertainty:.3f} | {100 * r.Q_signed_error:+.2f}% | {r.static_fraction:.4f} |"
        )
    lines.append("")
    for shape, model, estimate in summaries:
        text = f"- {shape}, {model}: reference Q = {estimate.Q:.3f}"
        if estimate.uncertainty is not None:
            text += f" +- {estimate.uncertainty:.3f} ({100 * estimate.uncertainty / estimate.Q:.1f}%)"
        if estimate.order is not None:
            text += f", observed order {estimate.order:.2f}"
        lines.append(text + f" ({estimate.kind}).")
    text = "\n".join(lines) + "\n"
    print(text)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    table["family"] = np.where(
        table.edge_refinement > 0, "edges", np.where(table.orifice_refinement > 0, "orifice", "uniform")
    )
    styles = {"uniform": "o-", "orifice": "s--", "edges": "^:"}
    for (shape, model, family), group in table.groupby(["shape", "model", "family"]):
        group = group.sort_values("h_min", ascending=False)
        ax.loglog(
            group.wall_time,
            group.Q_error.clip(lower=1e-5),
            styles[family],
            label=f"{shape}, {model}, {family}",
        )
        if shape != table["shape"].iloc[0]:
            continue  # the shapes' points nearly coincide: label one shape's
        for _, r in group.iterrows():
            tag = str(r.cells_across)
            tag += f"+{r.orifice_refinement}" if r.orifice_refinement else ""
            tag += f"+{r.edge_refinement}e" if r.edge_refinement else ""
            if r.orifice_refinement == 2 and not r.edge_refinement and r.cells_across == 128:
                tag += " (default)"
            ax.annotate(tag, (r.wall_time, max(r.Q_error, 1e-5)), fontsize=7)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error of Q")
    ax.legend(fontsize=7)
    args.docs.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.docs / "speed-vs-error.png", dpi=110, bbox_inches="tight")
    (args.docs / "speed-vs-error.md").write_text(
        record.header("Speed against error: the mesh ladder")
        + "\n"
        + text
        + "\n![error against wall time](speed-vs-error.png)\n\n"
        "What the ladder says, and the default resolution: [accuracy](../accuracy.md).\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
