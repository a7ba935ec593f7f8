"""An HTML report of a study: its table (with cost columns) and figures.

The page is templates/report/index.html, rendered by Jinja2 (which escapes
every text) from plain sections: a heading, a paragraph, tables, a figure
or a gallery of the cases' pictures.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from . import extensions, optimise
from .study import shown_columns
from .templating import render_page


@dataclass
class Section:
    """One part of the report's page; `tables` are pandas' own HTML."""

    heading: str = ""
    text: str = ""
    tables: list[str] = field(default_factory=list)
    figure: str = ""
    caption: str = ""
    gallery: list[tuple[str, str]] = field(default_factory=list)


def build_report(directory: Path) -> Path:
    """Write `<directory>/report/index.html` with its PNGs beside it, for a
    study's folder or an optimisation's."""
    directory = Path(directory)
    table_path = directory / "table.parquet"
    if not table_path.is_file():
        raise FileNotFoundError(f"{table_path} does not exist: run the study first")
    table = pd.read_parquet(table_path)
    out = directory / "report"
    out.mkdir(parents=True, exist_ok=True)
    if optimise.is_optimisation(directory):
        optimisation = optimise.load_optimisation(directory / "optimisation.yaml")
        sections = _optimisation_sections(optimisation, directory, table, out)
        return _page(out, "pysilo optimisation", f"Optimisation {optimisation.name}", sections)
    done = table[table.status == "completed"]
    varying = _varying_parameters(table)
    sections = [_table_section(table, ("case", *varying))]

    if not done.empty:
        names = _labels(done, varying)
        fig = Figure(figsize=(6, 3.2))
        ax = fig.subplots()
        ax.bar(names, done.Q, yerr=done.Q_uncertainty, color="steelblue", capsize=3)
        ax.set_ylabel("Q / sqrt(g d^3)")
        ax.set_title("Flow rate")
        ax.tick_params(axis="x", rotation=30)
        sections.append(_figure(fig, out / "flow_rate.png", "Flow rate per case, with its uncertainty"))

        fig = Figure(figsize=(6, 3.2))
        ax = fig.subplots()
        x = np.arange(len(names))
        ax.bar(x - 0.2, done.static_above_insert, 0.4, label="above the insert")
        ax.bar(x + 0.2, done.static_rest, 0.4, label="elsewhere")
        ax.set_xticks(x, names, rotation=30)
        ax.set_ylabel("static fraction")
        ax.legend()
        sections.append(_figure(fig, out / "static_fraction.png", "Static fraction per case"))

        if "model" in done.columns and done.model.nunique() > 1:
            sections.extend(_against_base(done, [v for v in varying if v != "run.model"], out))

        if {"insert.width", "insert.gap"} <= set(done.columns):
            models = sorted(done.model.unique()) if "model" in done.columns else [None]
            for model in models:
                subset = done if model is None else done[done.model == model]
                suffix = "" if len(models) == 1 else f"_{model}"
                for column, title in (("Q", "Q"), ("static_fraction", "static fraction")):
                    grid = subset.pivot_table(index="insert.gap", columns="insert.width", values=column)
                    fig = Figure(figsize=(5, 4))
                    ax = fig.subplots()
                    shown = ax.pcolormesh(
                        _edges(grid.columns.to_numpy(float)),
                        _edges(grid.index.to_numpy(float)),
                        grid.to_numpy(),
                        shading="flat",
                        cmap="viridis",
                    )
                    fig.colorbar(shown, ax=ax, label=title)
                    ax.set_xlabel("insert width W_i / d")
                    ax.set_ylabel("height above the base H_i / d")
                    which = "" if model is None else f", {model} model"
                    sections.append(
                        _figure(fig, out / f"map_{column}{suffix}.png", f"{title} over insert width and height{which}")
                    )

        cases = [(row.case, directory / "cases" / row.case) for _, row in done.iterrows()]
        sections.append(_gallery(cases, ("velocity", "pressure", "static"), out, "Velocity, pressure and static zones"))

    return _page(out, "pysilo study", f"Study {directory.name}", [s for s in sections if s is not None])


def _page(out: Path, title: str, heading: str, sections: list[Section]) -> Path:
    page = out / "index.html"
    page.write_text(render_page("report/index.html", title=title, heading=heading, sections=sections))
    return page


def _optimisation_sections(
    optimisation: optimise.Optimisation, directory: Path, table: pd.DataFrame, out: Path
) -> list[Section]:
    """Every trial on the Q / static-fraction plane with the best designs (or
    the Pareto front), the best so far against the trials, each parameter's
    importance, and the best designs' pictures beside the no-insert silo's."""
    goal = optimisation.goal
    keys = [d.key for d in optimisation.space]
    sections = [_table_section(table, ("trial", *keys, "state", "Q_ratio", "feasible"))]
    reference = table[table.trial < 0]
    trials = table[(table.trial >= 0) & (table.status == "completed")]
    best = optimise.best(table, goal)
    if trials.empty or reference.empty or reference.iloc[0].status != "completed":
        return sections
    q_reference = float(reference.iloc[0].Q)
    objective = goal.minimise

    fig = Figure(figsize=(5.5, 4.5))
    ax = fig.subplots()
    shown = ax.scatter(trials.Q, trials[objective], c=trials.trial, cmap="viridis", zorder=3, label="trials")
    fig.colorbar(shown, ax=ax, label="trial")
    ax.scatter([q_reference], [reference.iloc[0][objective]], marker="*", s=150, color="k", label="no insert")
    if goal.min_flow_ratio is not None:
        kept = f"Q = {goal.min_flow_ratio:g} Q_empty"
        ax.axvline(goal.min_flow_ratio * q_reference, color="grey", ls="--", label=kept)
    if not best.empty:
        line = "-" if goal.pareto else "none"
        ax.plot(best.Q, best[objective], marker="o", ms=12, mfc="none", color="crimson", ls=line, label="best")
    ax.set_xlabel("Q / sqrt(g d^3)")
    ax.set_ylabel(objective.replace("_", " "))
    ax.legend(fontsize=8)
    what = "the Pareto front" if goal.pareto else "the best feasible designs"
    sections.append(_figure(fig, out / "trials.png", f"Every trial on the Q / {objective} plane, with {what}"))

    if not goal.pareto:
        ordered = table[table.trial >= 0].sort_values("trial")
        values = np.where(ordered.feasible.astype(bool), ordered[objective].astype(float), np.nan)
        running = np.fmin.accumulate(np.where(np.isnan(values), np.inf, values))
        fig = Figure(figsize=(5.5, 3.2))
        ax = fig.subplots()
        ax.step(ordered.trial, np.where(np.isinf(running), np.nan, running), where="post")
        ax.axvline(optimisation.startup - 0.5, color="grey", ls=":", label="end of the random start")
        ax.set_xlabel("trial")
        ax.set_ylabel(f"best feasible {objective.replace('_', ' ')}")
        ax.legend(fontsize=8)
        sections.append(_figure(fig, out / "best_so_far.png", "The best feasible design so far, against the trials"))

    weights = optimise.importances(optimisation, directory)
    if weights:
        fig = Figure(figsize=(5, 2.5))
        ax = fig.subplots()
        ax.barh(list(weights), list(weights.values()), color="steelblue")
        ax.set_xlabel(f"importance for {objective.replace('_', ' ')}")
        sections.append(_figure(fig, out / "importance.png", "Each parameter's importance (PED-ANOVA)"))

    folders = [("no insert", directory / optimise.REFERENCE)]
    folders += [(f"trial {int(row.trial)}", directory / "trials" / row.case) for _, row in best.head(3).iterrows()]
    sections.append(_gallery(folders, ("velocity", "static"), out, "The best designs beside the no-insert silo"))
    return [s for s in sections if s is not None]


def _gallery(cases: list[tuple[str, Path]], kinds: tuple[str, ...], out: Path, title: str) -> Section | None:
    """The cases' pictures (label, case folder), copied beside the page; None without any."""
    pictures = []
    for label, folder in cases:
        for kind in kinds:
            source = folder / "pictures" / f"{kind}.png"
            if source.is_file():
                target = out / f"{folder.name}_{kind}.png"
                shutil.copyfile(source, target)
                pictures.append((target.name, f"{kind}, {label}"))
    return Section(heading=title, gallery=pictures) if pictures else None


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges around sorted grid values (for pcolormesh)."""
    if len(centres) == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    mids = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate(([2 * centres[0] - mids[0]], mids, [2 * centres[-1] - mids[-1]]))


def _varying_parameters(table: pd.DataFrame) -> list[str]:
    """The study's parameters (dotted keys) that take more than one value."""
    return [c for c in table.columns if "." in c and table[c].astype(str).nunique() > 1]


