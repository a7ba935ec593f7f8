"""The insert optimiser: its file's errors, designs the geometry refuses
pruned before meshing, a constrained search on a known landscape, a killed
optimisation resumed without a trial lost or repeated, and (slow) a real one
on the narrow silo."""

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from solver_cases import NARROW_SILO

from pysilo import config as config_module
from pysilo import optimise
from pysilo.config import ConfigError
from pysilo.results import FlowRate, Results, StaticFraction

AXIS = NARROW_SILO["width"] / 2
NARROW_BASE = {"silo": dict(NARROW_SILO), "insert": {"shape": "diamond", "x": AXIS}, "mesh": {"cells_across": 40}}


def landscape(width: float, gap: float) -> tuple[float, float]:
    """A made-up silo: a wide, low insert throttles the flow; one about 20
    above the base and wide clears the static zones."""
    q = 30.0 * (1.0 - 0.4 * (width / 20.0) * math.exp(-gap / 10.0))
    static = 0.03 - 0.02 * (width / 20.0) * math.exp(-(((gap - 20.0) / 12.0) ** 2))
    return q, static


def landscape_runner(spec, folder: Path, ranks: int) -> dict:
    """Writes the results a run of `landscape` would have: no OpenFOAM."""
    config = config_module.from_mapping(spec.config)
    if config.scene.has_insert:
        q, static = landscape(spec.parameters["insert.width"], spec.parameters["insert.gap"])
    else:
        q, static = 30.0, 0.03
    folder.mkdir(parents=True, exist_ok=True)
    results = Results(
        config=config,
        flow_rate=FlowRate(
            Q=q, uncertainty=0.01, window=(5.0, 20.0), first_half=q, second_half=q, fit_standard_error=0.01
        ),
        static_fraction=StaticFraction(time=20.0, total=static, above_insert=0.0, rest=static),
        cells=100,
        pictures=(),
    )
    results.save(folder)
    return {"case": spec.id, "status": "completed", "Q": q, "static_fraction": static}


def write_file(tmp_path: Path, **changes) -> Path:
    data = {
        "name": "landscape",
        "base": NARROW_BASE,
        "space": {"insert.width": [2.0, 20.0], "insert.gap": [1.0, 40.0]},
        "goal": {"minimise": "static_fraction", "min_flow_ratio": 0.95},
        "trials": 16,
        "seed": 3,
        **changes,
    }
    path = tmp_path / "opt.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"budget": 3}, "unknown key(s) budget"),
        ({"space": {"insert.width": [20.0, 2.0]}}, "space.insert.width = [20.0, 2.0] must be [low, high]"),
        ({"space": {"width": [2.0, 20.0]}}, "space key 'width' must be section.name"),
        ({"goal": {"minimise": "Q"}}, "goal.minimise = 'Q' is unknown; allowed: static_fraction"),
        ({"goal": {"min_flow_ratio": -1}}, "goal.min_flow_ratio = -1 must be a number in (0, 2]"),
        ({"trials": 0}, "trials = 0 must be a positive integer"),
        ({"base": {"silo": {"orifice": -1.0}}}, "silo.orifice"),
    ],
)
def test_bad_optimisation_files_are_named(tmp_path, changes, message):
    with pytest.raises(ConfigError) as refused:
        optimise.load_optimisation(write_file(tmp_path, **changes))
    assert message in str(refused.value)


