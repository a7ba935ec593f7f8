"""Render a silo case folder from a validated RunConfig and mesh it."""

from __future__ import annotations

import shutil
from pathlib import Path

from . import config as config_module
from . import foam
from .config import RunConfig
from .mesh import MeshQuality, check, mesh_values, write_insert_surface
from .templating import render_case
from .numerics import transport_values

CONFIG_NAME = "pysilo.yaml"


def case_values(config: RunConfig) -> dict[str, object]:
    """Every template value of a silo case."""
    params = config.rheology
    mesh = mesh_values(config.scene, config.mesh)
    top = float(mesh["height"])  # type: ignore[arg-type]
    fill = config.scene.silo.fill_height
    return {
        **transport_values(params, config.eta_air, model=config.model),
        **config.numerics.values(),
        **mesh,
        "solver": "granularInterFoam",
        "libs": [],
        "gravity": (0.0, -1.0),
        "h_ref": top,
        "fill_height": fill,
        # lithostatic start: p_rgh = p - rho gh is uniform in the fill
        "fill_p_rgh": (params.rho_air - params.rho_bulk) * (top - fill),
        "end_time": config.end_time,
        "write_interval": max(config.end_time / 20, 1.0),
        "functions": '#include "siloFunctions"',
    }


def fresh_folder(case: Path, force: bool) -> Path:
    """`case`, emptied if `force`; an error if it already holds something."""
    case = Path(case)
    if case.exists() and any(case.iterdir()):
        if not force:
            raise FileExistsError(
                f"case folder {case} already holds a case; use --force to replace it "
                "or --resume to continue it"
            )
        shutil.rmtree(case)
    return case


def write_case(config: RunConfig, case: Path, force: bool = False) -> Path:
    """Render, mesh and initialise `case`; the config is saved beside it.

    An existing case folder is an error unless `force`, which replaces it.
    """
    config.validate()
    case = fresh_folder(case, force)
    values = case_values(config)
    layers = ["common", "silo"] + (["silo_insert"] if config.scene.has_insert else [])
    render_case(layers, case, values)
    if config.scene.has_insert:
        write_insert_surface(
            config.scene, case / "constant" / "triSurface" / "insert.stl", float(values["thickness"])
        )
    config_module.save(config, case / CONFIG_NAME)
    (case / "case.foam").touch()
    prepare(case)
    return case


def prepare(case: Path) -> None:
    """Mesh and initial fields: the case's own Allrun.pre."""
    foam.run(["sh", "./Allrun.pre"], case, log_name="Allrun.pre")


def mesh_quality(config: RunConfig, case: Path) -> MeshQuality:
    return check(Path(case), config.scene, half=config.mesh.half)
