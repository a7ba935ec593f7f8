"""Insert design by sequential optimisation: the insert (shape, width,
height) with the least static material at a kept flow rate, or the Pareto
front of flow rate against static material.

optuna proposes the designs (its TPE sampler, which handles one objective
with a constraint and two objectives alike); its state is a journal file in
the optimisation's folder, so a killed optimisation resumes: a trial that
was running is continued in its own case folder, never run again under a
new number. Every trial is an ordinary case (`trials/<number>/`, with its
results.json or failed.json); a design the geometry checks refuse is pruned
before anything is meshed. The same silo without an insert is run once
(`reference/`): its Q is what "kept" means, and its pictures stand beside
the best designs in the report.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from . import config as config_module
from . import converged as converged_module
from . import study as study_module
from .config import ConfigError, parse_file
from .execution import Cases
from .progress import CaseProgress
from .study import CaseSpec

#: the columns a goal may minimise: the static fractions of results.json
STATIC_COLUMNS = ("static_fraction", "static_above_insert", "static_rest")
FILE_KEYS = ("name", "base", "space", "goal", "trials", "seed", "startup_trials", "converged")
JOURNAL = "journal.log"
REFERENCE = "reference"


@dataclass(frozen=True)
class Dimension:
    """One key of the design space: a float range [low, high], or choices."""

    key: str
    low: float | None = None
    high: float | None = None
    choices: tuple[Any, ...] | None = None


@dataclass(frozen=True)
class Goal:
    """`pareto`: Q up and `minimise` down. Otherwise `minimise` down, among
    the designs with Q >= min_flow_ratio times the no-insert silo's Q."""

    minimise: str = "static_fraction"
    min_flow_ratio: float | None = 0.95
    pareto: bool = False


@dataclass
class Optimisation:
    name: str
    base: dict[str, Any]
    space: list[Dimension]
    goal: Goal = field(default_factory=Goal)
    trials: int = 12
    seed: int = 0
    startup_trials: int | None = None
    converged: bool = False
    """Every design's converged Q (its edge family's next mesh), which the goal then compares."""

    @property
    def startup(self) -> int:
        """Random designs before the sampler models the others: a third of
        the budget, at least 3 (optuna's own default, 10, would leave a small
        budget random)."""
        return self.startup_trials if self.startup_trials is not None else max(3, self.trials // 3)

    def case(self, parameters: Mapping[str, Any], number: int) -> CaseSpec:
        """The trial's case; ConfigError if the design is refused."""
        data = copy.deepcopy(self.base)
        for key, value in parameters.items():
            config_module.set_dotted(data, key, value, "space key")
        self._check(config_module.from_mapping(data))
        return CaseSpec(trial_id(number), dict(parameters), data, self.converged)

    def reference(self) -> CaseSpec:
        data = copy.deepcopy(self.base)
        data["insert"] = {"shape": "none"}
        self._check(config_module.from_mapping(data))
        return CaseSpec(REFERENCE, {"insert.shape": "none"}, data, self.converged)

    def _check(self, config: config_module.RunConfig) -> None:
        if self.converged:
            converged_module.check(config)


def trial_id(number: int) -> str:
    """A trial's case folder name under trials/."""
    return f"{number:04d}"


def load_optimisation(path: str | Path) -> Optimisation:
    """An optimisation file (docs/optimiser.md); every error names the key."""
    path = Path(path)
    data = parse_file(path, "optimisation file")
    unknown = set(data) - set(FILE_KEYS)
    if unknown:
        raise ConfigError(
            f"optimisation file {path}: unknown key(s) {', '.join(sorted(unknown))}; allowed: {', '.join(FILE_KEYS)}"
        )
    space = _space(data.get("space"))
    goal = _goal(data.get("goal", {}))
    trials = data.get("trials", 12)
    if not isinstance(trials, int) or isinstance(trials, bool) or trials < 1:
        raise ConfigError(f"trials = {trials!r} must be a positive integer")
    seed = data.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise ConfigError(f"seed = {seed!r} must be an integer")
    startup = data.get("startup_trials")
    if startup is not None and (not isinstance(startup, int) or isinstance(startup, bool) or startup < 1):
        raise ConfigError(f"startup_trials = {startup!r} must be a positive integer")
    base = data.get("base", {})
    if not isinstance(base, dict):
        raise ConfigError(f"base = {base!r} must be a mapping of configuration sections")
    converged = data.get("converged", False)
    if not isinstance(converged, bool):
        raise ConfigError(f"converged = {converged!r} must be true or false")
    optimisation = Optimisation(data.get("name", path.stem), base, space, goal, trials, seed, startup, converged)
    optimisation.reference()  # the silo, mesh and run keys are valid before anything runs
    return optimisation


def _space(raw: Any) -> list[Dimension]:
    if not isinstance(raw, dict) or not raw:
        raise ConfigError(f"space = {raw!r} must map dotted keys to [low, high] or {{choices: [...]}}")
    dimensions = []
    for key, value in raw.items():
        if not isinstance(key, str) or key.count(".") != 1:
            raise ConfigError(f"space key {key!r} must be section.name, e.g. insert.width")
        if isinstance(value, dict) and set(value) == {"choices"}:
            choices = value["choices"]
            if not isinstance(choices, list) or not choices:
                raise ConfigError(f"space.{key}.choices = {choices!r} must be a non-empty list")
            dimensions.append(Dimension(key, choices=tuple(choices)))
            continue
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            or not value[0] < value[1]
        ):
            raise ConfigError(f"space.{key} = {value!r} must be [low, high] with low < high, or {{choices: [...]}}")
        dimensions.append(Dimension(key, low=float(value[0]), high=float(value[1])))
    return dimensions


