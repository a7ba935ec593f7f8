"""The time-step benchmark's own arithmetic (benchmarks/timestep_study.py)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parent.parent / "benchmarks" / "timestep_study.py"
_SPEC = importlib.util.spec_from_file_location("timestep_study", _PATH)
timestep_study = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(timestep_study)


def test_the_bin_spread_is_zero_for_a_steady_drain_and_the_oscillation_range_otherwise():
    t = np.linspace(10.0, 40.0, 3001)
    steady = 1000.0 - 11.4 * t
    assert timestep_study.bin_spread(t, steady, (15.0, 40.0)) == pytest.approx(0.0, abs=1e-12)
    # a rate of 11.4 (1 + 0.03 sin(2 pi t / 5)): each 2.5-unit bin's mean rate
    # is 11.4 (1 +- 0.03 (2/pi) ...) over a half period, so the range is 0.12/pi
    # of the mean when the bins line up with the half periods
    amplitude, period = 0.03, 5.0
    oscillating = 1000.0 - 11.4 * (t - amplitude * period / (2 * np.pi) * np.cos(2 * np.pi * t / period))
    spread = timestep_study.bin_spread(t, oscillating, (15.0, 40.0))
    assert spread == pytest.approx(4 * amplitude / np.pi, rel=1e-3)
    # a window shorter than two bins has no spread
    assert np.isnan(timestep_study.bin_spread(t, steady, (15.0, 19.0)))
