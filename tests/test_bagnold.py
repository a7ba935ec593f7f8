"""Steady flow down a rough incline against the Bagnold profile (docs/model.md).

A 20 d layer under 5 d of still air, periodic along the slope. The analytic
profile includes the air's weight on the surface (see
pysilo.rheology.bagnold_velocity); 2% relative L2 is the issue's tolerance.
"""

import pytest
import solver_cases


@pytest.mark.parametrize("tan_theta", [0.7, pytest.param(0.8, marks=pytest.mark.slow)])
def test_profile_matches_and_converges(tmp_path, foam_env, tan_theta):
    coarse = solver_cases.incline(tmp_path / "coarse", tan_theta, cells_in_layer=10)
    fine = solver_cases.incline(tmp_path / "fine", tan_theta, cells_in_layer=20)
    for result in (coarse, fine):
        # steady: the profile moved by less than 0.1% over the last 200 time units
        assert result.steady_change < 1e-3
    print(f"tan(theta)={tan_theta}: L2 error {coarse.l2_error:.4f} (10 cells), {fine.l2_error:.4f} (20 cells)")
    assert fine.l2_error < 0.02
    assert fine.l2_error < 0.7 * coarse.l2_error
