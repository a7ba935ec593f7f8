"""The runner's divergence watch, failure reports and MPI runs."""

from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFile
from solver_cases import NARROW_SILO

from pysilo import case, config, post, run, watches
from pysilo.watches import DivergenceLimits, diagnose

LIMITS = DivergenceLimits(max_courant=20.0, min_delta_t=1e-7)


@pytest.mark.parametrize(
    "line, reason",
    [
        ("smoothSolver:  Solving for Ux, Initial residual = nan, Final residual = nan, No Iterations 1000\n", "NaN"),
        ("Courant Number mean: 3.1 max: 250.4\n", "runaway Courant number 250.4"),
        ("deltaT = 3e-09\n", "time step collapsed"),
        ("#0  Foam::sigFpe::sigHandler(int) at ??:?\n", "floating point exception"),
    ],
)
def test_divergence_signs_are_caught(line, reason):
    assert reason in diagnose(line, LIMITS)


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
    assert diagnose(line, LIMITS) is None


def test_collapse_is_judged_against_the_case_max_delta_t(tmp_path):
    # a dilatant case (max dt 0.005) ran on at 1.7e-7 without reaching 1e-7
    (tmp_path / "system").mkdir()
    (tmp_path / "system" / "controlDict").write_text("endTime 80;\nmaxDeltaT       0.005;\n")
    limits = watches.limits_for(tmp_path)
    assert limits.min_delta_t == pytest.approx(5e-7)
    assert "time step collapsed to 1.73e-07" in diagnose("deltaT = 1.73e-07\n", limits)
    assert diagnose("deltaT = 1e-05\n", limits) is None
    (tmp_path / "system" / "controlDict").write_text("endTime 80;\n")
    assert watches.limits_for(tmp_path).min_delta_t == DivergenceLimits().min_delta_t


