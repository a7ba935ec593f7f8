"""Pseudo-dilatancy in granularInterFoam (docs/model.md): its parameters checked,
the base model recovered with phi_grad = 0, the grains' mass conserved over
a discharge, a coarse silo's Q against the base model's (printed, not
asserted: it rests on the relaxation strain, docs/extensions.md), and the
dilatation bound's default against the unbounded model."""

import dataclasses

import numpy as np
import pytest
import solver_cases
from foamlib import FoamFile
from solver_cases import NARROW_SILO

from pysilo import case, config, post, rheology, run
from pysilo import spin_up as spin_up_module
from pysilo.fields import latest_time, read_field, times
from pysilo.numerics import SILO_NUMERICS, silo_numerics
from pysilo.rheology import MuIParameters

NARROW_BOX = dict(NARROW_SILO, cells_across=40)


@pytest.mark.parametrize(
    "name, value, allowed",
    [("relaxation_strain", -0.1, ">= 0"), ("dilatation_bound", -1.0, ">= 0"), ("unresolved_layers", -1.0, ">= 0")],
)
def test_dilatancy_parameters_are_checked(name, value, allowed):
    with pytest.raises(config.ConfigError, match=f"rheology.{name} = {value!r} must be a number {allowed}"):
        config.from_mapping({"run": {"model": "dilatancy"}, "rheology": {name: value}})


def test_phi_grad_zero_reproduces_the_base_model(tmp_path, foam_env):
    # eight steps, as for A = 0: round-off grows by about 1.5 per step at the onset.
    # Every pressure solve goes to the absolute tolerance: a solve stopped at a
    # relative one ends where the two paths' round-off puts its residual, and
    # the fields then differ by the solver's tolerance rather than round-off
    numerics = dataclasses.replace(SILO_NUMERICS, pressure_rel_tol=0.0)
    fields = {}
    for model, params in (("base", MuIParameters()), ("dilatancy", MuIParameters(phi_grad=0.0))):
        result = solver_cases.silo_box(
            tmp_path / model,
            **NARROW_BOX,
            end_time=0.02,
            write_interval=0.0199,
            params=params,
            model=model,
            numerics=numerics,
        )
        last = latest_time(result.case)
        fields[model] = {name: read_field(result.case, name, last) for name in ("U", "p", "alpha.granular")}
    np.testing.assert_allclose(read_field(tmp_path / "dilatancy", "packing", last), 0.6, rtol=1e-9)
    for name, base in fields["base"].items():
        difference = np.abs(fields["dilatancy"][name] - base).max() / np.abs(base).max()
        # round-off, grown over the eight steps (1.7e-9 in U with SIMPLEC)
        assert difference < 1e-8, (name, difference)


def _assert_bounded(case):
    """The packing within [phi_min, phi_max] and alpha within [0, 1], everywhere, at every written time."""
    written = times(case)[1:]
    assert len(written) >= 5
    for t in written:
        packing = read_field(case, "packing", t)
        alpha = read_field(case, "alpha.granular", t)
        assert packing.min() >= 0.2 - 1e-12 and packing.max() <= 0.6 + 1e-12, t
        # alpha above 1 would pack the grains beyond phi_max
        assert alpha.min() >= -1e-6 and alpha.max() <= 1 + 1e-6, (t, alpha.min(), alpha.max())


def test_grain_mass_lost_is_what_left_through_the_orifice(tmp_path, foam_env):
    # the narrow silo from rest to t = 15, a tenth of its grains out
    result = solver_cases.silo_box(
        tmp_path / "case", **NARROW_BOX, end_time=15.0, model="dilatancy", numerics=silo_numerics("dilatancy")
    )
    assert result.finite
    lost, out = result.lost, result.drained
    print(f"\ngrain mass lost {lost:.4f}, out through the orifice {out:.4f}, relative {result.mass_balance_error:+.2e}")
    assert lost > 0.05 * result.grain_mass[0]  # it discharged
    assert abs(result.mass_balance_error) <= 0.005
    _assert_bounded(result.case)
    last = latest_time(result.case)
    packing = read_field(result.case, "packing", last)
    # the grains dilate where they shear fast (by the orifice), not in the bulk
    bulk = packing[read_field(result.case, "alpha.granular", last) >= 0.5]
    print(f"bulk packing: min {bulk.min():.4f}, median {np.median(bulk):.4f}")
    assert bulk.min() < 0.55 and np.median(bulk) > 0.59


