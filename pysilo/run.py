"""Launch granularInterFoam on a case: serial or MPI, with progress, a
divergence watch, and resumable interruption.

On Ctrl-C the solver is asked to write its current time and stop (a stop
file that its `abort` function object watches, and removes when the solver
starts and ends), so the case is left consistent and `resume=True`
continues from its latest time. A time folder left incomplete by a hard
kill is removed before resuming.
"""

from __future__ import annotations

import logging
import shutil
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

from foamlib import FoamFile

from . import case as case_module
from . import config as config_module
from . import foam
from .execution import available_cores
from .fields import complete_field_times, times
from .numerics import STOP_FILE
from .progress import RunProgress
from .results import RunRecord
from .watches import DivergenceLimits, HangGuard, diagnose, fatal_reason, kill_group, limits_for

logger = logging.getLogger(__name__)


class RunError(RuntimeError):
    """The solver failed or diverged; the message names the case and the last good time."""

    def __init__(self, message: str, case: Path, last_good_time: str | None):
        super().__init__(message)
        self.case = case
        self.last_good_time = last_good_time

    def __reduce__(self):
        # whole across processes: a pool's worker hands its failure back
        # pickled, and a default unpickling without case and time would
        # break the pool instead
        return (type(self), (str(self), self.case, self.last_good_time))


def has_run(case: Path) -> bool:
    """The solver has written a time after 0 in `case`."""
    return any(float(t) > 0 for t in times(case))


def can_resume(case: Path) -> bool:
    """`case` is a pysilo case the solver has run in: a run can continue it."""
    return (Path(case) / case_module.CONFIG_NAME).is_file() and has_run(case)


def prepare_resume(case: Path) -> str:
    """Remove time folders left incomplete; return the time the run continues from."""
    case = Path(case)
    for t in times(case):
        if t != "0" and t not in complete_field_times(case):
            shutil.rmtree(case / t)
    good = complete_field_times(case)
    if not good:
        raise RunError(f"{case} has no complete time folder to resume from", case, None)
    return good[-1]