SMALL = {
    "silo": dict(NARROW_SILO),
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
    message = str(failure.value)
    assert str(folder) in message
    assert "last good time 0" in message
    assert failure.value.last_good_time == "0"
    # OpenFOAM's own reason, read to the end of its message
    assert "stopped with an OpenFOAM error at t = 0" in message
    assert "Unknown patchField type notACondition" in message


def test_a_broken_dictionary_reports_openfoams_reason(tmp_path, foam_env):
    folder = case.write_case(config.from_mapping(SMALL), tmp_path / "broken")
    properties = folder / "constant" / "transportProperties"
    text = properties.read_text()
    assert "transportModel  muI;" in text
    properties.write_text(text.replace("transportModel  muI;", "transportModel  muIWithATypo;", 1))
    with pytest.raises(run.RunError) as failure:
        run.run_case(folder, progress=False)
    message = str(failure.value)
    assert "Unknown viscosityModel type muIWithATypo" in message, message
    assert "diverged" not in message


def test_a_silent_solver_is_stopped_as_hung(tmp_path, foam_env):
    folder = case.write_case(config.from_mapping(SMALL), tmp_path / "hangs")
    silent = tmp_path / "silentFoam"
    silent.write_text("#!/bin/sh\necho 'Time = 0.02'\nexec sleep 60\n")
    silent.chmod(0o755)
    limits = DivergenceLimits(hang_timeout=2.0)
    with pytest.raises(run.RunError, match=r"wrote nothing for 2 s at t = 0.02 and was stopped as hung"):
        run.run_case(folder, progress=False, solver=str(silent), limits=limits)


@pytest.mark.slow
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


@pytest.mark.slow
def test_run_stops_once_q_has_converged(tmp_path, foam_env):
    # uniform: with the default orifice boxes, which cover most of this
    # narrow silo, its rate never holds steady (run to 70, the fit finds a
    # window only from t = 40); uniform, Q is steady from t = 5 to 58 and the
    # stop at t = 35 is within 0.25% of the run to the end (half domain and full)
    narrow = {
        "silo": dict(NARROW_SILO),
        "insert": {"shape": "none"},
        "mesh": {"cells_across": 40, "orifice_refinement": 0},
        "run": {"end_time": 70.0},
    }
    full = case.write_case(config.from_mapping(narrow), tmp_path / "full")
    run.run_case(full, progress=False)
    q_full = post.post_process(full).flow_rate.Q

    tolerance = 0.01
    settings = {**narrow, "run": {**narrow["run"], "stop_tolerance": tolerance}}
    folder = case.write_case(config.from_mapping(settings), tmp_path / "auto")
    watch = watches.convergence_watch(folder, config.load(folder / case.CONFIG_NAME))
    record = run.run_case(folder, progress=False, stop_when=watch)
    assert record.status == "converged"
    assert record.reached_time < 0.8 * 70.0
    q_auto = post.post_process(folder, record).flow_rate.Q
    print(
        f"auto-stop at t = {record.reached_time:.1f} of 70 ({record.steps} steps): "
        f"Q {q_auto:.4f} against {q_full:.4f} run to the end ({q_auto / q_full - 1:+.2%})"
    )
    assert q_auto == pytest.approx(q_full, rel=2 * tolerance)


def test_convergence_watch_needs_a_window_and_two_agreeing_fits(tmp_path):
    table = tmp_path / "postProcessing" / "grainVolume" / "0"
    table.mkdir(parents=True)
    t = np.linspace(0.0, 60.0, 601)
    volume = 1000.0 - 25.0 * np.clip(t - 5.0, 0.0, None)  # steady from t = 5
    watch = watches.ConvergenceWatch(tmp_path, rho_granular=1.0, phi_rho_s=1.0, tolerance=0.01)
    answers = {}
    for s in np.arange(5.0, 61.0, 5.0):  # the table as the run has written it by t = s
        upto = t <= s
        np.savetxt(table / "volFieldValue.dat", np.column_stack((t[upto], volume[upto])))
        answers[float(s)] = watch(float(s))
    # no answer before the fit's window (from t = 5.9, after the onset) spans
    # 20 time units, at t = 30; then one more check for two fits to agree
    assert not any(answers[s] for s in (5.0, 10.0, 15.0, 20.0, 25.0, 30.0))
    assert answers[35.0] and answers[60.0]
    assert watch.history[-1][1] == pytest.approx(25.0, rel=1e-6)


def test_convergence_watch_waits_out_a_spin_up(tmp_path):
    # a run with a spin-up to t = 15: at the switch no sample is yet after it
    table = tmp_path / "postProcessing" / "grainVolume" / "0"
    table.mkdir(parents=True)
    t = np.linspace(0.0, 60.0, 601)
    volume = 1000.0 - 10.0 * np.clip(t - 5.0, 0.0, None)
    watch = watches.ConvergenceWatch(
        tmp_path, rho_granular=1.0, phi_rho_s=1.0, tolerance=0.01, after=15.0, check_every=0.0
    )
    answers = {}
    for s in (15.0, 15.3, 20.0, 35.0, 40.0, 45.0):
        upto = t <= s
        np.savetxt(table / "volFieldValue.dat", np.column_stack((t[upto], volume[upto])))
        answers[s] = watch(s)
    assert not any(answers[s] for s in (15.0, 15.3, 20.0, 35.0))  # the window after t = 15 is too short
    assert answers[45.0]
    with pytest.raises(post.PostError, match="only 1 samples of the grain mass after t = 15"):
        post.flow_rate(t[t <= 15.0], volume[t <= 15.0], 1.0, after=15.0)


def test_a_fast_silo_whose_rate_dips_before_the_end_is_fitted_on_its_plateau():
    # a 28.1-d orifice's rate (docs/accuracy.md), simplified: up to 170 by t = 30,
    # held to t = 55, a dip to 95 and back to 150 from t = 60 to 75
    t = np.linspace(0.0, 76.0, 1521)
    rate = np.interp(t, [0, 30, 55, 62, 66, 75, 76], [0, 170, 170, 140, 95, 150, 150])
    mass = 20000.0 - np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))))
    with pytest.raises(post.PostError, match="no steady window"):
        post.flow_rate(t, mass, 1.0, max_drained=1.0)
    q = post.flow_rate(t, mass, 1.0, max_drained=1.0, longest_plateau=True)
    assert q.Q == pytest.approx(170.0, rel=0.01)
    assert 25.0 < q.window[0] < 32.0 and 54.0 < q.window[1] < 59.0
    # where the usual window exists it is the one taken
    steady = 20000.0 - 100.0 * np.clip(t - 10.0, 0.0, None) - 50.0 * np.clip(t, None, 10.0) ** 2 / 10.0
    assert post.flow_rate(t, steady, 1.0, max_drained=1.0, longest_plateau=True) == post.flow_rate(
        t, steady, 1.0, max_drained=1.0
    )


