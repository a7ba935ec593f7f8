"""The whole job for one silo: write the case, run it (spin-up, divergence
watch, automatic stop) and post-process it. The CLI, the studies and a
notebook all go through `run_silo`, so one configuration gives one run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from . import case as case_module
from . import config as config_module
from . import post, run, spin_up, watches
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
            done = spin_up.finished_spin_up(spin_up_from)
            if done is None:
                raise ConfigError(f"spin_up_from: {spin_up_from} holds no finished spin-up")
            time = done.pop("time_name")
            spin_up.continue_spin_up(config, folder, spin_up_from, time, done, force=force)
            resume = True
    if ranks is None:
        ranks = run.ranks_for(cell_count(folder), spin_up=config.has_spin_up)
    record = spin_up.run_configured(
        folder,
        ranks=ranks,
        resume=resume,
        progress=progress,
        stop_when=watches.convergence_watch(folder, config),
    )
    results = None if record.status == "interrupted" else post.post_process(folder, record)
    return SiloRun(folder=folder, config=config, record=record, results=results)