def test_constrained_search_beats_its_random_start_and_keeps_the_flow(tmp_path):
    optimisation = optimise.load_optimisation(write_file(tmp_path))
    table = optimise.run_optimisation(optimisation, tmp_path / "opt", runner=landscape_runner)
    trials = table[table.trial >= 0]
    ran = trials[trials.status == "completed"]
    assert len(ran) == 16 and table.iloc[0].state == "REFERENCE" and table.iloc[0].Q == 30.0
    # the constrained optimum of the landscape, on a fine grid
    widths, gaps = np.meshgrid(np.linspace(2, 20, 361), np.linspace(1, 40, 781))
    q, static = np.vectorize(landscape)(widths, gaps)
    optimum = static[q >= 0.95 * 30.0].min()
    first = ran.sort_values("trial").head(optimisation.startup)
    best_start = first[first.feasible].static_fraction.min()
    best = optimise.best(table, optimisation.goal).iloc[0]
    print(f"\noptimum {optimum:.5f}, random start {best_start:.5f}, found {best.static_fraction:.5f}")
    assert best.feasible and best.Q >= 0.95 * 30.0
    assert best.static_fraction < best_start
    # and it beats a grid of as many runs
    grid = [landscape(w, g) for w in np.linspace(2, 20, 4) for g in np.linspace(1, 40, 4)]
    assert best.static_fraction < min(s for q, s in grid if q >= 0.95 * 30.0)
    # the report reads the optimisation's folder
    from pysilo.report import build_report

    page = build_report(tmp_path / "opt").read_text()
    for figure in ("trials.png", "best_so_far.png", "importance.png"):
        assert figure in page and (tmp_path / "opt" / "report" / figure).stat().st_size > 5000
    weights = optimise.importances(optimisation, tmp_path / "opt")
    assert set(weights) == {"insert.width", "insert.gap"} and sum(weights.values()) == pytest.approx(1.0)


def test_designs_the_geometry_refuses_are_pruned_before_meshing(tmp_path):
    # widths up to 60 do not fit the 46.875-wide silo
    path = write_file(tmp_path, space={"insert.width": [2.0, 60.0], "insert.gap": [1.0, 40.0]}, trials=6)
    optimisation = optimise.load_optimisation(path)
    table = optimise.run_optimisation(optimisation, tmp_path / "opt", runner=landscape_runner)
    pruned = table[table.status == "pruned"]
    assert len(pruned) >= 1 and (table.status == "completed").sum() == 6 + 1
    assert all("overlaps a side wall" in reason for reason in pruned.reason)
    assert (pruned["insert.width"] >= 2 * AXIS).all()
    for case in pruned.case:
        assert not (tmp_path / "opt" / "trials" / case).exists()
    # and a resume with another space is refused, one with more trials runs on
    with pytest.raises(ConfigError, match="other space"):
        optimise.run_optimisation(
            optimise.load_optimisation(write_file(tmp_path, space={"insert.width": [2.0, 10.0]}, trials=6)),
            tmp_path / "opt",
            runner=landscape_runner,
        )


def test_a_resumed_optimisation_draws_no_design_twice(tmp_path):
    # stopped within its random start, then resumed for more: the resumed
    # random designs must not be the first run's again
    optimisation = optimise.load_optimisation(write_file(tmp_path, trials=2, startup_trials=5))
    optimise.run_optimisation(optimisation, tmp_path / "opt", runner=landscape_runner)
    resumed = optimise.load_optimisation(write_file(tmp_path, trials=5, startup_trials=5))
    table = optimise.run_optimisation(resumed, tmp_path / "opt", runner=landscape_runner)
    designs = table[table.trial >= 0][["insert.width", "insert.gap"]].round(9)
    assert len(designs) == 5
    assert not designs.duplicated().any(), designs


def test_pareto_front_is_not_dominated():
    goal = optimise.Goal(pareto=True, min_flow_ratio=None)
    table = pd.DataFrame(
        {
            "trial": [-1, 0, 1, 2, 3],
            "feasible": [True] * 5,
            "Q": [30.0, 29.0, 25.0, 28.0, 20.0],
            "static_fraction": [0.03, 0.02, 0.01, 0.025, 0.012],
        }
    )
    front = optimise.best(table, goal)
    assert list(front.trial) == [0, 1]


SMALL_RUN = {
    "silo": dict(NARROW_SILO),
    "insert": {"shape": "diamond", "x": AXIS},
    "mesh": {"cells_across": 40},
    "run": {"end_time": 20.0},
}


def write_real(tmp_path: Path, **fields) -> Path:
    """An optimisation of the narrow silo's short runs."""
    path = tmp_path / "real.yaml"
    path.write_text(yaml.safe_dump({"name": "real", "base": SMALL_RUN, "seed": 3, **fields}))
    return path


