"""The muI viscosity model inside OpenFOAM, on plane shear where I is known."""

import numpy as np
import pytest
import solver_cases

from pysilo import rheology
from pysilo.rheology import MuIParameters

P = MuIParameters()


@pytest.mark.parametrize(
    "shear_rate, pressure, expected_mu",
    [
        (0.6, 1.0, 0.62 + 0.24),  # I = I_0: mu_s + dmu/2
        (1.2, 4.0, 0.62 + 0.24),  # the same I at another pressure: I scales with 1/sqrt(p)
        (60.0, 1.0, 0.62 + 0.48 * 60 / 60.6),  # I = 60: close to mu_s + dmu
        (0.006, 1.0, 0.62 + 0.48 * 0.006 / 0.606),  # I = 0.006: close to mu_s
    ],
)
def test_viscosity_follows_the_friction_law(case_dir, shear_rate, pressure, expected_mu):
    result = solver_cases.plane_shear(case_dir, shear_rate, pressure)
    assert result.p == pytest.approx(pressure, rel=1e-9)
    assert result.gamma_dot == pytest.approx(shear_rate, rel=1e-6)
    # eta = mu(I) p / gd, to the solver's round-off
    assert result.eta == pytest.approx(expected_mu * pressure / shear_rate, rel=1e-9)
    assert result.eta == pytest.approx(rheology.viscosity(result.gamma_dot, result.p), rel=1e-6)


def test_viscosity_cap(case_dir):
    # gd = 1e-4 at p = 1: mu p / gd = 6200, above eta_max = 1800
    result = solver_cases.plane_shear(case_dir, 1e-4, 1.0)
    assert result.eta == pytest.approx(np.full_like(result.eta, P.eta_max), rel=1e-12)


def test_library_works_with_stock_interFoam(tmp_path, foam_env):
    own = solver_cases.plane_shear(tmp_path / "own", 0.6, 1.0)
    stock = solver_cases.plane_shear(
        tmp_path / "stock", 0.6, 1.0, solver="interFoam", libs=(str(foam_env.viscosity_library),)
    )
    assert stock.eta == pytest.approx(own.eta, rel=1e-12)