def _labels(rows: pd.DataFrame, varying: list[str]) -> list[str]:
    if not varying:
        return rows.case.astype(str).tolist()
    return [" ".join(str(row[v]) for v in varying) for _, row in rows.iterrows()]


def _against_base(done: pd.DataFrame, others: list[str], out: Path) -> list[Section]:
    """Each extension's Q and static fraction against the base model's for the
    same case, with the x = y line."""
    base = done[done.model == "base"]
    if base.empty:
        return []
    keys = others or ["case"]
    sections = []
    for column, title in (("Q", "Q"), ("static_fraction", "static fraction")):
        fig = Figure(figsize=(4.5, 4.5))
        ax = fig.subplots()
        reference = base.set_index(keys)[column]
        values = [reference.to_numpy()]
        for model in sorted(set(done.model) - {"base"}):
            paired = done[done.model == model].set_index(keys)[column]
            common = reference.index.intersection(paired.index)
            if common.empty:
                continue
            ax.scatter(reference.loc[common], paired.loc[common], label=model, zorder=3)
            values.append(paired.loc[common].to_numpy())
        everything = np.concatenate(values)
        top = float(np.nanmax(everything)) * 1.05 if everything.size else 1.0
        ax.plot([0, top], [0, top], color="grey", lw=1, label="x = y")
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_xlabel(f"{title}, base model")
        ax.set_ylabel(f"{title}, extension")
        ax.legend()
        sections.append(
            _figure(fig, out / f"extensions_{column}.png", f"{title} of each extension against the base model")
        )
    per_case = extensions.ratios(done, keys)
    if not per_case.empty:
        summary = extensions.spread(per_case, keys)
        per_case.to_csv(out / "extension_ratios.csv", index=False)
        summary.to_csv(out / "extension_spread.csv", index=False)
        (out / "extensions.md").write_text(extensions.markdown(done, per_case, summary, keys))
        sections.append(
            Section(
                heading="Each extension against the base model",
                text="Q / Q_base per case with its uncertainty from both fits, and the change of the static "
                "fractions; across cases, the ratio's mean and spread, and the case furthest from the rest: its "
                "distance from their mean in its combined uncertainty (the pattern holds below "
                f"{extensions.OUTLIER_SCORE:g}). Also in extension_ratios.csv, extension_spread.csv and "
                "extensions.md.",
                tables=[_html_table(per_case), _html_table(summary)],
            )
        )
    return sections


def _html_table(table: pd.DataFrame) -> str:
    return table.to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep="")


def _table_section(table: pd.DataFrame, first: tuple[str, ...]) -> Section:
    return Section(
        heading="Cases",
        text="Cost: wall time (s), time steps and cells of each run; shared_spin_up_wall_time "
        "and shared_spin_up_steps are those of a base-model spin-up that the case continued and that "
        "ran once for all the cases of its scene, not counted in its own. "
        "Error: Q_uncertainty is the fit's; Q_mesh_error is Q's estimated relative distance from the "
        "converged mesh's Q (the mesh-error model fitted to the scene ladders, docs/accuracy.md), "
        "Q_converged the Q it implies, and mesh_error_note what the estimate rests on or why the case has "
        "none; Q_dt_error is Q's signed relative distance from its dt -> 0 value at that "
        "resolution and maximum dt, as benchmarks/timestep_study.py measured it for the reference "
        "silo without insert (docs/validation/timestep-study.md), empty where not measured.",
        tables=[_html_table(table[shown_columns(table, first=first)])],
    )


def _figure(fig, path: Path, caption: str) -> Section:
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return Section(figure=path.name, caption=caption)
