"""The nonlocal fluidity model (docs/model.md) in plain numpy and scipy, and its
reference solutions: the two-zone closed form and the incline's
boundary-value problem (docs/model.md).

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

    The stresses are those of the local problem (the layer's weight; the air
    adds pressure p_s on top but no shear): tau = rho_b sin (h - y),
    p = p_s + rho_b cos (h - y). The shear rate follows from g through
    tau = eta |gd| with eta = min(p/g, eta_max): |gd| = max(tau g/p, tau/eta_max).
    g obeys g'' = k (g - g_l) with k and g_l of that |gd|; g(0) = 0 at the
    rough base and g'(h) = 0 at the free surface; u = integral of |gd|.
    """
    cos_theta = 1.0 / math.sqrt(1.0 + tan_theta**2)
    sin_theta = tan_theta * cos_theta
    rho = params.rho_bulk

    def stresses(s):
        tau = rho * sin_theta * (depth - s)
        p = surface_pressure + rho * cos_theta * (depth - s)
        return tau, p

    def shear_rate(s, g):
        tau, p = stresses(s)
        return np.maximum(tau * np.maximum(g, 0.0) / p, tau / params.eta_max)

    def rhs(s, state):
        g, dg = state
        gd = shear_rate(s, g)
        _, p = stresses(s)
        k = inverse_xi_squared(gd, p, params, xi_min)
        return np.vstack((dg, k * (g - local_fluidity(gd, p, params))))

    def boundary(left, right):
        return np.array([left[0], right[1]])

    s = np.linspace(0.0, depth, nodes)
    _, p = stresses(s)
    tau, _ = stresses(s)
    # the local profile's shear rate as a start
    u_local = bagnold_velocity(s, tan_theta, depth, params, surface_pressure)
    guess_g = np.gradient(u_local, s) * p / np.maximum(tau, 1e-12)
    guess_g[0] = 0.0
    guess = np.vstack((guess_g, np.gradient(guess_g, s)))
    solution = solve_bvp(rhs, boundary, s, guess, tol=1e-8, max_nodes=200000)
    if not solution.success:
        raise RuntimeError(f"the incline's fluidity BVP did not converge: {solution.message}")
    fine = np.linspace(0.0, depth, 20 * nodes)
    gd = shear_rate(fine, solution.sol(fine)[0])
    u = np.concatenate(([0.0], np.cumsum(0.5 * (gd[1:] + gd[:-1]) * np.diff(fine))))
    return np.interp(np.clip(np.asarray(y, float), 0.0, depth), fine, u)