def _mass_from_rate(t, rate, start=1.0e5):
    return start - np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))))


def test_a_start_up_overshoot_inside_the_band_is_left_out_of_the_fit(tmp_path):
    # a cylinder's start-up (docs/accuracy.md): up to 177 by t = 15, 7% over
    # the plateau of 165.5 that it reaches by t = 25, all inside the 10% band
    t = np.linspace(0.0, 60.0, 3001)
    rate = np.interp(t, [0, 5, 12, 15, 20, 25, 60], [0, 150, 172, 177, 169, 165.5, 165.5])
    mass = _mass_from_rate(t, rate)
    for end in (35.0, 40.0, 60.0):
        upto = t <= end
        q = post.flow_rate(t[upto], mass[upto], 1.0)
        assert q.Q == pytest.approx(165.5, rel=0.003)
        assert q.window[0] > 19.0
    # kept whole, the band's window would put Q 0.9% high at t = 40
    upto = t <= 40.0
    kept = post.flow_rate(t[upto], mass[upto], 1.0, settled=1.0)
    assert kept.window[0] < 6.0 and kept.Q > 1.008 * 165.5
    # after a spin-up (here to t = 2) the head is cut on either side
    assert post.flow_rate(t[upto], mass[upto], 1.0, after=2.0).window[0] > 19.0
    # and the automatic stop, which such a head kept from agreeing, stops
    # once the rate has been in the band, overshoot and all, for 20 time units
    table = tmp_path / "postProcessing" / "grainVolume" / "0"
    table.mkdir(parents=True)
    watch = watches.ConvergenceWatch(tmp_path, rho_granular=1.0, phi_rho_s=1.0, tolerance=0.01, check_every=0.0)
    stops = []
    for s in np.arange(30.0, 61.0, 5.0):
        upto = t <= s
        np.savetxt(table / "volFieldValue.dat", np.column_stack((t[upto], mass[upto])))
        stops.append(watch(float(s)))
    assert stops[:3] == [False, False, True]  # t = 30 to 40
    assert watch.history[-1][1] == pytest.approx(165.5, rel=0.002)


def _noisy_window_starts(seed: int, start: float, span: float, noise: float, after: float = 0.0) -> np.ndarray:
    """Where Q's window starts on 50 rates of 100 with `noise` (relative) at
    knots 0.5 apart, over `span` time units from `start`."""
    rng = np.random.default_rng(seed)
    t = np.linspace(start, start + span, int(round(span * 100)) + 1)
    knots = np.arange(start, start + span + 0.5, 0.5)
    starts = []
    for _ in range(50):
        rate = np.interp(t, knots, 100.0 * (1.0 + noise * rng.standard_normal(len(knots))))
        starts.append(post.flow_rate(t, _mass_from_rate(t, rate), 1.0, after=after).window[0])
    return np.array(starts)


def test_noise_or_an_approach_from_below_leaves_the_window_whole():
    starts = _noisy_window_starts(7, 0.0, 40.0, 0.02)
    t = np.linspace(0.0, 40.0, 4001)
    # the noise's own minimum may cut a head now and then, without bias
    assert np.median(starts) < 1.0 and np.mean(starts > 5.0) <= 0.1
    # a rise that reaches its plateau inside the band: the band's window
    rate = np.interp(t, [0.0, 6.0, 20.0, 40.0], [0.0, 95.0, 100.0, 100.0])
    q = post.flow_rate(t, _mass_from_rate(t, rate), 1.0)
    assert q.window[0] < 6.0
    assert q == post.flow_rate(t, _mass_from_rate(t, rate), 1.0, settled=1.0)


