"""The mu(I) rheology (docs/model.md) and its analytic checks (docs/model.md), in plain numpy.

The same formulas as `openfoam/src/muIViscosity/muILaw.H`; the tests hold the
two against each other. All quantities are in the units of docs/model.md.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .schema import key, section


@section
class MuIParameters:
    """Coefficients of the rheology (docs/model.md), in grain diameters d,
    the grains' density rho_s and g.

    phi_min, phi_grad, relaxation_strain, dilatation_bound and
    unresolved_layers are the pseudo-dilatancy's, A and g_insert the nonlocal
    model's; the base model ignores them.
    """

    mu_s: float = key(0.62, "the static friction coefficient mu_s", gt=0)
    dmu: float = key(0.48, "the friction's rise mu_2 - mu_s at large I", gt=0)
    I_0: float = key(0.6, "the inertial number I_0 at which the friction has risen by half", gt=0)
    d: float = key(1.0, "the grain diameter", gt=0)
    rho_s: float = key(1.0, "the grains' own density", gt=0)
    eta_max: float = key(1800.0, "the cap on the granular viscosity (the static zones')", gt=0)
    eta_min: float = key(0.0, "the floor of the granular viscosity", ge=0)
    gamma_dot_min: float = key(1e-8, "the least shear rate of the viscosity law", gt=0)
    phi_max: float = key(0.6, "the packing at rest (the base model's throughout)", gt=0, le=1)
    rho_air: float = key(1.7e-3, "the air's density", gt=0)
    phi_min: float = key(0.2, "dilatancy: the loosest packing, reached as I grows", gt=0)
    phi_grad: float = key(0.2, "dilatancy: the packing's fall with I, phi(I) = phi_max - phi_grad I", ge=0)
    relaxation_strain: float = key(0.1, "dilatancy: the shear strain over which the packing relaxes to phi(I)", ge=0)
    dilatation_bound: float = key(0.4, "dilatancy: the solver's bound on the dilatation rate, times |gd|", ge=0)
    unresolved_layers: float = key(
        1.0, "dilatancy: the grain layers' weight below which the pressure does not drive the packing", ge=0
    )
    A: float = key(0.5, "nonlocal: the amplitude of the cooperativity length", ge=0)
    g_insert: float = key(1e-3, "nonlocal: the fluidity fixed on an insert's surface", ge=0)

    @property
    def rho_bulk(self) -> float:
        """Bulk density of the granular phase, phi rho_s + (1 - phi) rho_air."""
        return self.phi_max * self.rho_s + (1.0 - self.phi_max) * self.rho_air


def friction(I: ArrayLike, params: MuIParameters = MuIParameters()) -> NDArray[np.float64]:
    """mu(I) = mu_s + dmu I/(I_0 + I); infinite I gives mu_s + dmu."""
    I = np.asarray(I, dtype=float)
    with np.errstate(invalid="ignore"):
        rise = np.where(np.isinf(I), 1.0, I / (params.I_0 + I))
    return params.mu_s + params.dmu * rise


def inertial_number(gamma_dot: ArrayLike, p: ArrayLike, params: MuIParameters = MuIParameters()) -> NDArray[np.float64]:
    """I = |gd| d / sqrt(p+/rho_s); p <= 0 gives an infinite I."""
    p_plus = np.maximum(np.asarray(p, dtype=float), 0.0)
    with np.errstate(divide="ignore"):
        return np.asarray(gamma_dot, dtype=float) * params.d / np.sqrt(p_plus / params.rho_s)


def viscosity(gamma_dot: ArrayLike, p: ArrayLike, params: MuIParameters = MuIParameters()) -> NDArray[np.float64]:
    """Granular dynamic viscosity eta = clip(mu(I) p+/|gd|, eta_min, eta_max)."""
    gd = np.maximum(np.asarray(gamma_dot, dtype=float), params.gamma_dot_min)
    p_plus = np.maximum(np.asarray(p, dtype=float), 0.0)
    eta = friction(inertial_number(gd, p_plus, params), params) * p_plus / gd
    return np.clip(eta, params.eta_min, params.eta_max)


def bagnold_inertial_number(tan_theta: float, params: MuIParameters = MuIParameters()) -> float:
    """The inertial number of steady flow down an incline, mu(I_t) = tan(theta)."""
    if not params.mu_s < tan_theta < params.mu_s + params.dmu:
        raise ValueError(
            f"tan_theta={tan_theta} gives no steady flow: it must lie between "
            f"mu_s={params.mu_s} and mu_s+dmu={params.mu_s + params.dmu}"
        )
    return params.I_0 * (tan_theta - params.mu_s) / (params.mu_s + params.dmu - tan_theta)


def inertial_number_of_friction(mu: ArrayLike, params: MuIParameters = MuIParameters()) -> NDArray[np.float64]:
    """The inverse of mu(I): I = I_0 (mu - mu_s)/(mu_s + dmu - mu); 0 below mu_s."""
    mu = np.asarray(mu, dtype=float)
    top = params.mu_s + params.dmu
    if np.any(mu >= top):
        raise ValueError(f"friction {mu.max()} reaches mu_s + dmu = {top}: no steady shear")
    return np.where(mu > params.mu_s, params.I_0 * (mu - params.mu_s) / (top - mu), 0.0)


def bagnold_velocity(
    y: ArrayLike,
    tan_theta: float,
    depth: float,
    params: MuIParameters = MuIParameters(),
    surface_pressure: float = 0.0,
    samples: int = 20001,
) -> NDArray[np.float64]:
    """Steady velocity u(y) of a layer of `depth` on a rough incline (y from the base).

    Bulk density rho_b = params.rho_bulk, I with rho_s, g = 1. The layer's
    own weight gives tau = rho_b sin(theta) (h - y); the pressure is
    p = p_s + rho_b cos(theta) (h - y), where p_s is the weight of the still
    air above (it adds pressure but no shear stress). So
    mu(I(y)) = tau/p = tan(theta) (h - y)/(h - y + delta), delta = p_s/(rho_b cos),
    and u = integral of I sqrt(p/rho_s)/d dy.

    With p_s = 0, mu = tan(theta) throughout and this is the model's Bagnold
    profile u = (2/3) I_t sqrt(rho_b g cos/rho_s)/d (h^1.5 - (h - y)^1.5),
    evaluated in closed form. With p_s > 0 (a layer of air, as the solver
    has it) the integral is done numerically on `samples` points; the air
    weight lowers mu slightly everywhere, and because I is about ten times as
    sensitive to mu as mu is to I, it lowers u by about 1% for 5 d of air.
    """
    y = np.asarray(y, dtype=float)
    cos_theta = 1.0 / np.sqrt(1.0 + tan_theta**2)
    weight = params.rho_bulk * cos_theta  # g = 1
    I_t = bagnold_inertial_number(tan_theta, params)
    if surface_pressure == 0.0:
        scale = (2.0 / 3.0) * I_t * np.sqrt(weight / params.rho_s) / params.d
        return scale * (depth**1.5 - np.clip(depth - y, 0.0, None) ** 1.5)

    delta = surface_pressure / weight
    s = np.linspace(0.0, depth, samples)
    below_surface = depth - s
    friction_needed = tan_theta * below_surface / (below_surface + delta)
    inertial = inertial_number_of_friction(friction_needed, params)
    shear_rate = inertial * np.sqrt(weight * (below_surface + delta) / params.rho_s) / params.d
    u = np.concatenate(([0.0], np.cumsum(0.5 * (shear_rate[1:] + shear_rate[:-1]) * np.diff(s))))
    return np.interp(np.clip(y, 0.0, depth), s, u)