@pytest.mark.slow
def test_killed_optimisation_resumes_without_a_trial_lost_or_repeated(tmp_path, foam_env):
    path = write_real(tmp_path, space={"insert.gap": [8.0, 30.0]}, goal="pareto", trials=2)
    directory = tmp_path / "opt"
    command = [sys.executable, "-m", "pysilo", "optimise", str(path), "--dir", str(directory), "--jobs", "1"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    first = subprocess.Popen(command, env=env, start_new_session=True)
    # kill it while the second trial runs
    deadline = time.monotonic() + 300
    second = directory / "trials" / "0001" / "log.solver"
    while not second.is_file() and time.monotonic() < deadline and first.poll() is None:
        time.sleep(0.5)
    assert second.is_file(), "the second trial never started"
    time.sleep(3)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    assert not (directory / "trials" / "0001" / "results.json").exists()
    killed_config = (directory / "trials" / "0001" / "pysilo.yaml").read_text()
    subprocess.run(command, env=env, check=True, timeout=600)
    table = pd.read_parquet(directory / "table.parquet")
    trials = table[table.trial >= 0]
    assert sorted(trials.trial) == [0, 1] and list(trials.status) == ["completed", "completed"]
    assert sorted(os.listdir(directory / "trials")) == ["0000", "0001"]
    # the killed trial was continued in its folder, with its own design
    assert (directory / "trials" / "0001" / "pysilo.yaml").read_text() == killed_config
    assert table.iloc[0].state == "REFERENCE" and table.iloc[0].status == "completed"


@pytest.mark.slow
def test_small_real_optimisation_keeps_the_flow(tmp_path, foam_env):
    path = write_real(
        tmp_path,
        space={"insert.width": [4.0, 24.0], "insert.gap": [4.0, 30.0]},
        goal={"minimise": "static_fraction", "min_flow_ratio": 0.9},
        trials=9,
        startup_trials=4,
    )
    optimisation = optimise.load_optimisation(path)
    table = optimise.run_optimisation(optimisation, tmp_path / "opt", jobs=2)
    trials = table[table.trial >= 0].sort_values("trial")
    print(trials[["trial", "status", "insert.width", "insert.gap", "Q", "Q_ratio", "static_fraction"]].to_string())
    # a failed design counts in the budget and the search carries on (two of
    # nine failed when measured: low inserts by the orifice whose step collapsed)
    assert trials.status.isin(["completed", "failed"]).sum() == 9
    ran = trials[trials.status == "completed"]
    best = optimise.best(table, optimisation.goal)
    assert len(ran) >= 5 and not best.empty
    # the best design keeps the flow it was asked to keep, against the run no-insert silo
    reference = table[table.trial < 0].iloc[0]
    assert best.iloc[0].feasible and best.iloc[0].Q >= 0.9 * reference.Q
    # whether the guided trials beat the random start is the sampler's test,
    # on the measured landscape (test_the_guided_designs_beat_their_random_start)


SEEDS, GUIDED_WINS, NEAR_BEST = 10, 7, 8


def test_the_guided_designs_beat_their_random_start_on_the_measured_landscape():
    """The optimiser's sampler on the surrogate of the measured 5 x 5 grid
    (benchmarks/sampler_landscape.py): at the default budget of 12 designs,
    4 of them random, the 8 guided ones find a better feasible design than
    the random start in most seeds, and the search ends within 10% of the
    grid's best in most. Measured over seeds 0 to 9: 8 and 10 (over 0 to 19:
    18 and 18, where the random sampler's last 8 beat its first 4 in 11)."""
    from surrogate import Landscape

    landscape = Landscape.measured()
    budget, startup = 12, max(3, 12 // 3)
    beaten, near = 0, 0
    for seed in range(SEEDS):
        values = [landscape.value(w, g) for w, g in landscape.search(optimise.SAMPLER, seed, budget, startup)]
        beaten += min(values[startup:]) < min(values[:startup])
        near += min(values) <= 1.1 * landscape.grid_best
    print(f"\nguided beat the random start in {beaten} of {SEEDS} seeds; within 10% of the grid's best in {near}")
    assert beaten >= GUIDED_WINS and near >= NEAR_BEST
