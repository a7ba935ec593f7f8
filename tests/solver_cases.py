"""Solver cases with known answers for the tests and benchmarks: each
renders a case from `templates/`, runs it with OpenFOAM and returns plain
data (arrays and numbers). The user's own check, the incline, is
pysilo.incline.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from foamlib import FoamFile
from numpy.typing import NDArray

from pysilo import fluidity, rheology
from pysilo.case import prepare, write_case
from pysilo.config import RunConfig
from pysilo.fields import (
    cell_centres,
    function_object_table,
    latest_time,
    read_field,
    write_internal_field,
)
from pysilo.geometry import Insert, Scene, Silo
from pysilo.incline import incline, solve, surface_pressure_of_air
from pysilo.mesh import MeshSettings
from pysilo.numerics import DILATANT_MODELS, INTERFOAM_NUMERICS, SILO_NUMERICS, Numerics, Output, transport_values
from pysilo.rheology import MuIParameters
from pysilo.templating import render_case


@dataclass
class StoppingRun:
    """A flowing layer on the incline, left to flow or stop (`incline_stops`)."""

    tan_theta: float
    depth: float
    cells_in_layer: int
    surface_velocity: float
    """At the end of the run."""
    local_surface_velocity: float
    """The local model's (Bagnold's) at this depth: the start's."""
    steady_change: float
    case: Path

    @property
    def flows(self) -> bool:
        """Still flowing: the creep at the viscosity cap is 1e-3 of the start's speed."""
        return self.surface_velocity > 0.1 * self.local_surface_velocity


def incline_stops(
    case: Path,
    tan_theta: float,
    depth: float,
    cells_per_diameter: float = 2.0,
    end_time: float = 1500.0,
    params: MuIParameters = MuIParameters(),
    surface_pressure: float | None = None,
    air_depth: float = 0.0,
) -> StoppingRun:
    """A nonlocal layer of `depth` started with the local model's steady
    profile (as a layer arrives from a steeper slope): below h_stop it stops,
    above it it settles on the flowing branch (`fluidity.stopping_height`).

    The layer's surface is the top of the mesh, under `surface_pressure`
    (default: the weight of 5 d of air), as in the 1D problem; with
    `air_depth` > 0 air lies above it instead (`incline`).
    """
    cells = max(4, round(depth * cells_per_diameter / params.d))
    if surface_pressure is None:
        surface_pressure = surface_pressure_of_air(tan_theta, air_depth or 5.0, params)

    def local(y: NDArray[np.float64]) -> NDArray[np.float64]:
        return rheology.bagnold_velocity(y, tan_theta, depth, params, surface_pressure=surface_pressure)

    result = incline(
        case,
        tan_theta,
        cells_in_layer=cells,
        depth=depth,
        air_depth=air_depth,
        end_time=end_time,
        params=params,
        model="nonlocal",
        initial_velocity=local,
        surface_pressure=surface_pressure,
        reference=False,
    )
    top = int(np.argmax(result.y))
    return StoppingRun(
        tan_theta=tan_theta,
        depth=depth,
        cells_in_layer=cells,
        surface_velocity=float(result.u[top]),
        local_surface_velocity=float(local(np.array([depth]))[0]),
        steady_change=result.steady_change,
        case=case,
    )


# -------------------------------------------------------------- plane shear


@dataclass
class ShearResult:
    shear_rate: float
    pressure: float
    eta: NDArray[np.float64]
    """Granular dynamic viscosity the solver computed, per cell."""
    p: NDArray[np.float64]
    gamma_dot: NDArray[np.float64]
    """Shear rate of the solver's velocity field, per cell."""
    case: Path


def plane_shear(
    case: Path,
    shear_rate: float,
    pressure: float,
    params: MuIParameters = MuIParameters(),
    height: float = 10.0,
    cells: int = 10,
    steps: int = 5,
    solver: str = "granularInterFoam",
    libs: tuple[str, ...] = (),
) -> ShearResult:
    """Grains sheared at a known rate under a known uniform pressure (no gravity).

    The steady profile of plane shear is linear whatever the viscosity, and
    the run starts on it, so I = shear_rate d / sqrt(pressure/rho_s) is known
    and the solver's viscosity can be held against the friction law.
    """
    _sheared_layer(
        case,
        transport_values(params),
        height,
        cells,
        shear_rate * height,
        pressure,
        lambda y: shear_rate * y,
        steps=steps,
        solver=solver,
        libs=libs,
    )
    last = latest_time(case)
    u = read_field(case, "U", last)[:, 0]
    # Shear rate of the final field, as the solver's Gauss gradient sees it
    # (walls: the wall value; inside: central differences).
    faces = np.concatenate(([0.0], 0.5 * (u[1:] + u[:-1]), [shear_rate * height]))
    gamma_dot = np.abs(np.diff(faces)) / (height / cells)
    return ShearResult(
        shear_rate=shear_rate,
        pressure=pressure,
        eta=read_field(case, "nu1", last) * params.rho_bulk,
        p=read_field(case, "p", last),
        gamma_dot=gamma_dot,
        case=case,
    )


