"""The incline check (`pysilo incline`): a layer flowing down a rough
incline against its known steady profile (docs/model.md).

Renders templates/incline, runs it with OpenFOAM and returns plain data.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from . import fluidity, foam, rheology
from .case import prepare
from .fields import (
    cell_centres,
    latest_time,
    read_field,
    times,
    write_internal_field,
)
from .numerics import ETA_AIR, INTERFOAM_NUMERICS, Numerics, Output, transport_values
from .rheology import MuIParameters
from .templating import render_case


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
    numerics: Numerics = replace(INTERFOAM_NUMERICS, max_delta_t=2.0, n_outer_correctors=2),
    solver: str = "granularInterFoam",
    n_x: int = 1,
    initial_shear_rate: float = 0.1,
    length: float = 500.0,
    eta_air: float = ETA_AIR,
    model: str = "base",
    initial_velocity: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    surface_pressure: float = 0.0,
    reference: bool = True,
) -> InclineResult:
    """Steady flow of a layer down a rough incline, against Bagnold's profile
    (base model) or the nonlocal model's boundary-value solution (nonlocal).

    The layer is periodic along the slope; gravity's normal part is `g`, its
    slope part a body force on the grains (see templates/incline). The free
    surface lies on a cell face, so it stays sharp. The layer starts sheared
    at `initial_shear_rate`, or with `initial_velocity(y)` when given.

    With `air_depth` 0 there is no air: the top of the mesh is the layer's
    surface, free of shear (slip) under `surface_pressure`, which is the 1D
    problem's boundary exactly. (Above a creeping layer, air that still moves
    shears the top cell, whose fluidity then spreads through the layer:
    docs/extensions.md.) `reference=False` skips the steady profile to compare
    with (u_exact NaN), which near h_stop the nonlocal BVP may not find.
    """
    if model not in ("base", "nonlocal"):
        raise ValueError(f"model = {model!r}: the incline compares base or nonlocal")
    dy = depth / cells_in_layer
    bare_surface = air_depth == 0
    n_air = 0 if bare_surface else max(1, round(air_depth / dy))
    height = depth + n_air * dy
    cos_theta = 1.0 / math.sqrt(1.0 + tan_theta**2)
    sin_theta = tan_theta * cos_theta
    write_interval = end_time / 10
    values = {
        **transport_values(params, eta_air, model=model),
        **numerics.values(),
        **Output().values(),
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
        "bare_surface": bare_surface,
        "end_time": end_time,
        "write_interval": write_interval,
    }
    if bare_surface:
        # the hydrostatic pressure of the first cell under `surface_pressure`
        values["p_ref_value"] = surface_pressure + params.rho_bulk * cos_theta * (depth - dy / 2)
    render_case(["common", "incline"], case, values)
    prepare(case)
    if initial_velocity is not None or initial_shear_rate > 0:
        # Start from a sheared state: the steady flow does not depend on it
        # (above h_stop), and it spares the run the start from rest at the
        # viscosity cap.
        y0 = cell_centres(case)[:, 1]
        u0 = np.zeros((y0.size, 3))
        if initial_velocity is not None:
            u0[:, 0] = initial_velocity(np.minimum(y0, depth))
        else:
            u0[:, 0] = initial_shear_rate * np.minimum(y0, depth)
        write_internal_field(case, "U", "0", u0)
    solve(case, solver)

    y = cell_centres(case)[:, 1]
    last = latest_time(case)
    u = read_field(case, "U", last)[:, 0]
    written = times(case)
    before = read_field(case, "U", written[written.index(last) - 1])[:, 0]
    in_layer = y < depth
    if not bare_surface:
        surface_pressure = surface_pressure_of_air(tan_theta, height - depth, params)
    if reference:
        steady = fluidity.incline_velocity if model == "nonlocal" else rheology.bagnold_velocity
        u_exact = steady(y[in_layer], tan_theta, depth, params, surface_pressure=surface_pressure)
    else:
        u_exact = np.full(int(in_layer.sum()), np.nan)
    change = float(np.linalg.norm(u[in_layer] - before[in_layer]) / max(np.linalg.norm(u[in_layer]), 1e-300))
    return InclineResult(
        tan_theta=tan_theta,
        cells_in_layer=cells_in_layer,
        y=y[in_layer],
        u=u[in_layer],
        u_exact=u_exact,
        steady_change=change,
        case=case,
    )


def surface_pressure_of_air(tan_theta: float, air_depth: float, params: MuIParameters = MuIParameters()) -> float:
    """The weight of the still air above the incline's layer (g = 1)."""
    return params.rho_air * air_depth / math.sqrt(1.0 + tan_theta**2)
