"""Parameter studies: a grid of cases over any configuration key, run
concurrently, resumable, with failures recorded and the rest carried on.

Each case lives in `<study>/cases/<id>/`; its outcome is its own
`results.json` (or `failed.json`), and the study's table is rebuilt from
those files, so a killed sweep loses nothing and a resumed one duplicates
nothing: finished cases are skipped, interrupted ones continue from their
latest time.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import re
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from . import config as config_module
from . import converged as converged_module
from . import pipeline, run
from . import results as results_module
from . import spin_up as spin_up_module
from .execution import Cases
from .geometry import BUILT_IN_SHAPES
from .mesh_error import estimate as estimate_mesh_error
from .mesh_error import known_dt_error, measured_scene
from .numerics import DILATANT_MODELS, MODELS, NONLOCAL_MODELS, silo_numerics
from .progress import CaseProgress
from .results import Results
from .rheology import MuIParameters

#: The base-model time before an extension takes over: from rest the capped
#: nonlocal model creeps, from a flowing state it flows (docs/extensions.md)
SPIN_UP = 15.0


def preset(name: str) -> dict[str, Any]:
    """A study's preset grid (docs/model.md). The extensions start after a
    base-model spin-up."""
    presets: dict[str, dict[str, Any]] = {
        "shapes": {"base": {}, "grid": {"insert.shape": list(BUILT_IN_SHAPES)}},
        # the extensions start from the base model's flow (run.spin_up)
        "extensions": {
            "base": {"run": {"spin_up": SPIN_UP}},
            "grid": {"insert.shape": list(BUILT_IN_SHAPES), "run.model": list(MODELS)},
        },
        "sizes": {
            "base": {"insert": {"shape": "diamond", "top": None}, "run": {"spin_up": SPIN_UP}},
            "grid": {
                "insert.width": [4.6875, 9.375, 18.75, 28.125, 37.5],
                "insert.gap": [2.34375, 9.375, 18.75, 28.125, 37.5],
                "run.model": ["base", "nonlocal"],
            },
        },
    }
    return presets[name]


PRESET_NAMES = ("shapes", "extensions", "sizes")


@dataclass(frozen=True)
class CaseSpec:
    id: str
    parameters: dict[str, Any]
    config: dict[str, Any]
    converged: bool = False
    """Also run the edge family's next mesh and extrapolate (converged.run_converged)."""


def case_finished(spec: CaseSpec, folder: Path) -> bool:
    """Whether the case has its results (and its converged Q, if asked)."""
    return results_module.has_results(folder) and (not spec.converged or converged_module.is_done(folder))


@dataclass
class Study:
    """`base` configuration, varied over the product of `grid`'s lists, or
    over the explicit list `cases` of {dotted key: value} (one of the two)."""

    name: str
    base: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    explicit: list[dict[str, Any]] | None = None
    converged: bool = False
    """Every case's converged Q too (its edge family's next mesh)."""

    def parameter_sets(self) -> list[dict[str, Any]]:
        if self.explicit is not None:
            return [dict(c) for c in self.explicit]
        keys = list(self.grid)
        return [dict(zip(keys, values)) for values in itertools.product(*(self.grid[k] for k in keys))]

    def cases(self) -> list[CaseSpec]:
        specs = []
        for parameters in self.parameter_sets():
            data = copy.deepcopy(self.base)
            for key, value in parameters.items():
                config_module.set_dotted(data, key, value, "grid key")
            configured = config_module.from_mapping(data)  # every case is valid before any runs
            if self.converged:
                converged_module.check(configured)
            specs.append(CaseSpec(_case_id(parameters), parameters, data, self.converged))
        ids = [s.id for s in specs]
        if len(set(ids)) != len(ids):
            raise config_module.ConfigError(f"study {self.name}: two cases share an id")
        return specs


def load_study(name_or_path: str, overrides: Mapping[str, Any] | None = None) -> Study:
    """A preset by name, or a study file: {name, base: {...}, grid: {key: [values]}}."""
    if name_or_path in PRESET_NAMES:
        grid = preset(name_or_path)
        study = Study(name_or_path, grid["base"], grid["grid"])
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise config_module.ConfigError(
                f"study {name_or_path!r} is neither a preset ({', '.join(PRESET_NAMES)}) nor a file"
            )
        data = config_module.parse_file(path, "study file")
        unknown = set(data) - {"name", "base", "grid", "cases", "converged"}
        if unknown:
            raise config_module.ConfigError(
                f"study file {path}: unknown key(s) {', '.join(sorted(unknown))}; allowed: name, base, grid, cases, "
                "converged"
            )
        if not isinstance(data.get("converged", False), bool):
            raise config_module.ConfigError(
                f"study file {path}: converged = {data['converged']!r} must be true or false"
            )
        if ("grid" in data) == ("cases" in data):
            raise config_module.ConfigError(f"study file {path}: give either grid or cases")
        grid = data.get("grid", {})
        for key, values in grid.items():
            if not isinstance(values, list) or not values:
                raise config_module.ConfigError(f"study file {path}: grid.{key} = {values!r} must be a non-empty list")
        explicit = data.get("cases")
        if explicit is not None and (not isinstance(explicit, list) or not explicit):
            raise config_module.ConfigError(f"study file {path}: cases must be a non-empty list")
        study = Study(data.get("name", path.stem), data.get("base", {}), grid, explicit, data.get("converged", False))
    for key, value in (overrides or {}).items():
        config_module.set_dotted(study.base, key, value, "--set")
    return study


