"""A run's base-model spin-up and its hand-over to the extension, in one
place: the run in two parts (`run_configured`), a spin-up run once on its
own for every case that continues it (`run_spin_up`, `continue_spin_up`),
the switch of the case's dictionaries and fields (`switch_to_extension`)
and when it happened (case.spin_up_end). What the spin-up is (its model, end
and numerics) is the configuration's: RunConfig.spin_up_config.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from foamlib import FoamFile

from . import config as config_module
from . import run
from .case import (
    CONFIG_NAME,
    EXTENSION_DIR,
    EXTENSION_FILES,
    SHARED_SPIN_UP,
    _render_extension,
    fresh_folder,
    spin_up_pending,
    write_case,
)
from .config import AUTO, ConfigError, RunConfig
from .fields import complete_field_times, times
from .run import RunError, RunRecord, run_case
from .watches import SettlingWatch

#: A shared spin-up's own record, once it has run to its end (run_spin_up)
SPIN_UP_RECORD = "spin_up.json"


def run_configured(
    case: Path,
    ranks: int = 1,
    resume: bool = False,
    progress: bool = True,
    stop_when: Callable[[float], bool] | None = None,
) -> RunRecord:
    """run_case for a pysilo case: a spin-up (run.spin_up) runs first with the
    base model, then the extension takes over from its last time; `stop_when`
    watches only the extension's part. One record for the whole run."""
    case = Path(case)
    if not spin_up_pending(case):
        return run_case(case, ranks=ranks, resume=resume, progress=progress, stop_when=stop_when)
    if ranks > 1:
        raise ValueError(f"ranks = {ranks}: a run with a spin-up runs serially for now")
    config = config_module.load(case / CONFIG_NAME)
    settled = SettlingWatch(case, config.rheology.rho_bulk) if config.spin_up == AUTO else None
    first = run_case(case, ranks=ranks, resume=resume, progress=progress, stop_when=settled)
    if settled is not None and first.status == "completed":
        last = complete_field_times(case)[-1]
        raise RunError(
            f"{case}: run.spin_up auto: the base model's outflow rate had not settled "
            f"(within {settled.tolerance:.0%} over {settled.bins} bins of {settled.bin_width:g}) "
            f"by end_time = {config.end_time:g}; raise run.end_time or give run.spin_up a time",
            case,
            last,
        )
    if first.status not in ("completed", "converged"):
        return first
    switch_to_extension(case, complete_field_times(case)[-1])
    second = run_case(case, ranks=ranks, resume=True, progress=progress, stop_when=stop_when)
    return RunRecord(
        case=str(case),
        ranks=ranks,
        start_time=first.start_time,
        end_time=second.end_time,
        reached_time=second.reached_time,
        steps=first.steps + second.steps,
        wall_time=first.wall_time + second.wall_time,
        status=second.status,
    )


def switch_to_extension(case: Path, time: str) -> None:
    """After the spin-up: the extension's dictionaries in place, its fields
    (0.orig of the extension, e.g. fluidity) added at `time`, and the run's
    own end time. The run that continues from `time` is a resumed one
    (run.run_case), which keeps the folder's time name and lands its writes
    on the end time."""
    case = Path(case)
    source = case / EXTENSION_DIR
    for name in EXTENSION_FILES:
        shutil.copyfile(source / name, case / name)
    for field in (source / "0.orig").iterdir():
        if not (case / "0.orig" / field.name).exists():
            shutil.copyfile(field, case / time / field.name)
    shutil.copyfile(source / "system" / "controlDict", case / "system" / "controlDict")
    start_continuation(case, float(time))
    (source / "switched").write_text(time + "\n")


def start_continuation(case: Path, start: float) -> None:
    """The nonlocal A's rise (run.continuation) and the dilatancy's onset
    (run.dilatancy_onset) start at `start`."""
    transport = FoamFile(Path(case) / "constant" / "transportProperties")
    for key in (("granular", "muINonlocalCoeffs", "continuationStart"), ("dilatancy", "onsetStart")):
        if transport.get(key) is not None:
            transport[key] = start


def continue_spin_up(
    config: RunConfig, case: Path, spin_up: Path, time: str, cost: dict[str, float], force: bool = False
) -> Path:
    """`case` for `config`, continuing the spin-up already run to `time` in
    `spin_up` (a case of config.spin_up_config(), whose `cost` is its steps
    and wall time): its mesh, its fields at `time` and its histories, with
    the extension switched in. The case then runs on from `time` as a
    resumed one, as if it had run the spin-up itself.

    An existing case folder is an error unless `force`, which replaces it.
    """
    config.validate()
    spin_up = Path(spin_up)
    if config.spin_up_time <= 0:  # base, "auto", or none
        raise ValueError(f"run.spin_up = {config.spin_up!r}: only a fixed spin-up can be continued from {spin_up}")
    case = fresh_folder(case, force)
    others = set(times(spin_up)) - {"0", time}

    def not_continued(folder: str, names: list[str]) -> list[str]:
        """What the case does not take from the spin-up's top folder: its
        other times, a parallel run's decomposition, its own records."""
        if Path(folder).resolve() != spin_up.resolve():
            return []
        left = [n for n in names if (n in others) or n.startswith("processor")]
        return left + ["results.json", "pictures", CONFIG_NAME, SPIN_UP_RECORD]

    shutil.copytree(spin_up, case, ignore=not_continued, symlinks=True)
    _render_extension(config, case)
    switch_to_extension(case, time)
    record = {"folder": str(spin_up.resolve()), "time": float(time), **cost}
    (case / EXTENSION_DIR / SHARED_SPIN_UP).write_text(json.dumps(record, indent=2))
    # last: a folder without its configuration is an unfinished copy, which
    # a study writes again
    config_module.save(config, case / CONFIG_NAME)
    return case


def run_spin_up(config: RunConfig, folder: Path | str, *, ranks: int = 1, progress: bool = True) -> dict[str, Any]:
    """Run the spin-up of `config` (RunConfig.spin_up_config, a fixed run.spin_up)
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
        write_case(config.spin_up_config(), folder, force=True)
    record = run_configured(folder, ranks=ranks, resume=resume, progress=progress)
    if record.status == "interrupted":
        raise KeyboardInterrupt
    if record.status != "completed":
        raise run.RunError(f"{folder}: the spin-up ended {record.status}", folder, None)
    # as for any resumed run, the cost is that of the run that finished it
    done = {"time_name": run.complete_field_times(folder)[-1], "steps": record.steps, "wall_time": record.wall_time}
    (folder / SPIN_UP_RECORD).write_text(json.dumps(done, indent=2))
    return done


def finished_spin_up(folder: Path | str) -> dict[str, Any] | None:
    """The record of a spin-up that run_spin_up has run to its end in `folder`, or None."""
    path = Path(folder) / SPIN_UP_RECORD
    return json.loads(path.read_text()) if path.is_file() else None
