"""With Newtonian in place of muI, granularInterFoam is stock interFoam."""

import numpy as np
import solver_cases


def test_collapsing_column_matches_interFoam_to_round_off(tmp_path, foam_env):
    stock = solver_cases.collapsing_column(tmp_path / "interFoam", "interFoam")
    ours = solver_cases.collapsing_column(tmp_path / "granularInterFoam", "granularInterFoam")
    # the column has moved: the comparison is not between two resting states
    assert np.abs(stock["U"]).max() > 0.5
    for name, reference in stock.items():
        scale = max(np.abs(reference).max(), 1e-300)
        assert np.abs(ours[name] - reference).max() <= 1e-12 * scale, name
