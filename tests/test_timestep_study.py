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
    assert timestep_study.bin_spread(t, steady, (0.0, 40.0)) == pytest.approx(0.0, abs=1e-12)
    # a rate of 11.4 (1 + 0.03 sin(2 pi t / 5)): each 2.5-unit bin's mean rate
    # is 11.4 (1 +- 0.03 (2/pi) ...) over a half period, so the range is 0.12/pi
    # of the mean when the bins line up with the half periods
    amplitude, period = 0.03, 5.0
    oscillating = 1000.0 - 11.4 * (t - amplitude * period / (2 * np.pi) * np.cos(2 * np.pi * t / period))
    # over the second half of the window, 20 to 40, and not the start-up before it
    oscillating[t < 20.0] += 50.0 * np.sin(t[t < 20.0])
    spread = timestep_study.bin_spread(t, oscillating, (0.0, 40.0))
    assert spread == pytest.approx(4 * amplitude / np.pi, rel=1e-3)
    # a window shorter than two bins has no spread
    assert np.isnan(timestep_study.bin_spread(t, steady, (15.0, 23.0)))


def test_the_outflow_oscillation_is_the_relative_standard_deviation_over_the_windows_second_half():
    t = np.linspace(0.0, 40.0, 4001)
    flux = 11.4 * (1 + 0.03 * np.sin(2 * np.pi * t / 1.2))
    flux[t < 20.0] = 0.0  # the first half is left out
    flow = np.column_stack([t, flux])
    # a sine's standard deviation is its amplitude over sqrt(2)
    assert timestep_study.outflow_oscillation(flow, (0.0, 40.0)) == pytest.approx(0.03 / np.sqrt(2), rel=0.02)
    assert timestep_study.outflow_oscillation(np.column_stack([t, np.full_like(t, 5.0)]), (0.0, 40.0)) == 0.0
