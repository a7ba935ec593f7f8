"""The mu(I) law and the incline solution in plain numpy (docs/model.md)."""

import math

import numpy as np
import pytest

from pysilo import rheology
from pysilo.rheology import MuIParameters

P = MuIParameters()


def test_friction_law_limits_and_midpoint():
    # mu(0) = mu_s, mu(inf) = mu_s + dmu, mu(I_0) = mu_s + dmu/2
    assert rheology.friction(0.0) == pytest.approx(0.62, abs=1e-15)
    assert rheology.friction(np.inf) == pytest.approx(1.10, abs=1e-15)
    assert rheology.friction(0.6) == pytest.approx(0.62 + 0.24, abs=1e-15)
    # friction rises with I (the source paper's typo would make it fall)
    mus = rheology.friction(np.logspace(-4, 3, 50))
    assert np.all(np.diff(mus) > 0)


def test_viscosity_cap_and_zero_pressure():
    # tiny shear at p = 1: mu_s p/gd far above eta_max, so capped
    assert rheology.viscosity(1e-6, 1.0) == pytest.approx(1800.0)
    # p <= 0: no friction stress at all
    assert rheology.viscosity(1.0, -3.0) == 0.0
    # below the cap: eta = mu(I) p / gd with I = gd d / sqrt(p / rho_s)
    gd, p = 2.0, 4.0
    I = gd / math.sqrt(p)
    assert rheology.viscosity(gd, p) == pytest.approx((0.62 + 0.48 * I / (0.6 + I)) * p / gd)


def test_inverse_friction_law():
    I = np.array([0.0, 0.01, 0.3, 2.0])
    assert rheology.inertial_number_of_friction(rheology.friction(I)) == pytest.approx(I, rel=1e-12)
    assert rheology.inertial_number_of_friction(0.5) == 0.0  # below mu_s: static


def test_bagnold_closed_form_against_integral():
    # with a vanishing air weight the numerical integral meets the model's closed form
    y = np.linspace(0, 20, 41)
    closed = rheology.bagnold_velocity(y, 0.7, 20.0)
    integral = rheology.bagnold_velocity(y, 0.7, 20.0, surface_pressure=1e-12)
    assert integral == pytest.approx(closed, rel=1e-6, abs=1e-9)
    # The reference numbers: I_t = I_0 (tan - mu_s)/(mu_s + dmu - tan)
    assert rheology.bagnold_inertial_number(0.7) == pytest.approx(0.12)
    cos = 1 / math.sqrt(1 + 0.49)
    u_surface = (2 / 3) * 0.12 * math.sqrt(P.rho_bulk * cos) * 20**1.5
    assert closed[-1] == pytest.approx(u_surface, rel=1e-12)


def test_bagnold_rejects_angles_without_steady_flow():
    with pytest.raises(ValueError, match="tan_theta=0.5"):
        rheology.bagnold_inertial_number(0.5)
    with pytest.raises(ValueError, match="tan_theta=1.2"):
        rheology.bagnold_inertial_number(1.2)
