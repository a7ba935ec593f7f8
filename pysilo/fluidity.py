"""The nonlocal fluidity model (docs/model.md) in plain numpy and scipy, and its
reference solutions: the two-zone closed form, the incline's
boundary-value problem and its stopping height (docs/extensions.md).

The same formulas as `openfoam/src/muIViscosity/muINonlocal.C`:

    g_l = |gd|/mu(I),   k = 1/xi^2 = min(dmu I/(I_0 A^2 d^2), 1/xi_min^2),
    k g - g'' = k g_l,  eta = min(p+/g, eta_max)

(with mu(I) = mu_s + dmu I/(I_0 + I), xi^2 = A^2 d^2 I_0/(dmu I) exactly).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_bvp

from .rheology import MuIParameters, bagnold_velocity, friction, inertial_number

#: The solver's default xi where p+ -> 0 (muINonlocalCoeffs xi_min)
XI_MIN = 1e-3


def inverse_xi_squared(
    gamma_dot: ArrayLike, p: ArrayLike, params: MuIParameters, xi_min: float = XI_MIN
) -> NDArray[np.float64]:
    """k = 1/xi^2 = dmu I/(I_0 A^2 d^2), capped at 1/xi_min^2 (|gd| bounded below)."""
    gd = np.maximum(np.asarray(gamma_dot, float), params.gamma_dot_min)
    k = params.dmu * inertial_number(gd, p, params) / (params.I_0 * (params.A * params.d) ** 2)
    return np.minimum(k, 1.0 / xi_min**2)


def local_fluidity(gamma_dot: ArrayLike, p: ArrayLike, params: MuIParameters) -> NDArray[np.float64]:
    """g_l = |gd|/mu(I), |gd| bounded below as the solver bounds it."""
    gd = np.maximum(np.asarray(gamma_dot, float), params.gamma_dot_min)
    return gd / friction(inertial_number(gd, p, params), params)


@dataclass(frozen=True)
class TwoZoneLayer:
    """A layer 0 < y < height: at rest below `joint`, sheared at `shear_rate` above,
    under a uniform `pressure`; g = 0 at y = 0 (a wall), g' = 0 at the top."""

    height: float
    joint: float
    shear_rate: float
    pressure: float


def two_zone_fluidity(
    y: ArrayLike, layer: TwoZoneLayer, params: MuIParameters, xi_min: float = XI_MIN
) -> NDArray[np.float64]:
    """Closed form of g in the two zones: cosh and sinh joined with continuous g and g'."""
    y = np.asarray(y, float)
    k_c, k_f = inverse_xi_squared([0.0, layer.shear_rate], layer.pressure, params, xi_min)
    g_c, g_f = local_fluidity([0.0, layer.shear_rate], layer.pressure, params)
    m_c, m_f = math.sqrt(k_c), math.sqrt(k_f)
    y0, h = layer.joint, layer.height
    # creeping zone: g = g_c (1 - cosh(m_c y)) + b sinh(m_c y)   (g(0) = 0)
    # flowing zone:  g = g_f + c cosh(m_f (h - y))               (g'(h) = 0)
    matrix = np.array(
        [
            [math.sinh(m_c * y0), -math.cosh(m_f * (h - y0))],
            [m_c * math.cosh(m_c * y0), m_f * math.sinh(m_f * (h - y0))],
        ]
    )
    rhs = np.array([g_f - g_c * (1 - math.cosh(m_c * y0)), g_c * m_c * math.sinh(m_c * y0)])
    b, c = np.linalg.solve(matrix, rhs)
    creeping = g_c * (1 - np.cosh(m_c * y)) + b * np.sinh(m_c * y)
    flowing = g_f + c * np.cosh(m_f * (h - y))
    return np.where(y <= y0, creeping, flowing)