def _goal(raw: Any) -> Goal:
    if raw == "pareto":
        return Goal(pareto=True)
    if not isinstance(raw, dict):
        raise ConfigError(f"goal = {raw!r} must be pareto or {{minimise: ..., min_flow_ratio: ...}}")
    unknown = set(raw) - {"minimise", "min_flow_ratio", "pareto"}
    if unknown:
        raise ConfigError(
            f"goal: unknown key(s) {', '.join(sorted(unknown))}; allowed: minimise, min_flow_ratio, pareto"
        )
    minimise = raw.get("minimise", "static_fraction")
    if minimise not in STATIC_COLUMNS:
        raise ConfigError(f"goal.minimise = {minimise!r} is unknown; allowed: {', '.join(STATIC_COLUMNS)}")
    pareto = raw.get("pareto", False)
    if not isinstance(pareto, bool):
        raise ConfigError(f"goal.pareto = {pareto!r} must be true or false")
    ratio = raw.get("min_flow_ratio", None if pareto else 0.95)
    if ratio is not None and (not isinstance(ratio, (int, float)) or isinstance(ratio, bool) or not 0 < ratio <= 2):
        raise ConfigError(f"goal.min_flow_ratio = {ratio!r} must be a number in (0, 2] (Q over the no-insert Q)")
    return Goal(minimise=minimise, min_flow_ratio=None if ratio is None else float(ratio), pareto=pareto)


#: run(spec, folder, ranks) -> the study row of that case (study.run_one)
Runner = Callable[[CaseSpec, Path, int], dict[str, Any]]