@pytest.mark.slow
@pytest.mark.parametrize("model", ["dilatancy", "both"])
def test_coarse_silo_discharges_after_a_base_spin_up(tmp_path, foam_env, model):
    from pysilo import case, post
    from pysilo import spin_up as spin_up_module

    settings = {
        "silo": dict(NARROW_SILO),
        "insert": {"shape": "none"},
        # uniform, as solver_cases.silo_box: the default orifice boxes would
        # cover most of this narrow silo's width
        "mesh": {"cells_across": 40, "orifice_refinement": 0},
        "run": {"end_time": 40.0, "spin_up": 15.0},
    }
    q = {}
    for name in ("base", model):
        settings["run"]["model"] = name
        folder = case.write_case(config.from_mapping(settings), tmp_path / name)
        record = spin_up_module.run_configured(folder, progress=False)
        assert record.status == "completed" and record.reached_time == pytest.approx(40.0)
        q[name] = post.post_process(folder, record).flow_rate
    assert "relaxation_strain 0.1" in (tmp_path / model / "constant" / "transportProperties").read_text()
    assert q[model].window[0] >= 15.0
    print(
        f"\nnarrow silo, {model} after a 15-unit base spin-up: Q = {q[model].Q:.3f} "
        f"+- {q[model].uncertainty:.3f}, base {q['base'].Q:.3f}, ratio {q[model].Q / q['base'].Q:.3f}"
    )
    # it flows after the spin-up: the dilatancy at 13.342 against the base
    # model's 25.383, `both` (A at once, the dilatancy rising) at 10.6,
    # while the jump of both crept at about 0.01 of it (docs/extensions.md)
    assert 0.3 * q["base"].Q < q[model].Q < q["base"].Q


@pytest.mark.slow
def test_both_reaches_one_state_from_rest_and_after_any_spin_up(tmp_path, foam_env):
    """`both`'s default start reaches the state a discharge from rest reaches:
    from rest (A rising over 8) and after spin-ups of 5, 15 and 30 (A at
    once, the dilatancy rising over 5) the narrow silo's settled rate is one
    within 1% and none jams (measured 10.61, 10.61, 10.60, 10.60; the
    dilatancy at once after the spin-up to 15 crept at 0.27). A rise of A
    after the spin-up, the documented choice, continues the local flow into
    the other state (13.2: docs/extensions.md)."""
    from pysilo import case, post
    from pysilo import spin_up as spin_up_module

    starts = {
        "rest": (0.0, {}),
        "5": (5.0, {}),
        "15": (15.0, {}),
        "30": (30.0, {}),
        "continued": (15.0, {"continuation": 3.0}),
    }
    rates = {}
    for name, (spin_up, start) in starts.items():
        settings = {
            "silo": dict(NARROW_SILO),
            "insert": {"shape": "none"},
            "mesh": {"cells_across": 40, "orifice_refinement": 0},
            "run": {"model": "both", "spin_up": spin_up, "end_time": spin_up + 20.0, "stop_tolerance": 0, **start},
        }
        run_config = config.from_mapping(settings)
        folder = case.write_case(run_config, tmp_path / name)
        assert spin_up_module.run_configured(folder, progress=False).status == "completed"
        t, mass = post.whole_silo_mass(folder, run_config)
        settled = t >= spin_up + 10.0  # the onset's transient is over
        rates[name] = -np.polyfit(t[settled], mass[settled], 1)[0] / run_config.rheology.phi_max
    print("\nnarrow silo, both, whole-silo rate once settled, by start:", rates)
    default = [rates[name] for name in ("rest", "5", "15", "30")]
    assert max(default) - min(default) <= 0.01 * np.mean(default)
    assert min(default) > 8.0  # none creeps
    assert rates["continued"] > 1.1 * np.mean(default)


#: the dilatancy's defaults (max dt 0.005, ddtCorr coefficient 1) and max
#: dt 0.02 with OpenFOAM's coefficient: both keep the grain mass, and the
#: last heaps drain alike (docs/extensions.md, "Mass conservation")
_FULL_DISCHARGE_NUMERICS = [
    pytest.param(SILO_NUMERICS, id="dt0.02-openfoam-coefficient"),
    pytest.param(silo_numerics("dilatancy"), id="defaults"),
]