def _sheared_layer(
    case: Path,
    transport: dict[str, object],
    height: float,
    cells: int,
    lid_speed: float,
    pressure: float,
    velocity: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    steps: int,
    solver: str = "granularInterFoam",
    libs: tuple[str, ...] = (),
    extra: dict[str, object] | None = None,
) -> NDArray[np.float64]:
    """Render, mesh and run the shear template (no gravity, fixed dt 0.01,
    uniform `pressure`) for `steps` steps, starting from the cell velocities
    `velocity(y)` given for the cells in order of height; returns the cells'
    heights in the mesh's order."""
    values = {
        **transport,
        **replace(INTERFOAM_NUMERICS, adjust_time_step=False, delta_t=0.01).values(),
        **Output(write_control="timeStep").values(),
        "solver": solver,
        "libs": list(libs),
        "height": height,
        "n_y": cells,
        "gravity": (0.0, 0.0),
        "h_ref": 0.0,
        "lid_speed": lid_speed,
        "p_ref_value": pressure,
        "end_time": 0.01 * steps,
        "write_interval": steps,
        **(extra or {}),
    }
    render_case(["common", "shear"], case, values)
    prepare(case)
    y = cell_centres(case)[:, 1]
    order = np.argsort(y)
    u0 = np.zeros((y.size, 3))
    u0[order, 0] = velocity(y[order])
    write_internal_field(case, "U", "0", u0)
    solve(case, solver)
    return y


# ----------------------------------------------------------- fluidity layer


@dataclass
class FluidityLayerResult:
    y: NDArray[np.float64]
    g: NDArray[np.float64]
    """The solver's fluidity, per cell."""
    gamma_dot: NDArray[np.float64]
    """The shear rate the solver saw (exact: the run starts on it)."""
    case: Path


def fluidity_layer(
    case: Path,
    layer: fluidity.TwoZoneLayer,
    cells: int,
    params: MuIParameters = MuIParameters(),
    base: str = "wall",
) -> FluidityLayerResult:
    """The nonlocal model's fluidity in a layer of prescribed shear (no gravity).

    The flow is frozen (PIMPLE frozenFlow): U and p stay as set, and one step
    solves the fluidity equation on them. The cells' velocities are chosen so
    that the solver's Gauss gradient is exactly the prescribed piecewise shear
    rate in every cell, sharp at the joint (a face), so the only error is the
    fluidity equation's own. `base` is "wall" (g = 0) or "free" (g' = 0); the
    top is free.
    """
    dy = layer.height / cells
    if abs(layer.joint / dy - round(layer.joint / dy)) > 1e-9:
        raise ValueError(f"joint = {layer.joint} must lie on a face (dy = {dy})")
    faces = np.linspace(0.0, layer.height, cells + 1)
    face_u = layer.shear_rate * np.clip(faces - layer.joint, 0.0, None)
    cell_u = np.empty(cells)
    cell_u[0] = 0.5 * (face_u[0] + face_u[1])
    for j in range(cells - 1):  # linear interpolation gives the face values back
        cell_u[j + 1] = 2 * face_u[j + 1] - cell_u[j]
    fixed = "type fixedValue; value uniform 0;"
    y = _sheared_layer(
        case,
        transport_values(params, model="nonlocal"),
        layer.height,
        cells,
        float(face_u[-1]),
        layer.pressure,
        lambda _: cell_u,
        steps=1,
        extra={
            "frozen_flow": True,
            "fluidity_base": fixed if base == "wall" else "type zeroGradient;",
            "fluidity_lid": "type zeroGradient;",
        },
    )
    order = np.argsort(y)
    last = latest_time(case)
    gd = np.abs(np.diff(face_u)) / dy
    return FluidityLayerResult(
        y=y[order],
        g=read_field(case, "fluidity", last)[order],
        gamma_dot=gd,
        case=case,
    )


# ------------------------------------------------------ collapsing column


