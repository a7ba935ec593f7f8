"""The pressure-velocity coupling of silo runs (docs/solver.md): Q does not
move when the step is halved; the momentum predictor jams the discharge at
the default step, and with its step bounded by the viscous number it
completes with the same Q."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import solver_cases
from solver_cases import NARROW_SILO

from pysilo import post
from pysilo.numerics import SILO_NUMERICS
from pysilo.rheology import MuIParameters

# about 4 minutes in all: the slow suite's (./Alltest -m slow)
pytestmark = pytest.mark.slow

# 46.875 d wide: the reference orifice on 8 cells at 40 across, seconds per run
NARROW = dict(NARROW_SILO, cells_across=40)
PARAMS = MuIParameters()


def discharge(tmp_path_factory, name: str, end_time: float = 25.0, **numerics) -> solver_cases.SiloBoxResult:
    case = tmp_path_factory.mktemp(name) / "case"
    return solver_cases.silo_box(
        case, **NARROW, end_time=end_time, numerics=dataclasses.replace(SILO_NUMERICS, **numerics)
    )


def rate(result: solver_cases.SiloBoxResult) -> post.FlowRate:
    return post.flow_rate(result.time, result.grain_mass, PARAMS.phi_max * PARAMS.rho_s)


def assert_bounded(result: solver_cases.SiloBoxResult) -> None:
    assert result.finite
    assert -1e-6 <= result.alpha_min and result.alpha_max <= 1 + 1e-5
    assert abs(result.mass_balance_error) <= 0.01


@pytest.fixture(scope="module")
def default_run(tmp_path_factory, foam_env):
    return discharge(tmp_path_factory, "default")


def test_halving_the_step_moves_q_by_under_one_percent(default_run, tmp_path_factory):
    half_step = discharge(tmp_path_factory, "half-step", max_delta_t=SILO_NUMERICS.max_delta_t / 2)
    q, q_half = rate(default_run).Q, rate(half_step).Q
    print(
        f"\nQ at max dt {SILO_NUMERICS.max_delta_t:g}: {q:.4f}; at half of it: {q_half:.4f}; "
        f"difference {(q - q_half) / q_half:+.3%}"
    )
    assert_bounded(default_run)
    assert_bounded(half_step)
    assert abs(q - q_half) <= 0.01 * q_half


def test_momentum_predictor_jams_the_discharge_without_a_bound(default_run, tmp_path_factory):
    # at max dt 0.02 (viscous number about 260 under the cap) the predictor's
    # implicit mu(I) stress holds the silo in a creep at the viscosity cap
    jammed = discharge(tmp_path_factory, "unbounded", end_time=15.0, momentum_predictor=True, consistent=False)
    assert jammed.finite
    at = np.searchsorted(default_run.time, 15.0)
    drained_default = default_run.grain_mass[0] - default_run.grain_mass[at]
    drained_jammed = jammed.grain_mass[0] - jammed.grain_mass[-1]
    print(
        f"\ndrained by t = 15: predictor {drained_jammed:.1f}, default {drained_default:.1f}; "
        f"mass balance error of the jammed run {jammed.mass_balance_error:+.2%}"
    )
    assert drained_jammed < 0.3 * drained_default


def test_momentum_predictor_with_a_viscous_number_bound_completes_with_the_same_q(default_run, tmp_path_factory):
    bounded = discharge(tmp_path_factory, "bounded", momentum_predictor=True, consistent=False, max_viscous_number=40.0)
    q, q_bounded = rate(default_run).Q, rate(bounded).Q
    steps = len(bounded.time) - 1
    print(
        f"\npredictor on, viscous number <= 40: Q {q_bounded:.4f} in {steps} steps; "
        f"default: Q {q:.4f} in {len(default_run.time) - 1} steps"
    )
    assert_bounded(bounded)
    assert abs(q_bounded - q) <= 0.02 * q
    assert steps > 3 * (len(default_run.time) - 1)  # the bound, not max_delta_t, set the step