@pytest.mark.slow
@pytest.mark.parametrize("numerics", _FULL_DISCHARGE_NUMERICS)
def test_a_full_discharge_stays_bounded_and_keeps_its_grain_mass(tmp_path, foam_env, numerics):
    # the narrow silo filled to 20, from rest until it has stopped (about 70%
    # out by t = 90, the rest held in the dead zones)
    result = solver_cases.silo_box(
        tmp_path / "case",
        **dict(NARROW_BOX, fill_height=20.0),
        end_time=120.0,
        model="dilatancy",
        numerics=numerics,
    )
    assert result.finite
    _assert_bounded(result.case)
    lost, out = result.lost, result.drained

    def rate(start, end):
        m = np.interp([start, end], result.time, result.grain_mass)
        return (m[0] - m[1]) / (end - start)

    print(f"\nfull discharge: lost {lost:.3f}, out {out:.3f}, relative {(out - lost) / lost:+.2e}")
    print(f"rate over t = 0 to 10: {rate(0, 10):.3f}, over t = 100 to 120: {rate(100, 120):.3f}")
    assert lost > 0.6 * result.grain_mass[0]
    assert rate(100, 120) < 0.1 * rate(0, 10)  # it has all but stopped
    # measured +4.9e-11 and -2.7e-9 (docs/extensions.md)
    assert abs(result.mass_balance_error) <= 0.005


def _narrow_from_rest(end_time: float) -> dict:
    """The narrow silo's half, uniform 40 across, the dilatancy from rest at
    max dt 0.02: few steps, for the checks that do not rest on the step."""
    return {
        "silo": dict(NARROW_SILO),
        "insert": {"shape": "none"},
        "mesh": {"cells_across": 40, "orifice_refinement": 0, "half": True},
        "run": {"model": "dilatancy", "spin_up": 0.0, "end_time": end_time, "stop_tolerance": 0.0},
        "numerics": {"max_delta_t": 0.02},
    }


def test_interrupted_dilatant_run_resumes_where_it_stopped(tmp_path, foam_env, interrupt_at):
    # A resumed run starts from the last written time: its grains' dilated
    # density, and the flux whose divergence is the dilatation, must carry
    # over, or the restart's first step jolts the flow (its rate was 12% off
    # and the discharge then ran away)
    settings = _narrow_from_rest(end_time=12.0)  # a restart's test: the step does not matter
    straight = case.write_case(config.from_mapping(settings), tmp_path / "straight")
    assert run.run_case(straight, progress=False).status == "completed"
    resumed = case.write_case(config.from_mapping(settings), tmp_path / "resumed")
    first = run.run_case(resumed, progress=False, stop_when=interrupt_at(4.0))
    assert first.status == "interrupted"
    second = run.run_case(resumed, progress=False, resume=True)
    assert second.status == "completed" and 0 < second.start_time < 12.0
    t0, mass0 = post.grain_mass_history(straight, 1.0)
    t1, mass1 = post.grain_mass_history(resumed, 1.0)
    assert np.all(np.diff(t1) > 0) and t1[-1] == pytest.approx(12.0)
    lost = mass0[0] - mass0[-1]
    assert lost > 30.0  # it discharged
    after = t1 > second.start_time
    difference = np.abs(np.interp(t1[after], t0, mass0) - mass1[after]).max()
    print(f"\nresumed from t = {second.start_time}: grain mass {difference / lost:.1e} of the mass out apart")
    # From a regular write the resumed run takes the straight run's steps
    # (the same steps); from the time the interruption wrote, its steps
    # land on writes counted from there, and the two differ by the step's
    # own error (measured 8.4e-5 and 1.3e-4). The jolt this guards against was 12%.
    assert difference < 1e-3 * lost


