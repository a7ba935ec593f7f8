#!/usr/bin/env python3
"""Mesh ladders of several scenes: the data of pysilo's mesh-error model.

Each scene runs on the default mesh (128 cells across the reference width,
2 orifice levels) and on the edge family above it (1 and 2 levels around
the orifice's edges, max Co 0.125); the three-level Richardson value of the
family is the scene's converged Q, and each mesh's error is measured
against it. Scenes marked held-out are left out of the model's fit and
check it. Finished runs are reused, so an interrupted ladder resumes.

    .venv/bin/python benchmarks/scene_ladders.py --jobs 2

Output: <root>/<scene>/edges<k>/ (the runs), pysilo/data/scene-ladders.csv
(which pysilo.mesh_error fits), the record docs/validation/scene-ladders.md.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import record  # noqa: E402

from pysilo import case, config, mesh_error, post, spin_up  # noqa: E402
from pysilo import results as results_module  # noqa: E402
from pysilo.converged import extrapolate, richardson  # noqa: E402
from pysilo.execution import run_all  # noqa: E402

#: Scene name -> (configuration sections, role[, finest edge level]); every
#: scene is symmetric about its axis and runs as a half domain (the
#: cylinder as its wedge). Role "fit": the base error model's data;
#: "held-out": its check; "dilatancy": the dilatancy model's own ladder
SCENES: dict[str, tuple] = {
    "reference": ({"insert": {"shape": "none"}}, "fit"),
    "orifice-18.75": ({"insert": {"shape": "none"}, "silo": {"orifice": 18.75}}, "fit"),
    # its orifice boxes span most of the silo: two edge levels only
    "orifice-28.125": ({"insert": {"shape": "none"}, "silo": {"orifice": 28.125}}, "fit", 1),
    "hopper-45": ({"insert": {"shape": "none"}, "silo": {"hopper_angle": 45}}, "fit"),
    "hopper-60": ({"insert": {"shape": "none"}, "silo": {"hopper_angle": 60}}, "fit"),
    "axisymmetric": ({"insert": {"shape": "none"}, "silo": {"geometry": "axisymmetric"}}, "fit"),
    "two-inserts": ({"inserts": [{"shape": "diamond", "top": 50}, {"shape": "diamond", "top": 100}]}, "fit"),
    "hopper-70-orifice-14.06": (
        {"insert": {"shape": "none"}, "silo": {"hopper_angle": 70, "orifice": 14.0625}},
        "held-out",
    ),
    # after the base model's spin-up (to about t = 15) the dilatancy's rate
    # falls to its own over a few units of time: a later window, a longer run
    "reference-dilatancy": (
        {"insert": {"shape": "none"}, "run": {"model": "dilatancy", "end_time": 40.0}},
        "dilatancy",
    ),
}

EDGE_LEVELS = (0, 1, 2)
#: The window every rung's Q is measured over: in the wider orifices and
#: the hoppers the rate still rises by 3% to 6% over a run to t = 30, so
#: each run's own window would compare different times of the discharge
WINDOW = (15.0, 30.0)
#: The dilatancy's window, after its fall from the base model's rate
DILATANCY_WINDOW = (25.0, 40.0)
EDGE_MAX_CO = mesh_error.EDGE_FAMILY_MAX_CO


@dataclass(frozen=True)
class Rung:
    scene: str
    edges: int
    end_time: float
    root: str
    no_run: bool
    sections: dict = field(hash=False, compare=False, default_factory=dict)

    @property
    def folder(self) -> Path:
        return Path(self.root) / self.scene / f"edges{self.edges}"


def one_rung(rung: Rung) -> dict | None:
    """One rung's row, or None (with the reason printed) where it failed:
    the rest of the ladders carry on."""
    try:
        return _rung_row(rung)
    except Exception as exc:  # noqa: BLE001 - recorded, and the ladders carry on
        print(f"{rung.folder}: failed: {type(exc).__name__}: {exc}", flush=True)
        return None


def _rung_row(rung: Rung) -> dict | None:
    folder = rung.folder
    results_file = folder / results_module.RESULTS_NAME
    if not results_file.is_file():
        if rung.no_run:
            return None
        data = {key: value for key, value in rung.sections.items()}
        data["mesh"] = {"edge_refinement": rung.edges, "half": True}
        data["run"] = {"end_time": rung.end_time, **rung.sections.get("run", {})}
        case.write_case(config.from_mapping(data), folder, force=True)
        post.post_process(folder, spin_up.run_configured(folder, progress=False))
    configured = config.load(folder / "pysilo.yaml")
    results = results_module.load(folder)
    t, mass = post.whole_silo_mass(folder, configured)
    bulk = configured.rheology.phi_max * configured.rheology.rho_s
    window = WINDOW if configured.model == "base" else DILATANCY_WINDOW
    at = np.interp(window, t, mass)
    q_window = float(at[0] - at[1]) / (window[1] - window[0]) / bulk
    return {
        "scene": rung.scene,
        "model": configured.model,
        "edge_refinement": rung.edges,
        "edge_ratio": mesh_error.edge_ratio(configured.scene, configured.mesh),
        "geometry": configured.scene.silo.geometry,
        "orifice": configured.scene.silo.orifice,
        "hopper_angle": configured.scene.silo.hopper_angle,
        "orifice_share": configured.scene.silo.orifice / configured.scene.silo.width,
        "insert_gap": mesh_error.insert_gap(configured.scene),
        "inserts": 0 if configured.scene.insert.shape == "none" else 1 + len(configured.scene.more_inserts),
        "end_time": configured.end_time,
        "Q_window": q_window,
        "Q": results.flow_rate.Q,
        "Q_uncertainty": results.flow_rate.uncertainty,
        "cells": results.cells,
        "steps": results.cost.steps,
        "wall_time": results.cost.wall_time,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    parser.add_argument("--end-time", type=float, default=30.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--root", type=Path, default=Path("runs/scene-ladders"))
    parser.add_argument("--docs", type=Path, default=record.RECORDS)
    parser.add_argument("--data", type=Path, default=record.PACKAGE_DATA)
    parser.add_argument("--no-run", action="store_true", help="only tabulate the rungs already finished")
    args = parser.parse_args()

    # the cheap rungs first, so that a partial ladder already tells something
    rungs = [
        Rung(name, edges, args.end_time, str(args.root), args.no_run, SCENES[name][0])
        for edges in EDGE_LEVELS
        for name in args.scenes
        if edges <= (SCENES[name][2] if len(SCENES[name]) > 2 else max(EDGE_LEVELS))
    ]
    done = run_all(one_rung, rungs, args.jobs, name="scene ladders", label=lambda r: f"{r.scene} edges {r.edges}")
    rows = [row for row in done if row is not None]
    table = pd.DataFrame(rows).sort_values(["scene", "edge_refinement"])
    table["role"] = table.scene.map(lambda name: SCENES[name][1])

    summaries = []
    levels = {name: group.set_index("edge_refinement").Q_window for name, group in table.groupby("scene")}
    three = {name: richardson(q[0], q[1], q[2]) for name, q in levels.items() if set(EDGE_LEVELS) <= set(q.index)}
    # the base model's orders: the median a two-level base scene is extrapolated at
    orders = [fit[1] for name, fit in three.items() if fit is not None and SCENES[name][1] != "dilatancy"]
    for name, group in table.groupby("scene", sort=False):
        q = levels[name]
        if three.get(name) is not None:
            converged, order = three[name]
            # its uncertainty: the distance to the extrapolation of the two
            # finest at the edge family's order on the reference silo
            at_common = extrapolate(q[1], q[2], mesh_error.EDGE_FAMILY_ORDER)
            uncertainty, kind = abs(converged - at_common), "three-level Richardson"
        elif set(EDGE_LEVELS) <= set(q.index):
            # three levels that do not converge monotonically: no converged
            # Q, and the scene stays out of the fit
            steps = (q[1] - q[0], q[2] - q[1])
            why = (
                "the levels are not monotone"
                if steps[0] * steps[1] <= 0
                else f"the steps between the levels grow ({steps[0] / q[0]:+.1%}, {steps[1] / q[1]:+.1%}): the family "
                "does not converge at these levels"
            )
            table.loc[group.index, "reference"] = f"not established: {why}"
            summaries.append((name, math.nan, math.nan, math.nan, f"not established: {why}"))
            continue
        elif {0, 1} <= set(q.index) and orders:
            # a scene too costly for a third level: its two extrapolated at
            # the median of the orders the three-level ladders observed
            order = float(np.median(orders))
            converged = extrapolate(q[0], q[1], order)
            spread = [extrapolate(q[0], q[1], p) for p in (min(orders), max(orders))]
            uncertainty, kind = 0.5 * abs(spread[0] - spread[1]), "two levels at the ladders' median order"
        else:
            continue
        table.loc[group.index, "reference_Q"] = converged
        table.loc[group.index, "reference_uncertainty"] = uncertainty
        table.loc[group.index, "reference"] = kind
        table.loc[group.index, "order"] = order
        table.loc[group.index, "Q_signed_error"] = (group.Q_window - converged) / converged
        summaries.append((name, converged, uncertainty, order, kind))

    args.data.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.data / "scene-ladders.csv", index=False)

    lines = [
        f"Each scene on the default mesh (128 cells across 150 d, 2 orifice levels) and with 1 and 2 edge "
        f"levels above it at max Co {EDGE_MAX_CO:g}; base model, t = {args.end_time:g} (the reference silo's runs, "
        "the mesh ladder's, to t = 40), half domains. Q over t in "
        f"[{WINDOW[0]:g}, {WINDOW[1]:g}] on every mesh (each run's own Q and its uncertainty beside it). The error "
        "is against the scene's converged Q below: three levels by Richardson; where a scene has two (a third "
        "level was not run for its cost), the two at the median of the three-level ladders' orders, with the "
        "spread over their range as its uncertainty. Role: the error model is fitted to the fit scenes and "
        "checked on the held-out one. The dilatancy scene is the reference silo with the dilatancy model after "
        f"its base-model spin-up (until the rate settles), to t = 40, Q over t in [{DILATANCY_WINDOW[0]:g}, "
        f"{DILATANCY_WINDOW[1]:g}].",
        "",
        "| scene | role | edge levels | smallest cell / W | cells | steps | wall time (s) | Q (window) | "
        "Q (run) | +- | error |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        error = "" if pd.isna(r.get("Q_signed_error")) else f"{100 * r.Q_signed_error:+.2f}%"
        lines.append(
            f"| {r.scene} | {r.role} | {r.edge_refinement} | {r.edge_ratio:.4f} | {r.cells} | {r.steps} | "
            f"{r.wall_time:.0f} | {r.Q_window:.3f} | {r.Q:.3f} | {r.Q_uncertainty:.3f} | {error} |"
        )
    lines.append("")
    for name, converged, uncertainty, order, kind in summaries:
        if math.isnan(converged):
            q = levels[name]
            lines.append(f"- {name}: Q by level {', '.join(f'{v:.3f}' for v in q)}: {kind}.")
            continue
        lines.append(f"- {name}: converged Q = {converged:.3f} +- {uncertainty:.3f}, order {order:.2f} ({kind}).")
    text = "\n".join(lines) + "\n"
    print(text)
    args.docs.mkdir(parents=True, exist_ok=True)
    (args.docs / "scene-ladders.md").write_text(
        record.header("Mesh ladders of several scenes")
        + "\n"
        + text
        + "\nThe error model fitted to these ladders: [accuracy](../accuracy.md).\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