def run_optimisation(
    optimisation: Optimisation,
    directory: Path,
    jobs: int = 1,
    ranks: int = 1,
    scheduler: str | Any | None = None,
    runner: Runner = study_module.run_one,
    progress: bool = True,
) -> pd.DataFrame:
    """Run (or resume) the optimisation in `directory` until `trials` designs
    have run (pruned designs do not count); returns and writes its table.
    `jobs` cases run at once (the reference among them), or each is a task
    on the Dask `scheduler`. `progress`: a bar over the designs on stderr
    and a line as each ends."""
    import optuna

    directory = Path(directory)
    (directory / "trials").mkdir(parents=True, exist_ok=True)
    _save_file(optimisation, directory)
    study = _optuna_study(optimisation, directory)
    distributions = _distributions(optimisation.space)
    cases = Cases(jobs, scheduler, ranks)
    bar = CaseProgress(
        optimisation.trials + 1,
        len(_trials(study, "COMPLETE", "FAIL")),
        enabled=progress,
        name=f"optimise {optimisation.name}",
    )
    try:
        reference_row: dict[str, Any] | None = None
        reference_future = cases.submit(runner, optimisation.reference(), (directory / REFERENCE).resolve(), ranks)
        running: dict[Any, optuna.trial.Trial] = {}
        finished: list[tuple[optuna.trial.Trial, dict[str, Any]]] = []  # waiting for the reference's Q
        # trials a killed run left running continue in their own folders
        # (optuna has no public way back from a stored trial to a live one)
        leftover = [optuna.trial.Trial(study, t._trial_id) for t in _trials(study, "RUNNING")]
        asked, refused = 0, ""
        while True:
            ran = len(_trials(study, "COMPLETE", "FAIL")) + len(finished)
            slots = cases.jobs - len(running) - (reference_future is not None)
            while slots > 0 and (leftover or ran + len(running) < optimisation.trials):
                if leftover:
                    trial = leftover.pop(0)
                    spec = optimisation.case(trial.params, trial.number)
                else:
                    asked += 1
                    if asked > 20 * optimisation.trials:
                        raise ConfigError(
                            f"space: {asked} designs asked for and too few valid (the last refused: "
                            f"{refused}); narrow its ranges or fix base"
                        )
                    trial = study.ask(distributions)
                    try:
                        spec = optimisation.case(trial.params, trial.number)
                    except ConfigError as exc:
                        # refused by the geometry checks: nothing is meshed, and
                        # the sampler learns the region is infeasible
                        refused = str(exc)
                        trial.set_user_attr("reason", refused)
                        trial.set_constraint("geometry", 1.0)
                        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
                        continue
                running[cases.submit(runner, spec, (directory / "trials" / spec.id).resolve(), ranks)] = trial
                slots -= 1
            bar.set_running(len(running) + (reference_future is not None))
            pending = list(running) + ([reference_future] if reference_future is not None else [])
            if not pending:
                break
            for future in cases.first_finished(pending):
                if future is reference_future:
                    reference_row, reference_future = future.result(), None
                    bar.finished(REFERENCE, reference_row)
                    if reference_row.get("status") != "completed":
                        raise RuntimeError(
                            f"the no-insert reference {directory / REFERENCE} failed: {reference_row.get('reason')}"
                        )
                else:
                    trial, row = running.pop(future), future.result()
                    finished.append((trial, row))
                    bar.finished(f"trial {trial.number}", row)
            if reference_row is not None:
                for trial, row in finished:
                    _tell(study, trial, row, reference_row, optimisation.goal, optimisation.converged)
                finished = []
    finally:
        bar.bar.close()
        cases.close()
    return write_table(optimisation, directory)