#: The result columns of a study's table, in the order the CLI and the
#: report show them (a column a table lacks is left out)
RESULT_COLUMNS = (
    "status",
    "Q",
    "Q_uncertainty",
    "static_fraction",
    "static_above_insert",
    "static_rest",
    "wall_time",
    "steps",
    "shared_spin_up_wall_time",
    "shared_spin_up_steps",
    "cells",
    "cells_across",
    "Q_mesh_error",
    "Q_converged",
    "Q_converged_uncertainty",
    "Q_dt_error",
    "mesh_error_note",
    "reason",
)


def shown_columns(table: pd.DataFrame, first: tuple[str, ...] = ("case",), leave_out: tuple[str, ...] = ()) -> list:
    """`first`, then RESULT_COLUMNS less `leave_out`, as far as `table` has them."""
    wanted = [*first, *(c for c in RESULT_COLUMNS if c not in leave_out)]
    return [c for c in wanted if c in table.columns]


@dataclass(frozen=True)
class SpinUp:
    """A spin-up that several cases of a study continue: run once, in
    `folder`; `reason` says why it failed (None: it ran)."""

    folder: str
    reason: str | None = None


def spin_up_key(config: config_module.RunConfig) -> str | None:
    """The same text for every configuration with the same spin-up
    (RunConfig.spin_up_config: the base model to run.spin_up, whatever the
    extension); None for a run without a fixed spin-up."""
    if config.spin_up_time <= 0:  # base, "auto", or none
        return None
    spin_up = config.spin_up_config()
    mapping = spin_up.to_mapping()
    mapping["rheology"] = _used_parameters(spin_up.rheology, "base")
    mapping["run"].pop("stop_tolerance")  # a spin-up runs to its end
    return json.dumps(mapping, sort_keys=True)


def shared_spin_ups(specs: list[CaseSpec], directory: Path) -> dict[Path, list[int]]:
    """The spin-ups that two or more of `specs` share: for each, its folder
    under `directory`/spin-ups and the indices of the cases that continue it."""
    groups: dict[str, list[int]] = {}
    for index, spec in enumerate(specs):
        key = spin_up_key(config_module.from_mapping(spec.config))
        if key is not None:
            groups.setdefault(key, []).append(index)
    spin_ups = Path(directory).resolve() / "spin-ups"
    return {
        spin_ups / hashlib.sha1(key.encode()).hexdigest()[:10]: members
        for key, members in groups.items()
        if len(members) > 1
    }


def run_shared_spin_up(spec: CaseSpec, folder: Path) -> SpinUp:
    """Run (or resume, or find done) the spin-up of `spec`'s configuration in
    `folder`; a failure is recorded in the SpinUp, for its cases to report."""
    try:
        spin_up_module.run_spin_up(config_module.from_mapping(spec.config), folder, progress=False)
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        return SpinUp(str(folder), f"{type(exc).__name__}: {exc}")
    return SpinUp(str(folder))


def run_one(spec: CaseSpec, folder: Path, ranks: int = 1, spin_up: SpinUp | None = None) -> dict[str, Any]:
    """Run (or resume) one case of a study, continuing `spin_up` if given;
    its outcome is written beside it."""
    folder = Path(folder)
    if case_finished(spec, folder):
        return case_row(spec, results_module.load(folder), folder)
    failed = folder / "failed.json"
    failed.unlink(missing_ok=True)
    try:
        if spec.converged:
            converged_module.run_converged(config_module.from_mapping(spec.config), folder, ranks=ranks, progress=False)
            return case_row(spec, results_module.load(folder), folder)
        resume = run.can_resume(folder)
        if not resume and spin_up is not None and spin_up.reason is not None:
            raise RuntimeError(f"its shared spin-up {spin_up.folder} failed: {spin_up.reason}")
        silo = pipeline.run_silo(
            None if resume else config_module.from_mapping(spec.config),
            folder,
            ranks=ranks,
            resume=resume,
            force=not resume,
            progress=False,
            spin_up_from=None if resume or spin_up is None else Path(spin_up.folder),
        )
        if silo.interrupted:
            raise KeyboardInterrupt
        return case_row(spec, silo.results)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # recorded, and the sweep carries on
        reason = f"{type(exc).__name__}: {exc}"
        folder.mkdir(parents=True, exist_ok=True)
        failed.write_text(json.dumps({"reason": reason, "traceback": traceback.format_exc()}, indent=2))
        return {"case": spec.id, **spec.parameters, "status": "failed", "reason": reason}


