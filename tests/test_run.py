"""The runner's divergence watch, failure reports and MPI runs."""

import pytest

from pysilo import case, config, post, run
from pysilo.run import DivergenceLimits, _diagnose

LIMITS = DivergenceLimits(max_courant=20.0, min_delta_t=1e-7)


@pytest.mark.parametrize(
    "line, reason",
    [
        ("smoothSolver:  Solving for Ux, Initial residual = nan, Final residual = nan, No Iterations 1000\n", "NaN"),
        ("Courant Number mean: 3.1 max: 250.4\n", "runaway Courant number 250.4"),
        ("deltaT = 3e-09\n", "time step collapsed"),
        ("--> FOAM FATAL ERROR: \n", "fatal error"),
        ("#0  Foam::sigFpe::sigHandler(int) at ??:?\n", "floating point exception"),
    ],
)
def test_divergence_signs_are_caught(line, reason):
    assert reason in _diagnose(line, LIMITS)


@pytest.mark.parametrize(
    "line",
    [
        "trapFpe: Floating point exception trapping enabled (FOAM_SIGFPE).\n",
        "Courant Number mean: 0.01 max: 0.5\n",
        "deltaT = 0.02\n",
        "smoothSolver:  Solving for Ux, Initial residual = 1e-05, Final residual = 1e-10, No Iterations 3\n",
    ],
)
def test_healthy_lines_pass(line):
    assert _diagnose(line, LIMITS) is None


SMALL = {
    "silo": {"width": 46.875, "height": 60.9375, "fill_height": 50.0},
    "insert": {"shape": "square", "top": 35.0},
    "mesh": {"cells_across": 40},
    "run": {"end_time": 12.0},
}


def test_failure_names_case_and_last_good_time(tmp_path, foam_env):
    folder = case.write_case(config.from_mapping(SMALL), tmp_path / "broken")
    # break the case: a boundary condition OpenFOAM does not know
    u = folder / "0" / "U"
    u.write_text(u.read_text().replace("type noSlip;", "type notACondition;", 1))
    with pytest.raises(run.RunError) as failure:
        run.run_case(folder, progress=False)
    assert str(folder) in str(failure.value)
    assert "last good time 0" in str(failure.value)
    assert failure.value.last_good_time == "0"


def test_two_ranks_match_serial(tmp_path, foam_env):
    serial = case.write_case(config.from_mapping(SMALL), tmp_path / "serial")
    parallel = case.write_case(config.from_mapping(SMALL), tmp_path / "parallel")
    run.run_case(serial, progress=False)
    record = run.run_case(parallel, ranks=2, progress=False)
    assert record.ranks == 2 and record.status == "completed"
    t1, m1 = post.grain_mass_history(serial, 0.6)
    t2, m2 = post.grain_mass_history(parallel, 0.6)
    assert t2[-1] == pytest.approx(12.0)
    lost_serial, lost_parallel = m1[0] - m1[-1], m2[0] - m2[-1]
    assert lost_parallel == pytest.approx(lost_serial, rel=0.02)
    assert (parallel / "12").is_dir()  # reconstructed
