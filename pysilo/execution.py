"""Where many cases run: one concurrent.futures executor for studies, the
optimiser and the benchmarks: a process pool on this machine, or Dask's
executor on a cluster (a scheduler address, or a dask.distributed Client or
cluster). A case holds its cores for the whole run, so a pool runs as many
cases at once as the cores hold cases of its ranks.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from types import TracebackType
from typing import Any

from .progress import CaseProgress


def available_cores() -> int:
    """The cores this process may run on (its affinity mask, where the
    system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def default_jobs(ranks: int = 1) -> int:
    """How many cases of `ranks` MPI ranks each run at once here."""
    return max(1, available_cores() // max(1, ranks))


class Cases:
    """An executor for cases: `submit(fn, *args)` gives a future,
    `first_finished(futures)` waits for at least one of them. `jobs` cases
    run at once locally (default: default_jobs(ranks)); with `scheduler` each
    case is a task on that Dask cluster, whose workers then need the case
    folders on a shared file system."""

    def __init__(self, jobs: int | None = None, scheduler: str | Any | None = None, ranks: int = 1):
        self._client = None
        self.jobs = jobs or default_jobs(ranks)
        if scheduler is None:
            self._executor: Executor = ProcessPoolExecutor(max_workers=self.jobs)
            return
        from dask.distributed import Client

        if isinstance(scheduler, Client):
            client = scheduler
        else:
            client = self._client = Client(scheduler)
        # pure=False: every case runs, even one whose arguments repeat
        self._executor = client.get_executor(pure=False)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self._executor.submit(fn, *args)

    @staticmethod
    def first_finished(futures: Iterable[Future]) -> set[Future]:
        return wait(list(futures), return_when=FIRST_COMPLETED).done

    def close(self) -> None:
        self._executor.shutdown()
        if self._client is not None:
            self._client.close()

    def __enter__(self) -> Cases:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, trace: TracebackType | None
    ) -> None:
        self.close()


def run_all(
    fn: Callable[[Any], Any],
    items: list[Any],
    jobs: int | None = None,
    scheduler: str | Any | None = None,
    name: str = "cases",
    label: Callable[[Any], str] = str,
    progress: bool = True,
) -> list[Any]:
    """fn(item) for every item, `jobs` at once, in the items' order, with a
    bar over the cases and a line as each ends (its result where that is a
    table row)."""
    results: list[Any] = [None] * len(items)
    with Cases(jobs, scheduler) as cases, CaseProgress(len(items), enabled=progress, name=name) as bar:
        running = {cases.submit(fn, item): index for index, item in enumerate(items)}
        while running:
            bar.set_running(min(cases.jobs, len(running)))
            for future in cases.first_finished(running):
                index = running.pop(future)
                results[index] = future.result()
                bar.finished(label(items[index]), results[index])
        bar.set_running(0)
    return results