def run_study(
    study: Study,
    directory: Path,
    jobs: int | None = None,
    ranks: int = 1,
    scheduler: str | Any | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Run every case of `study` under `directory`; returns and writes the table.
    `progress`: a bar over the cases on stderr and a line as each ends.

    Locally, `jobs` cases run at once (default: the cores over the ranks per
    case). With `scheduler` (a Dask scheduler address, or a
    dask.distributed Client or cluster) every case is a task on that
    cluster instead; `directory` must then be on a file system the workers
    share.
    """
    directory = Path(directory)
    specs = study.cases()
    (directory / "cases").mkdir(parents=True, exist_ok=True)
    (directory / "study.yaml").write_text(
        yaml.safe_dump(
            {"name": study.name, "base": study.base}
            | ({"cases": study.explicit} if study.explicit is not None else {"grid": study.grid}),
            sort_keys=False,
        )
    )
    folders = [(directory / "cases" / s.id).resolve() for s in specs]
    # the extensions of one scene share its base-model spin-up, run once;
    # a spin-up whose cases all have results is not run again
    spin_ups = {
        folder: members
        for folder, members in shared_spin_ups(specs, directory).items()
        if not all(case_finished(specs[i], folders[i]) for i in members)
    }
    done = sum(case_finished(spec, f) for spec, f in zip(specs, folders))
    with (
        Cases(jobs, scheduler, ranks) as cases,
        CaseProgress(len(specs), done, enabled=progress, name=f"study {study.name}") as bar,
    ):
        _run_cases(cases, specs, folders, ranks, spin_ups, bar)
    return write_table(study, directory)


def _run_cases(
    cases: Cases,
    specs: list[CaseSpec],
    folders: list[Path],
    ranks: int,
    spin_ups: Mapping[Path, list[int]],
    bar: CaseProgress,
) -> None:
    """The shared spin-ups first, each one's cases as soon as it is done,
    and the other cases at once."""
    waiting = {i for members in spin_ups.values() for i in members}
    todo = [i for i, f in enumerate(folders) if not case_finished(specs[i], f)]
    ups = {cases.submit(run_shared_spin_up, specs[m[0]], f): m for f, m in spin_ups.items()}
    running = {cases.submit(run_one, specs[i], folders[i], ranks): i for i in todo if i not in waiting}
    while ups or running:
        bar.set_running(min(cases.jobs, len(ups) + len(running)))
        for future in cases.first_finished([*ups, *running]):
            if future in ups:
                spin_up = future.result()
                for i in ups.pop(future):
                    running[cases.submit(run_one, specs[i], folders[i], ranks, spin_up)] = i
            else:
                i = running.pop(future)
                bar.finished(specs[i].id, future.result())
    bar.set_running(0)


def collect(study: Study, directory: Path) -> pd.DataFrame:
    """The study's table, one row per case, from the cases' own result files."""
    return pd.DataFrame([outcome_row(spec, Path(directory) / "cases" / spec.id) for spec in study.cases()])


def outcome_row(spec: CaseSpec, folder: Path) -> dict[str, Any]:
    """The table row of a case from its folder: completed, failed (with the
    reason) or pending."""
    if case_finished(spec, folder):
        return case_row(spec, results_module.load(folder), folder)
    if (folder / "failed.json").is_file():
        reason = json.loads((folder / "failed.json").read_text())["reason"]
        return {"case": spec.id, **spec.parameters, "status": "failed", "reason": reason}
    return {"case": spec.id, **spec.parameters, "status": "pending"}


def write_table(study: Study, directory: Path) -> pd.DataFrame:
    table = collect(study, directory)
    table.to_csv(Path(directory) / "table.csv", index=False)
    table.to_parquet(Path(directory) / "table.parquet", index=False)
    return table


def case_row(spec: CaseSpec, results: Results, folder: Path | None = None) -> dict[str, Any]:
    """A case's table row; with its converged Q where it ran one (in `folder`)."""
    row = _results_row(spec, results)
    if folder is not None and converged_module.is_done(folder):
        row.update(_converged_columns(converged_module.load(folder)))
    return row


def _converged_columns(result: converged_module.ConvergedQ) -> dict[str, Any]:
    """The measured converged Q in place of the error model's estimate."""
    first = result.runs[0]
    return {
        "Q_mesh_error": result.first_mesh_error,
        "Q_mesh_error_uncertainty": result.uncertainty * first.Q / result.Q**2,
        "Q_converged": result.Q,
        "Q_converged_uncertainty": result.uncertainty,
        "mesh_error_note": f"converged on {len(result.runs)} meshes ({result.method}); cost "
        f"{result.cost_ratio:.1f} times the case's own run",
        "converged_wall_time": result.wall_time,
    }


def _results_row(spec: CaseSpec, results: Results) -> dict[str, Any]:
    q, s, cost, config = results.flow_rate, results.static_fraction, results.cost, results.config
    return {
        "case": spec.id,
        **spec.parameters,
        "status": "completed",
        "model": results.model,
        "Q": q.Q,
        "Q_uncertainty": q.uncertainty,
        "fit_start": q.window[0],
        "fit_end": q.window[1],
        "static_fraction": s.total,
        "static_above_insert": s.above_insert,
        **{f"static_above_insert_{k}": share for k, share in enumerate(s.above_each, start=1)},
        "static_rest": s.rest,
        "static_time": s.time,
        "wall_time": cost.wall_time if cost else None,
        "steps": cost.steps if cost else None,
        # a spin-up the case shares with others, counted once in the study
        "shared_spin_up_wall_time": cost.shared_spin_up_wall_time if cost else None,
        "shared_spin_up_steps": cost.shared_spin_up_steps if cost else None,
        "cells": results.cells,
        "cells_across": config.mesh.cells_across,
        **_mesh_error_columns(config, q.Q, q.uncertainty),
        # measured by benchmarks/timestep_study.py for the default numerics
        "Q_dt_error": _dt_error(config),
        "start": config.start,
        **(_si_columns(results) if config.material is not None else {}),
    }


def _mesh_error_columns(config: config_module.RunConfig, q: float, uncertainty: float) -> dict[str, Any]:
    """The case's estimated mesh error and the converged Q it implies, or
    (both empty) the reason it has none, in `mesh_error_note` either way."""
    error = estimate_mesh_error(config)
    return {
        "Q_mesh_error": error.signed,
        "Q_mesh_error_uncertainty": error.uncertainty,
        "Q_converged": error.corrected(q),
        "Q_converged_uncertainty": error.corrected_uncertainty(q, uncertainty),
        "mesh_error_note": error.basis if error.signed is not None else error.reason,
    }


def _si_columns(results: Results) -> dict[str, Any]:
    """A case's figures in SI, where its material gives the scale."""
    from .engineering import engineering

    e = engineering(results)
    return {
        "mass_rate_SI": e.mass_rate,
        "mass_rate_SI_uncertainty": e.mass_rate_uncertainty,
        "mass_rate_SI_unit": e.unit,
        "emptying_time_90_s": e.emptying_time["0.9"],
        "static_mass_SI": e.static_mass,
        "flow_pattern": e.flow_pattern,
    }


def _dt_error(config: config_module.RunConfig) -> float | None:
    """The time-step error measured for these settings: only for the default
    coupling and the default rheology, each model's own (the time-step
    study's `granular` variant for base, the model's name for the others)
    on its mesh, at its maximum dt and Courant limit, in the reference silo."""
    # every setting but the step's limits, which the lookup matches itself
    step = {"max_co", "max_alpha_co", "max_delta_t", "delta_t", "adjust_time_step"}
    defaults = silo_numerics(config.model)
    if any(
        getattr(config.numerics, f.name) != getattr(defaults, f.name)
        for f in dataclasses.fields(defaults)
        if f.name not in step
    ):
        return None
    if _used_parameters(config.rheology, config.model) != _used_parameters(MuIParameters(), config.model):
        return None  # measured for the default material and regularisation
    if not measured_scene(config.scene):
        return None
    return known_dt_error(
        config.mesh.cells_across,
        config.numerics.max_delta_t,
        config.model,
        config.mesh.orifice_refinement,
        max_co=config.numerics.max_co,
    )


#: The rheology parameters that only an extension reads
_DILATANCY_PARAMETERS = ("phi_min", "phi_grad", "relaxation_strain", "dilatation_bound", "unresolved_layers")
_NONLOCAL_PARAMETERS = ("A", "g_insert")


def _used_parameters(rheology: MuIParameters, model: str) -> dict[str, Any]:
    """The rheology parameters `model` reads: a base run saved with another
    default of the dilatancy's bound is still the base model's default."""
    unused = (() if model in DILATANT_MODELS else _DILATANCY_PARAMETERS) + (
        () if model in NONLOCAL_MODELS else _NONLOCAL_PARAMETERS
    )
    values = dataclasses.asdict(rheology)
    return {key: value for key, value in values.items() if key not in unused}


def _case_id(parameters: Mapping[str, Any]) -> str:
    if not parameters:
        return "base"
    text = "_".join(f"{k.split('.')[-1]}-{v}" for k, v in parameters.items())
    return re.sub(r"[^A-Za-z0-9_.-]+", "", text)