def run_case(
    case: Path,
    ranks: int = 1,
    resume: bool = False,
    progress: bool = True,
    limits: DivergenceLimits | None = None,
    stop_after: float | None = None,
    solver: str = "granularInterFoam",
    stop_when: Callable[[float], bool] | None = None,
) -> RunRecord:
    """Run `solver` in `case` to its endTime; `stop_after` (wall seconds)
    interrupts it as Ctrl-C would (a time-boxed run); `limits` are the
    divergence watch's (default: limits_for(case)).

    `stop_when(t)` is asked at every time step; when it answers True the
    solver writes its current time and stops, and the run counts as
    'converged' (watches.ConvergenceWatch stops once Q has converged). A
    KeyboardInterrupt raised by it interrupts the run as Ctrl-C would (the
    tests' interruption at a simulated time)."""
    case = Path(case)
    if not isinstance(ranks, int) or ranks < 1:
        raise ValueError(f"ranks = {ranks!r} must be a whole number >= 1")
    if has_run(case) and not resume:
        raise FileExistsError(
            f"case {case} already holds results (times {', '.join(times(case)[1:])}); "
            "pass resume=True (--resume) to continue or force (--force) to start again"
        )
    if resume and ranks > 1:
        _reconstruct_written(case)
    start_name = prepare_resume(case) if resume else "0"
    start = float(start_name)
    if resume:
        case_module.keep_time_name(case, start_name)
        case_module.align_writes(case, start)
    end = _end_time(case)
    limits = limits or limits_for(case)
    env = {**foam.environment().variables(), "PWD": str(case.resolve())}
    if ranks > 1:
        _decompose(case, ranks, resume)
        command = ["mpirun", "-np", str(ranks), solver, "-parallel"]
    else:
        command = [solver]

    log_path = case / "log.solver"
    mode = "a" if resume and log_path.exists() else "w"
    logger.info("%s: %s from t = %g to %g", case, " ".join(command), start, end)
    started = time.perf_counter()
    steps, reached, status, failure = 0, start, "completed", None
    fatal: list[str] = []
    with open(log_path, mode) as log:
        proc = subprocess.Popen(
            command,
            cwd=case,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
            start_new_session=True,
        )
        guard = HangGuard(proc, limits.hang_timeout)
        bar = RunProgress(start, end, enabled=progress)
        try:
            assert proc.stdout is not None
            for line in proc.stdout:
                log.write(line)
                guard.alive()
                if fatal:
                    # OpenFOAM prints its reason after the FOAM FATAL line and
                    # exits by itself: read to the end, do not kill it
                    fatal.append(line)
                    continue
                if line.startswith("Time = "):
                    reached = float(line.split()[2])
                    steps += 1
                    bar.update(reached)
                    if stop_when is not None and stop_when(reached):
                        status = "converged"
                        more = _write_and_stop(proc, log, case)
                        steps, reached = steps + len(more), max([reached, *more])
                        break
                if "FOAM FATAL" in line:
                    fatal.append(line)
                    guard.expect_exit()
                    continue
                failure = failure or diagnose(line, limits)
                if failure:
                    kill_group(proc, signal.SIGKILL)
                    status = "diverged"
                    break
                if stop_after is not None and time.perf_counter() - started > stop_after:
                    raise KeyboardInterrupt
        except KeyboardInterrupt:
            status = "interrupted"
            more = _write_and_stop(proc, log, case)
            steps, reached = steps + len(more), max([reached, *more])
        finally:
            if proc.poll() is None and status not in ("interrupted", "converged"):
                # an error of our own mid-run: the solver must not be left
                # blocked on a full pipe
                kill_group(proc, signal.SIGKILL)
            proc.wait()
            guard.stop()
            bar.close()
    wall = time.perf_counter() - started

    if ranks > 1:
        foam.run(["reconstructPar", "-newTimes"], case, log_name="reconstructPar")
    last_good = complete_field_times(case)[-1] if complete_field_times(case) else None
    if fatal:
        raise RunError(
            f"{case}: {solver} stopped with an OpenFOAM error at t = {reached:g}: "
            f"{fatal_reason(fatal)}; last good time {last_good}; see {log_path}",
            case,
            last_good,
        )
    if guard.hung:
        raise RunError(
            f"{case}: {solver} wrote nothing for {limits.hang_timeout:g} s at t = {reached:g} "
            f"and was stopped as hung; last good time {last_good}; see {log_path}",
            case,
            last_good,
        )
    if status == "diverged":
        raise RunError(
            f"{case}: the solver diverged at t = {reached:g} ({failure}); last good time {last_good}; see {log_path}",
            case,
            last_good,
        )
    if status in ("completed", "converged") and proc.returncode != 0:
        tail = "\n".join(log_path.read_text(errors="replace").splitlines()[-15:])
        raise RunError(
            f"{case}: {solver} failed (exit {proc.returncode}) at t = {reached:g}; last good time {last_good}:\n{tail}",
            case,
            last_good,
        )
    logger.info("%s: %s at t = %g after %d steps, %.1f s", case, status, reached, steps, wall)
    return RunRecord(
        case=str(case),
        ranks=ranks,
        start_time=start,
        end_time=end,
        reached_time=reached,
        steps=steps,
        wall_time=wall,
        status=status,
    )


#: The cells per MPI rank above which a run uses more ranks:
#: benchmarks/parallel_speedup.py measured a speed-up on 2 ranks of 1.49 at
#: the default mesh (11315 cells, the half domain; 600 steps) and 1.89 at
#: 256 across (45k cells), so 5000 cells per rank still pay
CELLS_PER_RANK = 5000


