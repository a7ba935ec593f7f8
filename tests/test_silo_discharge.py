"""A short, coarse silo discharge without insert (hand-written blockMesh case)."""

import numpy as np
import solver_cases
from solver_cases import NARROW_SILO


def test_silo_drains_with_bounded_fields(case_dir):
    # a narrow silo with the reference orifice on 8 cells (dx = 150/128)
    result = solver_cases.silo_box(case_dir, **NARROW_SILO, cells_across=40, end_time=30.0)
    assert result.finite
    assert -1e-6 <= result.alpha_min and result.alpha_max <= 1 + 1e-5
    lost = result.grain_mass[0] - result.grain_mass[-1]
    assert lost > 0.1 * result.grain_mass[0]  # a tenth of the fill has left
    # what left the silo went out through the orifice: mass balance within 1%
    drained = np.trapezoid(result.outflow, result.time)
    np.testing.assert_allclose(drained, lost, rtol=0.01)