def collapsing_column(
    case: Path,
    solver: str,
    steps: int = 40,
    cells: int = 32,
    nu_granular: float = 0.05,
    params: MuIParameters = MuIParameters(),
) -> dict[str, NDArray[np.float64]]:
    """A Newtonian column collapsing in an open box; returns the final fields.

    For holding granularInterFoam against stock interFoam with `Newtonian`
    in place of `muI`: fixed time step, ascii output at full precision.
    """
    values = {
        **transport_values(params, granular_model="Newtonian", nu_granular=nu_granular),
        **replace(INTERFOAM_NUMERICS, adjust_time_step=False, delta_t=0.02, momentum_predictor=True).values(),
        **Output(write_control="timeStep", write_format="ascii", write_precision=17).values(),
        "solver": solver,
        "libs": [],
        "width": 20.0,
        "height": 20.0,
        "n_x": cells,
        "n_y": cells,
        "column_width": 8.0,
        "column_height": 12.0,
        "gravity": (0.0, -1.0),
        "h_ref": 20.0,
        "end_time": 0.02 * steps,
        "write_interval": steps,
    }
    render_case(["common", "column"], case, values)
    prepare(case)
    solve(case, solver)
    last = latest_time(case)
    return {name: read_field(case, name, last) for name in ("U", "p_rgh", "alpha.granular", "p")}


# ----------------------------------------------------------- silo, no insert


#: The narrow silo of the tests and benchmarks (`silo` keys): the reference
#: orifice on 8 cells at 40 cells across, seconds per run
NARROW_SILO = {"width": 46.875, "height": 60.9375, "fill_height": 50.0}


@dataclass
class SiloBoxResult:
    time: NDArray[np.float64]
    grain_mass: NDArray[np.float64]
    """Granular mass in the silo, integral of alpha rho_granular dA, per unit depth."""
    outflow: NDArray[np.float64]
    """Granular mass flow rate out through the orifice, per unit depth."""
    alpha_min: float
    alpha_max: float
    finite: bool
    case: Path

    @property
    def lost(self) -> float:
        """The grain mass the silo lost over the run."""
        return float(self.grain_mass[0] - self.grain_mass[-1])

    @property
    def drained(self) -> float:
        """The grain mass out through the orifice: the outflow table holds
        one value a step, the flux of that step."""
        return float(np.sum(self.outflow[1:] * np.diff(self.time)))

    @property
    def mass_balance_error(self) -> float:
        """(drained - lost) / lost."""
        return (self.drained - self.lost) / self.lost


def silo_box(
    case: Path,
    width: float = 150.0,
    height: float = 150.0,
    fill_height: float = 135.0,
    orifice: float = 9.375,
    cells_across: int = 128,
    end_time: float = 30.0,
    params: MuIParameters = MuIParameters(),
    numerics: Numerics = SILO_NUMERICS,
    orifice_refinement: int = 0,
    solver: str = "granularInterFoam",
    model: str = "base",
    write_interval: float | None = None,
    half: bool = False,
) -> SiloBoxResult:
    """A flat-bottomed silo without insert discharging through its orifice.

    `write_interval` (simulated time) replaces the run's own, for looking at
    the fields of the first steps. The mesh is uniform unless
    `orifice_refinement` is given, and the full domain unless `half`: the
    solver's checks are calibrated on them, and the grain mass and outflow
    are those of the domain run."""
    config = RunConfig(
        scene=Scene(Silo(width, height, fill_height, orifice), Insert(shape="none")),
        mesh=MeshSettings(cells_across=cells_across, orifice_refinement=orifice_refinement, half=half),
        rheology=params,
        numerics=numerics,
        end_time=end_time,
        model=model,
        spin_up=0.0,  # from rest: the solver's checks are made on the start
        continuation=0.0,  # and with the nonlocal A at once, as they were measured
    )
    write_case(config, case)
    if write_interval is not None:
        FoamFile(case / "system" / "controlDict")["writeInterval"] = write_interval
    solve(case, solver)

    # With dilatancy the function objects already give mass, not volume
    dilatant = model in DILATANT_MODELS
    density = 1.0 if dilatant else params.rho_bulk
    volume = function_object_table(case, "grainMass" if dilatant else "grainVolume")
    flow = function_object_table(case, "outflow")
    last = latest_time(case)
    alpha = read_field(case, "alpha.granular", last)
    finite = all(np.all(np.isfinite(read_field(case, name, last))) for name in ("U", "p_rgh", "alpha.granular"))
    return SiloBoxResult(
        time=volume[:, 0],
        grain_mass=volume[:, 1] * density,
        outflow=np.interp(volume[:, 0], flow[:, 0], flow[:, 1]) * density,
        alpha_min=float(alpha.min()),
        alpha_max=float(alpha.max()),
        finite=finite,
        case=case,
    )
