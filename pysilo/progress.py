"""Progress of long work on the terminal, drawn by tqdm: one run's simulated
time, and a study's or an optimisation's cases (done, running, failed, time
left). Quiet where asked (--quiet) or where stderr is not a terminal."""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Any

from tqdm import tqdm


def _shown(enabled: bool) -> bool:
    return enabled and sys.stderr.isatty()


class RunProgress:
    """A run's simulated time from `start` to `end`, with wall time and time left."""

    def __init__(self, start: float, end: float, enabled: bool = True):
        self.bar = tqdm(
            total=end,
            initial=start,
            disable=not _shown(enabled),
            bar_format="{l_bar}{bar}| t = {n:.2f}/{total:g} [{elapsed} < {remaining}]",
            mininterval=0.5,
            file=sys.stderr,
            leave=False,
        )

    def update(self, t: float) -> None:
        if self.bar.disable:
            return
        # tqdm draws at most every mininterval; update() redraws with the new time
        self.bar.update(min(t, self.bar.total) - self.bar.n)

    def close(self) -> None:
        self.bar.close()


class CaseProgress:
    """Cases of a study or an optimisation: a bar over the cases, with the
    running and failed counts, and a line for each case as it ends."""

    def __init__(self, total: int, done: int = 0, enabled: bool = True, name: str = "cases"):
        self.enabled = enabled
        self.failed = 0
        self.running = 0
        self.bar = tqdm(
            total=total,
            initial=done,
            desc=name,
            unit="case",
            disable=not _shown(enabled),
            file=sys.stderr,
            dynamic_ncols=True,
        )
        self._postfix()

    def _postfix(self) -> None:
        self.bar.set_postfix_str(f"running {self.running}, failed {self.failed}")

    def set_running(self, count: int) -> None:
        """How many cases run now."""
        self.running = count
        self._postfix()

    def finished(self, case: str, row: dict[str, Any] | Any) -> None:
        """One case ended: its row of the table (status, Q, wall time or
        reason), or a benchmark's own result (None: it has none)."""
        if not isinstance(row, dict):
            line = f"{case}: " + ("done" if row is not None else "no result (its folder says why)")
        elif row.get("status") == "failed":
            self.failed += 1
            line = f"{case}: failed: {row.get('reason', '')}"
        else:
            wall, spread = row.get("wall_time"), row.get("Q_uncertainty")
            line = (
                f"{case}: Q = {row.get('Q', float('nan')):.2f}"
                + (f" +- {spread:.2f}" if spread is not None else "")
                + (f", wall time {wall:.0f} s" if wall is not None else "")
            )
        if self.enabled:
            self.bar.write(line, file=sys.stderr)
        self.bar.update(1)
        self._postfix()

    def __enter__(self) -> CaseProgress:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, trace: TracebackType | None
    ) -> None:
        self.bar.close()