def _optuna_study(optimisation: Optimisation, directory: Path):
    """The optimisation's optuna study, from its journal."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    goal = optimisation.goal
    study = optuna.create_study(
        study_name=optimisation.name,
        storage=JournalStorage(JournalFileBackend(str(directory / JOURNAL))),
        load_if_exists=True,
        directions=["maximize", "minimize"] if goal.pareto else ["minimize"],
    )
    # A resumed optimisation's sampler starts from a seed of its own: seeded
    # as the first run was, it would draw the first run's random designs again.
    study.sampler = make_sampler(optimisation.seed + len(study.get_trials(deepcopy=False)), optimisation.startup)
    return study


#: The samplers benchmarks/sampler_landscape.py compares at equal budgets on
#: the measured landscape of the diamond (docs/validation/optimiser-samplers.md)
SAMPLERS = ("tpe", "random", "sobol")
#: The optimiser's: the one that reached the grid's best with the fewest designs there
SAMPLER = "tpe"


def make_sampler(seed: int, startup: int, kind: str = SAMPLER):
    """An optuna sampler of `kind` (SAMPLERS); TPE draws `startup` random
    designs before it models the others."""
    import optuna

    if kind == "tpe":
        # constant_liar: designs asked for while others run keep away from them
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup, constant_liar=True)
    if kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if kind == "sobol":
        return optuna.samplers.QMCSampler(qmc_type="sobol", scramble=True, seed=seed)
    raise ValueError(f"sampler {kind!r} is unknown; allowed: {', '.join(SAMPLERS)}")


def _distributions(space: list[Dimension]) -> dict[str, Any]:
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    return {
        d.key: CategoricalDistribution(d.choices) if d.choices is not None else FloatDistribution(d.low, d.high)
        for d in space
    }


def _tell(study, trial, row: dict[str, Any], reference: dict[str, Any], goal: Goal, converged: bool = False) -> None:
    import optuna

    q = "Q_converged" if converged else "Q"
    values = [row.get(q, math.nan), row.get(goal.minimise, math.nan)]
    if row.get("status") != "completed" or not all(math.isfinite(v) for v in values):
        # the case's failed.json holds the reason
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return
    if goal.min_flow_ratio is not None:
        # <= 0 where the design keeps the flow rate
        trial.set_constraint("flow", goal.min_flow_ratio - row[q] / reference[q])
    study.tell(trial, values if goal.pareto else values[1:])


def _trials(study, *states: str) -> list:
    import optuna

    wanted = tuple(getattr(optuna.trial.TrialState, s) for s in states)
    return study.get_trials(deepcopy=False, states=wanted)


def _save_file(optimisation: Optimisation, directory: Path) -> None:
    """The optimisation's own file in its folder, which marks it as one (the
    report's and a resume's cue); a resume with another file is refused."""
    space = {
        d.key: {"choices": list(d.choices)} if d.choices is not None else [d.low, d.high] for d in optimisation.space
    }
    goal = optimisation.goal
    new = {
        "name": optimisation.name,
        "base": optimisation.base,
        "space": space,
        "goal": {"minimise": goal.minimise, "min_flow_ratio": goal.min_flow_ratio, "pareto": goal.pareto},
        "trials": optimisation.trials,
        "seed": optimisation.seed,
        "startup_trials": optimisation.startup,
        "converged": optimisation.converged,
    }
    saved = directory / "optimisation.yaml"
    if saved.is_file():
        old = yaml.safe_load(saved.read_text())
        # a file saved before the converged key existed asked for none
        changed = sorted(k for k in new if k != "trials" and old.get(k, False if k == "converged" else None) != new[k])
        if changed:
            raise ConfigError(
                f"{directory} holds an optimisation with other {', '.join(changed)}: "
                "resume it with its own file (only trials may grow), or use another --dir"
            )
    saved.write_text(yaml.safe_dump(new, sort_keys=False))


def is_optimisation(directory: Path) -> bool:
    return (Path(directory) / "optimisation.yaml").is_file()


def collect(optimisation: Optimisation, directory: Path) -> pd.DataFrame:
    """One row per trial, the reference first: its parameters, state (optuna's),
    the study row of its case, Q over the reference's and feasibility."""
    import optuna

    directory = Path(directory)
    study = _optuna_study(optimisation, directory)
    reference = study_module.outcome_row(optimisation.reference(), directory / REFERENCE)
    rows = [{**reference, "trial": -1, "state": "REFERENCE"}]
    for trial in study.get_trials(deepcopy=False):
        row: dict[str, Any] = {"trial": trial.number, "state": trial.state.name, **trial.params}
        if trial.state == optuna.trial.TrialState.PRUNED:
            row.update(case=trial_id(trial.number), status="pruned", reason=trial.user_attrs.get("reason"))
        else:
            spec = CaseSpec(trial_id(trial.number), dict(trial.params), {})
            row.update(study_module.outcome_row(spec, directory / "trials" / spec.id))
        rows.append(row)
    table = pd.DataFrame(rows)
    q_reference = reference.get("Q", math.nan)
    if "Q" in table.columns:
        table["Q_ratio"] = table.Q / q_reference
        ratio = optimisation.goal.min_flow_ratio
        table["feasible"] = (table.status == "completed") & (True if ratio is None else table.Q_ratio >= ratio)
    return table


def write_table(optimisation: Optimisation, directory: Path) -> pd.DataFrame:
    table = collect(optimisation, directory)
    table.to_csv(Path(directory) / "table.csv", index=False)
    table.to_parquet(Path(directory) / "table.parquet", index=False)
    return table


def best(table: pd.DataFrame, goal: Goal, count: int = 3) -> pd.DataFrame:
    """The best designs: the `count` feasible trials of least `goal.minimise`,
    or, for `pareto`, the trials on the front (none beats them in both Q and
    `goal.minimise`), by Q."""
    if "feasible" not in table.columns:
        return table.iloc[0:0]
    trials = table[(table.trial >= 0) & table.feasible.astype(bool)]
    if trials.empty:
        return trials
    if not goal.pareto:
        return trials.sort_values(goal.minimise).head(count)
    q = trials.Q.to_numpy(float)
    s = trials[goal.minimise].to_numpy(float)
    dominated = np.array([np.any((q >= q[i]) & (s <= s[i]) & ((q > q[i]) | (s < s[i]))) for i in range(len(q))])
    return trials[~dominated].sort_values("Q", ascending=False)


def importances(optimisation: Optimisation, directory: Path) -> dict[str, float]:
    """Each parameter's importance for the minimised static fraction (the
    second objective of a Pareto search), from the completed trials (optuna's
    PED-ANOVA); empty with fewer than two parameters or four trials."""
    import optuna
    from optuna.importance import PedAnovaImportanceEvaluator

    study = _optuna_study(optimisation, Path(directory))
    complete = _trials(study, "COMPLETE")
    if len(optimisation.space) < 2 or len(complete) < 4:
        return {}
    target = (lambda t: t.values[1]) if optimisation.goal.pareto else None
    return dict(optuna.importance.get_param_importances(study, evaluator=PedAnovaImportanceEvaluator(), target=target))