@dataclass(frozen=True)
class InclineLayer:
    """The incline's stresses: tau = rho_b sin (h - y), p = p_s + rho_b cos (h - y)
    (g = 1; the air above adds pressure p_s but no shear)."""

    tan_theta: float
    params: MuIParameters
    surface_pressure: float = 0.0
    xi_min: float = XI_MIN

    def stresses(self, below_surface: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        cos_theta = 1.0 / math.sqrt(1.0 + self.tan_theta**2)
        weight = self.params.rho_bulk * cos_theta * below_surface
        return self.tan_theta * weight, self.surface_pressure + weight

    def shear_rate(self, below_surface: NDArray[np.float64], g: NDArray[np.float64]) -> NDArray[np.float64]:
        """|gd| from tau = eta |gd| with eta = min(p/g, eta_max)."""
        tau, p = self.stresses(below_surface)
        return np.maximum(tau * np.maximum(g, 0.0) / p, tau / self.params.eta_max)

    def curvature(self, below_surface: NDArray[np.float64], g: NDArray[np.float64]) -> NDArray[np.float64]:
        """g'' = k (g - g_l), k and g_l of the shear rate that g gives."""
        gd = self.shear_rate(below_surface, g)
        _, p = self.stresses(below_surface)
        k = inverse_xi_squared(gd, p, self.params, self.xi_min)
        return k * (g - local_fluidity(gd, p, self.params))

    def unit_rhs(self, x: NDArray[np.float64], state: NDArray[np.float64], depth: float) -> NDArray[np.float64]:
        """The fluidity equation on x = y/h in [0, 1] (state: g and dg/dx)."""
        g, dg = state
        return np.vstack((dg, depth**2 * self.curvature(depth * (1.0 - x), g)))

    def surface_velocity(self, x: NDArray[np.float64], g: NDArray[np.float64], depth: float) -> float:
        gd = self.shear_rate(depth * (1.0 - x), g)
        return float(depth * np.sum(0.5 * (gd[1:] + gd[:-1]) * np.diff(x)))


def _local_guess(layer: InclineLayer, depth: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """The local model's fluidity g = |gd| p/tau as a start (g = 0 at the base)."""
    y = depth * x
    tau, p = layer.stresses(depth - y)
    u = bagnold_velocity(y, layer.tan_theta, depth, layer.params, layer.surface_pressure)
    g = np.gradient(u, y) * p / np.maximum(tau, 1e-12)
    g[0] = 0.0
    return np.vstack((g, np.gradient(g, x)))


def incline_velocity(
    y: ArrayLike,
    tan_theta: float,
    depth: float,
    params: MuIParameters,
    surface_pressure: float = 0.0,
    xi_min: float = XI_MIN,
    nodes: int = 2001,
) -> NDArray[np.float64]:
    """Steady velocity of the nonlocal model on a rough incline, by solve_bvp.

    The stresses are those of the local problem (`InclineLayer`). The shear
    rate follows from g through tau = eta |gd| with eta = min(p/g, eta_max):
    |gd| = max(tau g/p, tau/eta_max). g obeys g'' = k (g - g_l) with k and g_l
    of that |gd|; g(0) = 0 at the rough base and g'(h) = 0 at the free
    surface; u = integral of |gd|. Started from the local model's profile, so
    above h_stop it finds the flowing branch.
    """
    layer = InclineLayer(tan_theta, params, surface_pressure, xi_min)
    s = np.linspace(0.0, depth, nodes)
    guess = _local_guess(layer, depth, s / depth)
    guess[1] /= depth
    solution = solve_bvp(
        lambda s, state: np.vstack((state[1], layer.curvature(depth - s, state[0]))),
        lambda left, right: np.array([left[0], right[1]]),
        s,
        guess,
        tol=1e-8,
        max_nodes=200000,
    )
    if not solution.success:
        raise RuntimeError(f"the incline's fluidity BVP did not converge: {solution.message}")
    fine = np.linspace(0.0, depth, 20 * nodes)
    gd = layer.shear_rate(depth - fine, solution.sol(fine)[0])
    u = np.concatenate(([0.0], np.cumsum(0.5 * (gd[1:] + gd[:-1]) * np.diff(fine))))
    return np.interp(np.clip(np.asarray(y, float), 0.0, depth), fine, u)


@dataclass(frozen=True)
class StoppingHeight:
    """The thinnest layer with a steady flowing state (the flowing branch's fold)."""

    tan_theta: float
    depth: float
    surface_velocity: float
    """Of the thinnest flowing layer: the speed at which a layer stops."""


def _flowing(solution, layer: InclineLayer, depth: float) -> bool:
    """Flowing, not creeping at the viscosity cap: as fast as the local model's
    layer to within an order of magnitude (the creep is 1e-3 of it)."""
    local = bagnold_velocity(depth, layer.tan_theta, depth, layer.params, layer.surface_pressure)
    return layer.surface_velocity(solution.x, solution.y[0], depth) > 0.1 * float(local)


def stopping_height(
    tan_theta: float,
    params: MuIParameters,
    surface_pressure: float,
    xi_min: float = XI_MIN,
    start_depth: float = 10.0,
    rtol: float = 1e-3,
) -> StoppingHeight:
    """h_stop(theta) of the nonlocal model: below it the steady incline has no
    flowing state, only the creep at the viscosity cap.

    The flowing branch is followed from a layer that flows towards thinner
    ones, each solve started from the last flowing state, and the depth at
    which it is lost (the branch's fold) is found by bisection to `rtol`.
    """
    if not surface_pressure > 0:
        raise ValueError(
            f"surface_pressure = {surface_pressure!r}: the problem needs a pressure > 0 on the surface "
            "(I is unbounded where p = 0); give the weight of the air above, "
            "e.g. pysilo.incline.surface_pressure_of_air(tan_theta, 5.0)"
        )
    layer = InclineLayer(tan_theta, params, surface_pressure, xi_min)

    def flowing_state(depth: float, start):
        solution = solve_bvp(
            lambda x, state: layer.unit_rhs(x, state, depth),
            lambda left, right: np.array([left[0], right[1]]),
            start[0],
            start[1],
            tol=1e-6,
            max_nodes=100000,
        )
        return solution if solution.success and _flowing(solution, layer, depth) else None

    x = np.linspace(0.0, 1.0, 401)
    thick, flowing = start_depth, None
    for _ in range(8):
        flowing = flowing_state(thick, (x, _local_guess(layer, thick, x)))
        if flowing is not None:
            break
        thick *= 2
    if flowing is None:
        raise RuntimeError(f"tan_theta={tan_theta}: no flowing layer found up to depth {thick / 2:g}")

    thin = thick
    while True:
        thin /= 2
        thinner = flowing_state(thin, (flowing.x, flowing.y))
        if thinner is None:
            break
        thick, flowing = thin, thinner
        if thick < 1e-3 * start_depth:
            raise RuntimeError(f"tan_theta={tan_theta}: the layer flows at every depth down to {thick:g}")
    while thick / thin > 1 + rtol:
        middle = math.sqrt(thick * thin)
        state = flowing_state(middle, (flowing.x, flowing.y))
        if state is None:
            thin = middle
        else:
            thick, flowing = middle, state
    return StoppingHeight(
        tan_theta=tan_theta,
        depth=thick,
        surface_velocity=layer.surface_velocity(flowing.x, flowing.y[0], thick),
    )
