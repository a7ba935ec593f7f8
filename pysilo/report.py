"""An HTML report of a study: its table (with cost columns) and figures."""

from __future__ import annotations

import html
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from .study import shown_columns


def build_report(directory: Path) -> Path:
    """Write `<directory>/report/index.html` with its PNGs beside it."""
    directory = Path(directory)
    table_path = directory / "table.parquet"
    if not table_path.is_file():
        raise FileNotFoundError(f"{table_path} does not exist: run the study first")
    table = pd.read_parquet(table_path)
    out = directory / "report"
    out.mkdir(parents=True, exist_ok=True)
    done = table[table.status == "completed"]
    varying = _varying_parameters(table)
    sections = [f"<h1>Study {html.escape(directory.name)}</h1>", _table_html(table, varying)]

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

        panels = []
        for _, row in done.iterrows():
            for kind in ("velocity", "pressure"):
                source = directory / "cases" / row.case / "pictures" / f"{kind}.png"
                if source.is_file():
                    target = out / f"{row.case}_{kind}.png"
                    shutil.copyfile(source, target)
                    panels.append(f'<img src="{target.name}" alt="{kind} {row.case}" width="320">')
        if panels:
            sections.append("<h2>Velocity and pressure</h2><div>" + "".join(panels) + "</div>")

    page = out / "index.html"
    page.write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>pysilo study</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
        "</style></head><body>" + "\n".join(sections) + "</body></html>\n"
    )
    return page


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


def _against_base(done: pd.DataFrame, others: list[str], out: Path) -> list[str]:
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
    return sections


def _table_html(table: pd.DataFrame, varying: list[str]) -> str:
    columns = shown_columns(table, first=("case", *varying))
    body = table[columns].to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep="")
    return (
        "<h2>Cases</h2><p>Cost: wall time (s), time steps and cells of each run. "
        "Error: Q_uncertainty is the fit's; Q_mesh_error is Q's relative distance from the "
        "extrapolated answer at the resolution used, as benchmarks/speed_vs_error.py measured "
        "it (docs/speed-vs-error.md; at the ladder's step of 0.02, so it leaves out the time-step "
        "error); Q_dt_error is Q's signed relative distance from its dt -> 0 value at that "
        "resolution and maximum dt, as benchmarks/timestep_study.py measured it for the reference "
        "silo without insert (docs/timestep-study.md). Empty where not measured.</p>" + body
    )


def _figure(fig, path: Path, caption: str) -> str:
    fig.savefig(path, dpi=110, bbox_inches="tight")
    text = html.escape(caption)
    return f'<figure><img src="{path.name}" alt="{text}"><figcaption>{text}</figcaption></figure>'
