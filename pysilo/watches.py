"""What watches a run while it runs: the divergence limits and the log's
diagnosis, the hang guard, and the watches that stop a run once the base
model's rate has settled (a spin-up "auto") or once Q has converged
(run.stop_tolerance). Each watch is asked at every time step."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from foamlib import FoamFile

from . import case as case_module
from .config import AUTO, RunConfig
from .fields import binned_outflow, grain_mass_table
from .post import MIN_WINDOW_AFTER_SPIN_UP, PostError, flow_rate, grain_mass_history


def kill_group(proc: subprocess.Popen, sig: int) -> None:
    """Send `sig` to the solver's process group (mpirun and its ranks)."""
    try:
        os.killpg(proc.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


@dataclass(frozen=True)
class DivergenceLimits:
    max_courant: float = 20.0
    """Courant number beyond which the run is taken as running away."""
    min_delta_t: float = 1e-7
    """Time step below which the run is taken as collapsed."""
    hang_timeout: float = 600.0
    """Wall seconds without a line of solver output after which the run is
    stopped as hung."""


#: A step this far below the case's maxDeltaT has collapsed (at Co 0.5 it
#: means speeds of order 1e4 dx/maxDeltaT): a dilatant case ran on at 2e-7
#: (max dt 0.005) without ever reaching the absolute 1e-7
COLLAPSE_RATIO = 1e-4


def limits_for(case: Path) -> DivergenceLimits:
    """The default limits, the collapse's taken relative to the case's maxDeltaT."""
    max_delta_t = FoamFile(Path(case) / "system" / "controlDict").get("maxDeltaT")
    floor = DivergenceLimits().min_delta_t
    return DivergenceLimits(min_delta_t=max(floor, COLLAPSE_RATIO * float(max_delta_t)) if max_delta_t else floor)


_FATAL_HEADING = re.compile(r"^\s*(IO\s+)?ERROR\s*:?\s*(\(openfoam-[^)]*\))?")
_COURANT = re.compile(r"^Courant Number mean: \S+ max: (\S+)")
_DELTA_T = re.compile(r"^deltaT = (\S+)")


def diagnose(line: str, limits: DivergenceLimits) -> str | None:
    """A reason to stop, if this log line shows divergence."""
    lowered = line.lower()
    if ("nan" in lowered.split() or " nan," in lowered or "-nan" in lowered) and (
        "residual" in lowered or "courant" in lowered or "max(" in lowered
    ):
        return f"NaN in the log: {line.strip()}"
    match = _COURANT.match(line)
    if match:
        value = float(match.group(1))
        if not math.isfinite(value) or value > limits.max_courant:
            return f"runaway Courant number {value:g} (limit {limits.max_courant:g})"
    match = _DELTA_T.match(line)
    if match and float(match.group(1)) < limits.min_delta_t:
        return f"time step collapsed to {match.group(1)} (limit {limits.min_delta_t:g})"
    if "sigFpe::sigHandler" in line or "Floating point exception (core dumped)" in line:
        return "floating point exception"
    return None


def fatal_reason(lines: list[str]) -> str:
    """OpenFOAM's own words from a FOAM FATAL message: its heading's text and
    the lines up to "From function" (where in OpenFOAM's code), on one line."""
    head = _FATAL_HEADING.sub("", lines[0].split("FOAM FATAL", 1)[1]).strip()
    body = []
    for line in lines[1:]:
        text = line.strip()
        if text.startswith("From ") or text == "FOAM exiting" or text.startswith("FOAM aborting"):
            break
        if text:
            body.append(text)
    return " ".join(([head] if head else []) + body) or lines[0].strip()


class HangGuard:
    """Kills the solver's process group when it has written nothing for
    `timeout` wall seconds, or 30 s after a FOAM FATAL message without exiting
    (an MPI rank can wait for the others for ever)."""

    AFTER_FATAL = 30.0

    def __init__(self, proc: subprocess.Popen, timeout: float):
        self.proc, self.timeout = proc, timeout
        self.hung = False
        self._after_fatal = False
        self._last = time.monotonic()
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    def alive(self) -> None:
        self._last = time.monotonic()

    def expect_exit(self) -> None:
        self._after_fatal = True
        self.timeout = min(self.timeout, self.AFTER_FATAL)
        self.alive()

    def _watch(self) -> None:
        while not self._done.wait(min(1.0, self.timeout / 4)):
            if self.proc.poll() is not None:
                return
            if time.monotonic() - self._last > self.timeout:
                self.hung = not self._after_fatal
                kill_group(self.proc, signal.SIGKILL)
                return

    def stop(self) -> None:
        self._done.set()
        self._thread.join()


def check_due(watch, t: float) -> bool:
    """Whether a watch asked at every step (it has check_every and
    _next_check) looks again at time t; if so its next look is booked."""
    if t < watch._next_check:
        return False
    watch._next_check = t + watch.check_every
    return True


@dataclass
class SettlingWatch:
    """Answers, during a spin-up "auto", whether the base model's outflow has
    settled: its rates over the last `bins` bins of `bin_width` time units
    spread by at most `tolerance` of their mean (checked every `check_every`).
    Measured in the reference silo: the rate settles from about t = 12, and
    spin-ups that outlast that give one Q (docs/extensions.md)."""

    case: Path
    rho_granular: float
    bin_width: float = 2.5
    bins: int = 3
    tolerance: float = 0.01
    check_every: float = 0.5
    _next_check: float = 0.0

    def __call__(self, t: float) -> bool:
        if not check_due(self, t):
            return False
        try:
            times_, mass = grain_mass_table(self.case, self.rho_granular)
        except FileNotFoundError:
            return False
        complete = int(times_[-1] // self.bin_width)
        if complete < self.bins:
            return False
        edges = self.bin_width * np.arange(complete - self.bins, complete + 1)
        rates = binned_outflow(times_, mass, edges, self.bin_width)
        return bool(rates.min() > 0 and rates.max() - rates.min() <= self.tolerance * rates.mean())


@dataclass
class ConvergenceWatch:
    """Answers, during a run, whether Q has converged: every `check_every`
    time units it fits Q to the grain mass so far; converged once the rate
    has been within the fit's band for `min_window` (from rest: the fit's
    window and any overshoot left out ahead of it; after a spin-up
    `min_window_after_spin_up`, the fit's window alone, the switch's
    transient left out) and Q has moved by at most `tolerance` (relative)
    since the last check, with an uncertainty within `tolerance` too."""

    case: Path
    rho_granular: float
    phi_rho_s: float
    tolerance: float
    after: float | None = 0.0
    """The spin-up's end; None: the case's switch time (a spin-up "auto")."""
    check_every: float = 5.0
    min_window: float = 20.0
    min_window_after_spin_up: float = MIN_WINDOW_AFTER_SPIN_UP
    history: list[tuple[float, float]] = field(default_factory=list)
    _next_check: float = 0.0

    def __call__(self, t: float) -> bool:
        if not check_due(self, t):
            return False
        try:
            after = self.after if self.after is not None else case_module.switch_time(self.case) or 0.0
            q = flow_rate(*grain_mass_history(self.case, self.rho_granular), self.phi_rho_s, after=after)
        except (PostError, ValueError, np.linalg.LinAlgError):
            return False
        # after a spin-up the transient left out is the switch's, not the flow's start
        if after > 0.0:
            span, needed = q.window[1] - q.window[0], self.min_window_after_spin_up
        else:
            span, needed = q.settled_span, self.min_window
        if span < needed:
            return False
        previous = self.history[-1][1] if self.history else None
        self.history.append((t, q.Q))
        return (
            previous is not None
            and abs(q.Q - previous) <= self.tolerance * abs(q.Q)
            and q.uncertainty <= self.tolerance * abs(q.Q)
        )


def convergence_watch(case: Path, config: RunConfig) -> ConvergenceWatch | None:
    """The watch a run's configuration asks for (run.stop_tolerance > 0), else None."""
    if not config.stop_tolerance:
        return None
    params = config.rheology
    return ConvergenceWatch(
        Path(case),
        params.rho_bulk,
        params.phi_max * params.rho_s,
        config.stop_tolerance,
        after=None if config.spin_up == AUTO else config.spin_up_time,
    )