def _watch_stops(tmp_path, t, mass, after, ends):
    table = tmp_path / "postProcessing" / "grainVolume" / "0"
    table.mkdir(parents=True, exist_ok=True)
    watch = watches.ConvergenceWatch(tmp_path, rho_granular=1.0, phi_rho_s=1.0, tolerance=0.01, after=after)
    for end in ends:
        upto = t <= end
        np.savetxt(table / "volFieldValue.dat", np.column_stack((t[upto], mass[upto])))
        if watch(float(end)):
            return float(end), watch
    return None, watch


@pytest.mark.parametrize("approach", [-2.5, +1.5])
def test_after_a_spin_up_the_switch_transient_is_left_out_from_either_side(tmp_path, approach):
    # the default diamond after a spin-up to t = 15: the nonlocal rate comes
    # to its plateau from 2.5% below, both's from 1.5% above, decaying over
    # 2 to 3 time units, inside the 10% band (docs/configuration.md, "Post")
    t = np.linspace(0.0, 70.0, 7001)
    plateau = 100.0
    rate = np.where(t < 15.0, 130.0, plateau * (1.0 + 0.01 * approach * np.exp(-(t - 15.0) / 2.5)))
    mass = _mass_from_rate(t, rate, start=1.0e6)
    upto = t <= 30.0
    q = post.flow_rate(t[upto], mass[upto], 1.0, after=15.0)
    assert q.overshoot is not None and q.overshoot[0] < 16.0 < 17.0 < q.window[0] < 21.0
    assert q.Q == pytest.approx(plateau, rel=1e-3)
    kept = post.flow_rate(t[upto], mass[upto], 1.0, after=15.0, switch_settled=1.0)
    assert kept.overshoot is None and abs(kept.Q - plateau) > 1.7 * abs(q.Q - plateau)
    # the automatic stop waits for a 5-unit window after the transient, not
    # 20 from the switch: it stops at t = 30 rather than 40 to 45
    stop, watch = _watch_stops(tmp_path, t, mass, 15.0, np.arange(20.0, 71.0, 5.0))
    assert stop == 30.0 and watch.history[-1][1] == pytest.approx(plateau, rel=1e-3)


def test_after_a_spin_up_noise_leaves_the_window_whole():
    starts = _noisy_window_starts(11, 15.0, 30.0, 0.005, after=15.0)
    assert np.median(starts) < 16.0 and np.mean(starts > 20.0) <= 0.1


def test_ranks_follow_the_mesh():
    # one rank per CELLS_PER_RANK cells (measured: 1.49 on 2 ranks at the
    # default mesh's 11315 cells), up to the cores; serial with a spin-up
    assert run.ranks_for(11315, cores=2) == 2
    assert run.ranks_for(1200, cores=2) == 1  # the narrow silo of the tests
    assert run.ranks_for(90000, cores=2) == 2
    assert run.ranks_for(90000, cores=8) == 8
    assert run.ranks_for(11315, cores=1) == 1
    assert run.ranks_for(90000, spin_up=True, cores=8) == 1


def test_cell_count_reads_the_mesh(tmp_path, foam_env):
    from pysilo.fields import cell_count, cell_volumes

    narrow = {"silo": dict(NARROW_SILO), "insert": {"shape": "none"}, "mesh": {"cells_across": 40}}
    folder = case.write_case(config.from_mapping(narrow), tmp_path / "case")
    assert cell_count(folder) == cell_volumes(folder).size > 0


def test_a_resumed_run_keeps_the_longer_time_names_openfoam_wrote(tmp_path):
    # OpenFOAM raised timePrecision from 8 to 10 during a spin-up with fine
    # steps and wrote 22.82352941; at 8 digits the restart looked for 22.823529
    (tmp_path / "system").mkdir()
    control = tmp_path / "system" / "controlDict"
    control.write_text("FoamFile { version 2.0; class dictionary; object controlDict; }\ntimePrecision 8;\n")
    case.keep_time_name(tmp_path, "20")
    assert FoamFile(control)["timePrecision"] == 8
    case.keep_time_name(tmp_path, "22.82352941")
    assert FoamFile(control)["timePrecision"] == 10


def test_a_run_error_survives_the_trip_back_from_a_worker():
    import pickle

    error = run.RunError("the solver diverged at t = 1.2", Path("/tmp/case"), "1")
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) and again.case == Path("/tmp/case") and again.last_good_time == "1"
