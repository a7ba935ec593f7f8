"""The whole job for one silo: write the case, run it (spin-up, divergence
watch, automatic stop) and post-process it. The CLI, the studies and a
notebook all go through `run_silo`, so one configuration gives one run."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import case as case_module
from . import config as config_module
from . import post, run, watches
from .config import ConfigError, RunConfig
from .fields import cell_count
from .results import Results


@dataclass(frozen=True)
class SiloRun:
    """What `run_silo` did: the run's record, and its results (also in
    results.json) unless it was interrupted before the end."""

    folder: Path
    config: RunConfig
    record: run.RunRecord
    results: Results | None

    @property
    def interrupted(self) -> bool:
        return self.record.status == "interrupted"


def run_silo(
    config: RunConfig | None,
    folder: Path | str,
    *,
    ranks: int | None = None,
    resume: bool = False,
    force: bool = False,
    progress: bool = True,
    spin_up_from: Path | None = None,
) -> SiloRun:
    """Write `config` as a case in `folder`, run it and post-process it.

    `resume=True` continues the case already in `folder` with its own saved
    configuration (`config` may then be None); `force=True` replaces a case
    that is there. The run stops once Q has converged within
    `config.stop_tolerance` (0: at end_time); an extension starts after its
    base-model spin-up (`run.spin_up`). `ranks` None: as many MPI ranks as
    the mesh pays for (run.ranks_for), one where the run has a spin-up.
    `spin_up_from`: a spin-up of `config` already run there (run_spin_up),
    which the run continues instead of making its own."""
    folder = Path(folder)
    if resume and force:
        raise ConfigError("resume (--resume) and force (--force) exclude each other")
    if resume:
        saved = folder / case_module.CONFIG_NAME
        if not saved.is_file():
            raise ConfigError(f"resume (--resume): {folder} holds no pysilo case")
        config = config_module.load(saved)
    else:
        if config is None:
            raise ConfigError("run_silo needs a configuration unless it resumes")
        if spin_up_from is None:
            case_module.write_case(config, folder, force=force)
        else:
            done = finished_spin_up(spin_up_from)
            if done is None:
                raise ConfigError(f"spin_up_from: {spin_up_from} holds no finished spin-up")
            time = done.pop("time_name")
            case_module.continue_spin_up(config, folder, spin_up_from, time, done, force=force)
            resume = True
    if ranks is None:
        ranks = run.ranks_for(cell_count(folder), spin_up=config.has_spin_up)
    record = run.run_configured(
        folder,
        ranks=ranks,
        resume=resume,
        progress=progress,
        stop_when=watches.convergence_watch(folder, config),
    )
    results = None if record.status == "interrupted" else post.post_process(folder, record)
    return SiloRun(folder=folder, config=config, record=record, results=results)


def run_spin_up(config: RunConfig, folder: Path | str, *, ranks: int = 1, progress: bool = True) -> dict[str, Any]:
    """Run the spin-up of `config` (case.spin_up_config, a fixed run.spin_up)
    on its own in `folder`, for every run whose spin-up it is to continue
    (run_silo's `spin_up_from`); resumed if interrupted, skipped once done.
    Returns its record: its last time, steps and wall time."""
    folder = Path(folder)
    done = finished_spin_up(folder)
    if done is not None:
        return done
    if config.spin_up_time <= 0:  # base, "auto", or none
        raise ConfigError(f"run.spin_up = {config.spin_up!r}: a shared spin-up needs a fixed time > 0")
    resume = run.can_resume(folder)
    if not resume:
        case_module.write_case(case_module.spin_up_config(config), folder, force=True)
    record = run.run_configured(folder, ranks=ranks, resume=resume, progress=progress)
    if record.status == "interrupted":
        raise KeyboardInterrupt
    if record.status != "completed":
        raise run.RunError(f"{folder}: the spin-up ended {record.status}", folder, None)
    # as for any resumed run, the cost is that of the run that finished it
    done = {"time_name": run.complete_field_times(folder)[-1], "steps": record.steps, "wall_time": record.wall_time}
    (folder / case_module.SPIN_UP_RECORD).write_text(json.dumps(done, indent=2))
    return done


def finished_spin_up(folder: Path | str) -> dict[str, Any] | None:
    """The record of a spin-up that run_spin_up has run to its end in `folder`, or None."""
    path = Path(folder) / case_module.SPIN_UP_RECORD
    return json.loads(path.read_text()) if path.is_file() else None