def ranks_for(cells: int, spin_up: bool = False, cores: int | None = None) -> int:
    """The MPI ranks a run of `cells` cells uses by default: one per
    CELLS_PER_RANK cells, up to the cores; one for a run with a spin-up
    (which runs serially)."""
    if spin_up:
        return 1
    return max(1, min(cores or available_cores(), cells // CELLS_PER_RANK))


def _write_and_stop(proc: subprocess.Popen, log, case: Path) -> list[float]:
    """Make the solver write its time at its next step and stop; the times
    of the steps it still made (those of its output not read yet among
    them), the last of which it wrote."""
    if STOP_FILE in (Path(case) / "system" / "controlDict").read_text():
        (Path(case) / STOP_FILE).touch()
    else:  # a case rendered before the stop file: its controlDict sets the signal
        kill_group(proc, signal.SIGUSR1)
    more = []
    try:
        for line in proc.stdout:  # let it write and stop
            log.write(line)
            if line.startswith("Time = "):
                more.append(float(line.split()[2]))
        proc.wait(timeout=120)
    except subprocess.TimeoutExpired:
        kill_group(proc, signal.SIGKILL)
    return more


def _end_time(case: Path) -> float:
    return float(FoamFile(Path(case) / "system" / "controlDict")["endTime"])


def _reconstruct_written(case: Path) -> None:
    """The times a parallel run wrote before it was killed (a batch job at
    its time limit), which only its processor folders hold, into the case,
    so that it continues from the latest; processor folders that cannot be
    reconstructed (a time half written) are dropped, and it continues from
    the latest time reconstructed before."""
    if not list(Path(case).glob("processor*")):
        return
    try:
        foam.run(["reconstructPar", "-newTimes"], case, log_name="reconstructPar")
    except foam.FoamError as exc:
        logger.warning("%s: %s; decomposing again from the latest reconstructed time", case, exc)
        for folder in Path(case).glob("processor*"):
            shutil.rmtree(folder)


def _decompose(case: Path, ranks: int, resume: bool) -> None:
    path = Path(case) / "system" / "decomposeParDict"
    path.unlink(missing_ok=True)
    saved = Path(case) / case_module.CONFIG_NAME
    config = config_module.load(saved) if saved.is_file() else None
    # one cell thick: slabs across the width; a 3d bin: boxes (Debian's
    # OpenFOAM has scotch and metis as stubs only)
    split = [ranks, 1, 1] if config is None or not config.scene.silo.is_3d else boxes(ranks, _bin_extent(config))
    with FoamFile(path) as decomposition:
        decomposition["numberOfSubdomains"] = ranks
        decomposition["method"] = "hierarchical"
        decomposition["coeffs"] = {"n": split, "order": "xyz"}
    processors = list(Path(case).glob("processor*"))
    if resume and len(processors) == ranks:
        return
    for folder in processors:
        shutil.rmtree(folder)
    args = ["decomposePar", "-force"] + (["-latestTime"] if resume else [])
    foam.run(args, case, log_name="decomposePar")


def boxes(ranks: int, extent: tuple[float, float, float]) -> list[int]:
    """How many subdomains along x, y and z: each prime factor of `ranks`,
    largest first, cuts the axis whose subdomains are then longest, so
    that the faces between ranks stay few."""
    split = [1, 1, 1]
    factors, n, p = [], ranks, 2
    while n > 1:
        while n % p == 0:
            factors.append(p)
            n //= p
        p += 1
    for factor in sorted(factors, reverse=True):
        axis = max(range(3), key=lambda k: extent[k] / split[k])
        split[axis] *= factor
    return split


def _bin_extent(config: config_module.RunConfig) -> tuple[float, float, float]:
    """A 3d bin's meshed extent: its mirror planes halve the width and the depth."""
    silo, planes = config.scene.silo, config.symmetry_planes
    return (
        silo.width * (0.5 if "x" in planes else 1.0),
        silo.height,
        silo.bin_depth * (0.5 if "z" in planes else 1.0),
    )