def test_packing_and_viscosity_see_one_inertial_number(tmp_path, foam_env):
    # The I that the solver writes, the packing's where p is above one
    # grain layer's weight (and taken at that weight below it), against the
    # I that the viscosity was made with: eta = mu(I)/I d sqrt(p rho_s)
    # below the cap. Both are made at the start of a step, from the
    # previous step's p, so every step is written. Where the grains dilate, |D| and its
    # deviatoric part differ: a packing made from another shear rate than
    # the viscosity's fails this.
    params = MuIParameters()
    folder = case.write_case(config.from_mapping(_narrow_from_rest(end_time=2.0)), tmp_path / "case")
    control = FoamFile(folder / "system" / "controlDict")
    control["writeControl"] = "timeStep"
    control["writeInterval"] = 1
    assert run.run_case(folder, progress=False).status == "completed"
    before, last = times(folder)[-2:]
    inertial = read_field(folder, "inertialNumber", last)
    eta = read_field(folder, "nu1", last) * params.rho_bulk
    p = read_field(folder, "p", before)
    alpha = read_field(folder, "alpha.granular", last)
    dilating = np.abs(read_field(folder, "dilatation", last)) > 0.01
    flowing = (alpha >= 0.5) & (p > 0.01) & (eta < 0.999 * params.eta_max) & (inertial > 1e-6)
    assert np.count_nonzero(flowing & dilating) >= 5
    mu = rheology.friction(inertial[flowing], params)
    difference = np.abs(mu / inertial[flowing] * params.d * np.sqrt(p[flowing] * params.rho_s) / eta[flowing] - 1)
    print(
        f"\n{np.count_nonzero(flowing)} cells, {np.count_nonzero(flowing & dilating)} dilating: {difference.max():.1e}"
    )
    assert difference.max() < 1e-9

    # The dilatation the solver wrote against the model's (docs/model.md),
    # made from the same I: the packing's target at max(p, p_u), the
    # relaxation over gamma_c taken implicitly over the step from the
    # density the step started with, a compaction scaled by p/p_u, the bound
    p_flowing = p[flowing]
    shear_rate = inertial[flowing] * np.sqrt(p_flowing / params.rho_s) / params.d
    p_unresolved = params.unresolved_layers * params.phi_max * params.rho_s * 1.0 * params.d  # |g| = 1
    target_i = rheology.inertial_number(shear_rate, np.maximum(p_flowing, p_unresolved), params)
    target = np.maximum(params.phi_max - params.phi_grad * target_i, params.phi_min)
    target_rho = params.rho_air + target * (params.rho_s - params.rho_air)
    start_rho = read_field(folder, "rho.granular", before)[flowing]
    step = float(last) - float(before)
    model = -(target_rho - start_rho) / start_rho * shear_rate / (params.relaxation_strain + shear_rate * step)
    model = np.where(model < 0, model * np.minimum(p_flowing / p_unresolved, 1.0), model)
    model = np.clip(model, -params.dilatation_bound * shear_rate, params.dilatation_bound * shear_rate)
    written = read_field(folder, "dilatation", last)[flowing]
    unresolved = p_flowing < p_unresolved
    assert np.count_nonzero(unresolved) >= 5 and np.count_nonzero(written > 0.01) >= 5
    apart = np.abs(model - written).max()
    print(f"dilatation against the model's: {apart:.1e}, {np.count_nonzero(unresolved)} below p_u")
    assert apart < 1e-9 * np.abs(written).max()


@pytest.mark.slow
def test_the_default_dilatation_bound_leaves_the_unbounded_models_flow_rate(tmp_path, foam_env):
    q = {}
    # unbounded, the lag of the dilatation behind the shear rate runs away
    # with one outer corrector; four iterate it to agreement within the step
    for name, bound, outer in (("default", None, 1), ("unbounded", 1000.0, 4)):
        settings = {
            "silo": dict(NARROW_SILO),
            "insert": {"shape": "none"},
            "mesh": {"cells_across": 40, "orifice_refinement": 0, "half": True},
            "run": {"model": "dilatancy", "end_time": 30.0, "stop_tolerance": 0},
            "numerics": {"n_outer_correctors": outer},
            "rheology": {} if bound is None else {"dilatation_bound": bound},
        }
        folder = case.write_case(config.from_mapping(settings), tmp_path / name)
        record = spin_up_module.run_configured(folder, progress=False)
        assert record.status == "completed", record.status
        q[name] = post.post_process(folder, record).flow_rate
    print(f"\nnarrow silo, dilatancy: Q {q['default'].Q:.3f} at the default bound, {q['unbounded'].Q:.3f} unbounded")
    # measured 13.478 and 13.373 (with unresolved_layers 0: 13.104 and 13.087;
    # at a bound of 0.2, 14.405)
    assert q["default"].Q == pytest.approx(q["unbounded"].Q, rel=0.01)
