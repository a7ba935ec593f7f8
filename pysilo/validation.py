"""Validation cases with known answers (SPEC 8): build, run, compare.

Each function renders a case from `templates/`, runs it with OpenFOAM and
returns plain data (arrays and numbers) for the tests and benchmarks.
"""

from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from . import foam, rheology
from .fields import cell_centres, latest_time, read_field, write_internal_field
from .rheology import MuIParameters
from .templating import render_case

#: Air's dynamic viscosity in rho_s d sqrt(g d). SPEC leaves it open; real air
#: is about 7e-5 for 1 mm grains of 2500 kg/m^3. 1e-3 is kept for a milder
#: contrast with the grains' eta (up to 1800); it is 6 orders below that.
ETA_AIR = 1e-3


@dataclass(frozen=True)
class Numerics:
    """PIMPLE and time-step settings of a run."""

    momentum_predictor: bool = True
    n_outer_correctors: int = 1
    n_correctors: int = 3
    max_co: float = 0.5
    max_alpha_co: float = 0.5
    max_delta_t: float = 0.05
    delta_t: float = 1e-3
    adjust_time_step: bool = True

    def values(self) -> dict[str, object]:
        return {
            "momentum_predictor": "yes" if self.momentum_predictor else "no",
            "n_outer_correctors": self.n_outer_correctors,
            "n_correctors": self.n_correctors,
            "max_co": self.max_co,
            "max_alpha_co": self.max_alpha_co,
            "max_delta_t": self.max_delta_t,
            "delta_t": self.delta_t,
            "adjust_time_step": "yes" if self.adjust_time_step else "no",
        }


def transport_values(
    params: MuIParameters,
    eta_air: float = ETA_AIR,
    granular_model: str = "muI",
    nu_granular: float | None = None,
) -> dict[str, object]:
    """Template values of constant/transportProperties."""
    values: dict[str, object] = {
        "granular_model": granular_model,
        "mu_s": params.mu_s,
        "dmu": params.dmu,
        "I_0": params.I_0,
        "d": params.d,
        "rho_s": params.rho_s,
        "eta_max": params.eta_max,
        "eta_min": params.eta_min,
        "gamma_dot_min": params.gamma_dot_min,
        "rho_granular": params.rho_bulk,
        "rho_air": params.rho_air,
        "nu_air": eta_air / params.rho_air,
    }
    if granular_model != "muI":
        if nu_granular is None:
            raise ValueError("nu_granular is needed when granular_model is not muI")
        values["nu_granular"] = nu_granular
    return values


def prepare(case: Path) -> None:
    """Mesh and initial fields: the case's own Allrun.pre."""
    foam.run(["sh", "./Allrun.pre"], case, log_name="Allrun.pre")


def solve(case: Path, solver: str = "granularInterFoam", timeout: float | None = None) -> Path:
    return foam.run([solver], case, log_name="solver", timeout=timeout)


# ------------------------------------------------------------------ incline


@dataclass
class InclineResult:
    tan_theta: float
    cells_in_layer: int
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    u_exact: NDArray[np.float64]
    steady_change: float
    """Relative L2 change of the profile over the last tenth of the run."""
    case: Path
    meta: dict[str, object] = field(default_factory=dict)

    @property
    def l2_error(self) -> float:
        return float(np.linalg.norm(self.u - self.u_exact) / np.linalg.norm(self.u_exact))


def incline(
    case: Path,
    tan_theta: float,
    cells_in_layer: int = 20,
    depth: float = 20.0,
    air_depth: float = 5.0,
    end_time: float = 2000.0,
    params: MuIParameters = MuIParameters(),
    numerics: Numerics = Numerics(max_co=0.5, max_delta_t=2.0, n_outer_correctors=2),
    solver: str = "granularInterFoam",
    n_x: int = 1,
    initial_shear_rate: float = 0.1,
    length: float = 500.0,
    eta_air: float = ETA_AIR,
) -> InclineResult:
    """Steady flow of a layer down a rough incline, against Bagnold's profile.

    The layer is periodic along the slope; gravity's normal part is `g`, its
    slope part a body force on the grains (see templates/incline). The free
    surface lies on a cell face, so it stays sharp.
    """
    dy = depth / cells_in_layer
    n_air = max(1, round(air_depth / dy))
    height = depth + n_air * dy
    cos_theta = 1.0 / math.sqrt(1.0 + tan_theta**2)
    sin_theta = tan_theta * cos_theta
    write_interval = end_time / 10
    values = {
        **transport_values(params, eta_air),
        **numerics.values(),
        "solver": solver,
        "libs": [],
        "length": length,
        "height": height,
        "depth": depth,
        "n_y": cells_in_layer + n_air,
        "n_x": n_x,
        "gravity": (0.0, -cos_theta),
        "h_ref": height,
        "slope_acceleration": sin_theta,
        "end_time": end_time,
        "write_interval": write_interval,
    }
    render_case(["common", "incline"], case, values)
    prepare(case)
    if initial_shear_rate > 0:
        # Start from a sheared state: the steady flow does not depend on it,
        # and it spares the run the start from rest at the viscosity cap.
        y0 = cell_centres(case)[:, 1]
        u0 = np.zeros((y0.size, 3))
        u0[:, 0] = initial_shear_rate * np.minimum(y0, depth)
        write_internal_field(case, "U", "0", u0)
    solve(case, solver)

    y = cell_centres(case)[:, 1]
    last = latest_time(case)
    u = read_field(case, "U", last)[:, 0]
    before = read_field(case, "U", _previous_time(case, last))[:, 0]
    in_layer = y < depth
    surface_pressure = params.rho_air * cos_theta * (height - depth)
    u_exact = rheology.bagnold_velocity(
        y[in_layer], tan_theta, depth, params, surface_pressure=surface_pressure
    )
    change = float(
        np.linalg.norm(u[in_layer] - before[in_layer]) / max(np.linalg.norm(u[in_layer]), 1e-300)
    )
    return InclineResult(
        tan_theta=tan_theta,
        cells_in_layer=cells_in_layer,
        y=y[in_layer],
        u=u[in_layer],
        u_exact=u_exact,
        steady_change=change,
        case=case,
    )


def _previous_time(case: Path, time: str) -> str:
    from .fields import times

    all_times = times(case)
    index = all_times.index(time)
    if index == 0:
        raise ValueError(f"{case} has no time before {time}")
    return all_times[index - 1]
