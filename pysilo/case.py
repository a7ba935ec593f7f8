"""Render a silo case folder from a validated RunConfig and mesh it."""

from __future__ import annotations

import json
import shutil
from decimal import Decimal
from pathlib import Path

from foamlib import FoamFile

from . import config as config_module
from . import foam
from .config import RunConfig
from .mesh import MeshQuality, check, refuse_unusable_mesh, write_surfaces
from .numerics import Output, transport_values
from .templating import render_case

CONFIG_NAME = "pysilo.yaml"
#: Where a case with a spin-up keeps the extension's dictionaries until the switch
EXTENSION_DIR = ".extension"
#: Where a case that continues a spin-up run elsewhere (a study's shared
#: one) records it: its folder, its last time and what it cost
SHARED_SPIN_UP = "shared_spin_up.json"
#: The files that differ between the base model's case and an extension's
EXTENSION_FILES = (
    "constant/transportProperties",
    "system/fvSolution",
    "system/fvSchemes",
    "system/siloFunctions",
)


def case_values(config: RunConfig, solver: str = "granularInterFoam") -> dict[str, object]:
    """Every template value of a silo case; another `solver` (stock interFoam,
    for comparisons) loads the muI library itself."""
    params = config.rheology
    mesh = config.mesh_values()
    top = float(mesh["height"])  # type: ignore[arg-type]
    fill = config.scene.silo.fill_height
    return {
        # with run.spin_up "auto" the continuation's start is set at the switch
        **transport_values(
            params,
            config.eta_air,
            model=config.model,
            continuation=(config.continuation, config.spin_up_time),
            dilatancy_onset=(config.dilatancy_onset, config.spin_up_time),
        ),
        **config.numerics.values(),
        **Output(functions='#include "siloFunctions"').values(),
        **mesh,
        "solver": solver,
        "libs": [] if solver == "granularInterFoam" else [str(foam.environment().viscosity_library)],
        "gravity": (0.0, -1.0),
        "h_ref": top,
        "fill_height": fill,
        # lithostatic start: p_rgh = p - rho gh is uniform in the fill
        "fill_p_rgh": (params.rho_air - params.rho_bulk) * (top - fill),
        "end_time": config.end_time,
        "write_interval": max(config.end_time / 20, 1.0),
    }


def fresh_folder(case: Path, force: bool) -> Path:
    """`case`, emptied if `force`; an error if it already holds something."""
    case = Path(case)
    if case.exists() and any(case.iterdir()):
        if not force:
            raise FileExistsError(
                f"case folder {case} already holds a case; use --force to replace it or --resume to continue it"
            )
        shutil.rmtree(case)
    return case


def write_case(config: RunConfig, case: Path, force: bool = False, solver: str = "granularInterFoam") -> Path:
    """Render, mesh and initialise `case` for `solver`; the config is saved
    beside it.

    An existing case folder is an error unless `force`, which replaces it.
    """
    config.validate()
    case = fresh_folder(case, force)
    layers = _layers(config)
    if config.has_spin_up:
        # the spin-up's case is the base model's, to spin_up; the extension's
        # dictionaries wait in EXTENSION_DIR for switch_to_extension
        values = case_values(config.spin_up_config(), solver)
        if config.spin_up_time > 0:
            # the spin-up must write its last time, from which the extension goes on
            values["write_interval"] = _dividing(config.spin_up_time, values["write_interval"])
    else:
        values = case_values(config, solver)
    render_case(layers, case, values)
    if config.has_spin_up:
        _render_extension(config, case, solver)
    write_surfaces(config.scene, case / "constant" / "triSurface", float(values["thickness"]))
    config_module.save(config, case / CONFIG_NAME)
    (case / "case.foam").touch()
    prepare(case)
    refuse_unusable_mesh(case, config.scene, config.mesh)
    return case


def _layers(config: RunConfig) -> list[str]:
    """The template layers of `config`'s case."""
    if config.scene.silo.is_3d:
        return ["common", "silo", "bin"]
    return ["common", "silo"] + (["silo_insert"] if config.scene.cut else [])


def _render_extension(config: RunConfig, case: Path, solver: str = "granularInterFoam") -> None:
    """The extension's dictionaries of a case with a spin-up, into
    EXTENSION_DIR until switch_to_extension."""
    extension = case_values(config, solver)
    if config.spin_up_time > 0:
        # written from spin_up on, so that end_time is a written time too
        extension["write_interval"] = _dividing(config.end_time - config.spin_up_time, extension["write_interval"])
    render_case(_layers(config), case / EXTENSION_DIR, extension)


def _dividing(span: float, interval: object) -> float:
    """The write interval nearest `interval` that divides `span` whole."""
    return span / max(1, round(span / float(interval)))  # type: ignore[arg-type]


def spin_up_pending(case: Path) -> bool:
    """True while a case with a spin-up still runs its base-model part."""
    return (Path(case) / EXTENSION_DIR).is_dir() and not (Path(case) / EXTENSION_DIR / "switched").exists()


def keep_time_name(case: Path, start: str) -> None:
    """A run continued from the time folder `start` looks for it under that
    name: where the steps grow fine OpenFOAM raises timePrecision during a
    run (and writes longer names), and a restart at the controlDict's own
    precision would look for a shorter name that is not there."""
    digits = len(Decimal(start).normalize().as_tuple().digits)
    control = FoamFile(Path(case) / "system" / "controlDict")
    if digits > int(control.get("timePrecision", 6)):  # type: ignore[arg-type]
        control["timePrecision"] = digits


def align_writes(case: Path, start: float) -> None:
    """A run continued from `start` writes at start + k writeInterval
    (OpenFOAM counts run-time writes from the time it starts at) and sizes
    its steps to land on those, not on endTime, which its last step then
    passes: the interval is made to divide the rest of the run whole, so
    that the run ends on endTime, written."""
    control = FoamFile(Path(case) / "system" / "controlDict")
    if control.get("writeControl") not in ("adjustable", "adjustableRunTime", "runTime"):
        return
    end = float(control["endTime"])  # type: ignore[arg-type]
    if end > start:
        control["writeInterval"] = _dividing(end - start, control["writeInterval"])


def switch_time(case: Path) -> float | None:
    """The time a spin-up handed over to the extension, or None (no switch yet)."""
    marker = Path(case) / EXTENSION_DIR / "switched"
    return float(marker.read_text().strip()) if marker.is_file() else None


def prepare(case: Path) -> None:
    """Mesh and initial fields: the case's own Allrun.pre."""
    foam.run(["sh", "./Allrun.pre"], case, log_name="Allrun.pre")


def mesh_quality(config: RunConfig, case: Path) -> MeshQuality:
    return check(Path(case), config.scene, share=config.domain_share)


def spin_up_end(case: Path, config: RunConfig) -> float:
    """When the extension took over: the case's switch time, else run.spin_up."""
    switched = switch_time(case) if config.has_spin_up else None
    return switched if switched is not None else config.spin_up_time


def shared_spin_up(case: Path) -> dict[str, float] | None:
    """The record of the shared spin-up `case` continues (continue_spin_up), or None."""
    path = Path(case) / EXTENSION_DIR / SHARED_SPIN_UP
    return json.loads(path.read_text()) if path.is_file() else None
