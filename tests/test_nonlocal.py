"""The nonlocal fluidity model (muINonlocal) against closed forms, a 1D
boundary-value solution and the base model it must reduce to (docs/model.md)."""

import math

import numpy as np
import pytest
import solver_cases
from solver_cases import NARROW_SILO

from pysilo import fluidity, rheology
from pysilo.fields import latest_time, read_field
from pysilo.rheology import MuIParameters

PARAMS = MuIParameters()
NARROW_BOX = dict(NARROW_SILO, cells_across=40)


def test_reference_formulas():
    # xi^2 = A^2 d^2 (mu_s + dmu - mu)/(dmu (mu - mu_s)) with mu = mu(I) equals A^2 d^2 I_0/I
    gd, p = 0.3, 2.0
    I = gd / math.sqrt(p)
    mu = PARAMS.mu_s + PARAMS.dmu * I / (PARAMS.I_0 + I)
    xi2 = PARAMS.A**2 * (PARAMS.mu_s + PARAMS.dmu - mu) / (PARAMS.dmu * (mu - PARAMS.mu_s))
    assert fluidity.inverse_xi_squared(gd, p, PARAMS) == pytest.approx(1 / xi2, rel=1e-12)
    assert fluidity.local_fluidity(gd, p, PARAMS) == pytest.approx(gd / mu, rel=1e-12)
    # where p+ -> 0 the cooperativity length stops at xi_min: the model is local
    assert fluidity.inverse_xi_squared(gd, 0.0, PARAMS) == pytest.approx(1 / fluidity.XI_MIN**2)


def test_uniform_shear_gives_the_local_fluidity(tmp_path, foam_env):
    layer = fluidity.TwoZoneLayer(height=4.0, joint=0.0, shear_rate=0.5, pressure=2.0)
    result = solver_cases.fluidity_layer(tmp_path / "uniform", layer, cells=20, base="free")
    local = fluidity.local_fluidity(0.5, 2.0, PARAMS)
    np.testing.assert_allclose(result.g, local, rtol=1e-10)


def test_two_zone_layer_matches_the_closed_form_at_second_order(tmp_path, foam_env):
    # sheared above y = 2 (I = 1, xi = 0.39 d), at rest below, down to a wall
    layer = fluidity.TwoZoneLayer(height=4.0, joint=2.0, shear_rate=1.0, pressure=1.0)
    errors = {}
    for cells in (20, 40, 80):
        result = solver_cases.fluidity_layer(tmp_path / f"n{cells}", layer, cells)
        exact = fluidity.two_zone_fluidity(result.y, layer, PARAMS)
        errors[cells] = float(np.linalg.norm(result.g - exact) / np.linalg.norm(exact))
    print("two-zone fluidity, relative L2 error by cells:", errors)
    assert errors[40] < 0.01
    for coarse, fine in ((20, 40), (40, 80)):
        order = math.log2(errors[coarse] / errors[fine])
        assert 1.8 < order < 2.2, (coarse, fine, order)


def test_incline_matches_the_boundary_value_solution(tmp_path, foam_env):
    errors = {}
    for cells in (40, 80):
        result = solver_cases.incline(tmp_path / f"n{cells}", tan_theta=0.8, cells_in_layer=cells, model="nonlocal")
        assert result.steady_change < 2e-3
        errors[cells] = result.l2_error
    print("nonlocal incline tan 0.8, relative L2 error against solve_bvp by cells:", errors)
    assert errors[80] < 0.02
    assert errors[80] < errors[40] / 2.5  # converging, near second order


def _creep_surface_velocity(tan_theta: float, depth: float) -> float:
    """A layer held at the viscosity cap: |gd| = tau/eta_max, so u(h) = rho_b sin h^2/(2 eta_max)."""
    sin_theta = tan_theta / math.sqrt(1 + tan_theta**2)
    return PARAMS.rho_bulk * sin_theta * depth**2 / (2 * PARAMS.eta_max)


AIR = solver_cases.surface_pressure_of_air(0.8, 5.0)


def test_stopping_height_separates_flowing_from_creeping_layers():
    stop = fluidity.stopping_height(0.8, PARAMS, surface_pressure=AIR)
    steeper = fluidity.stopping_height(0.9, PARAMS, surface_pressure=solver_cases.surface_pressure_of_air(0.9, 5.0))
    print(f"1D h_stop: {stop.depth:.3f} (tan 0.8), {steeper.depth:.3f} (tan 0.9)")
    assert 2 < steeper.depth < stop.depth < 40  # a few grains, thinner on steeper slopes
    # Started from the local model's profile, a layer 3% thicker finds a
    # flowing state and one 3% thinner only the creep at the cap.
    for factor, flows in ((1.03, True), (0.97, False)):
        depth = factor * stop.depth
        u_surface = fluidity.incline_velocity(depth, 0.8, depth, PARAMS, surface_pressure=AIR)
        local = rheology.bagnold_velocity(depth, 0.8, depth, PARAMS, surface_pressure=AIR)
        if flows:
            assert u_surface > 0.1 * local
        else:
            assert u_surface == pytest.approx(_creep_surface_velocity(0.8, depth), rel=0.02)
    # the thinnest flowing layer still moves at a finite speed: the stop is a jump
    assert stop.surface_velocity > 30 * _creep_surface_velocity(0.8, stop.depth)
    with pytest.raises(ValueError, match=r"surface_pressure = 0.0: the problem needs a pressure > 0"):
        fluidity.stopping_height(0.8, PARAMS, 0.0)


def test_incline_layer_stops_below_h_stop_and_flows_above(tmp_path, foam_env):
    h_stop = fluidity.stopping_height(0.8, PARAMS, surface_pressure=AIR).depth
    # to t = 800: the thin layer's creep is 1.0001 of the 1D creep and the
    # thick layer 0.957 of the 1D flow both there and at t = 1500, the
    # thick one's last-tenth change 6.6e-5 (5.4e-6 at 1500)
    thin = solver_cases.incline_stops(tmp_path / "thin", 0.8, 0.8 * h_stop, cells_per_diameter=4, end_time=800.0)
    thick = solver_cases.incline_stops(tmp_path / "thick", 0.8, 1.2 * h_stop, cells_per_diameter=4, end_time=800.0)
    steady = fluidity.incline_velocity(1.2 * h_stop, 0.8, 1.2 * h_stop, PARAMS, surface_pressure=AIR)
    print(
        f"h_stop {h_stop:.3f}: surface velocity {thin.surface_velocity:.4g} at 0.8 h_stop, "
        f"{thick.surface_velocity:.4g} at 1.2 h_stop (1D flowing state {float(steady):.4g})"
    )
    assert not thin.flows and thick.flows
    assert thin.surface_velocity == pytest.approx(_creep_surface_velocity(0.8, thin.depth), rel=0.05)
    assert thick.surface_velocity == pytest.approx(float(steady), rel=0.15)
    assert thick.steady_change < 1e-3


def test_A_zero_reproduces_the_base_model(tmp_path, foam_env):
    # Compared after eight steps: round-off differences (1e-16) grow by about
    # 1.5 per step at the onset of flow in either model alike, so that base
    # against base with a round-off change is 15% apart by t = 1.
    fields = {}
    for model, params in (("base", PARAMS), ("nonlocal", MuIParameters(A=0.0))):
        result = solver_cases.silo_box(
            tmp_path / model,
            **NARROW_BOX,
            end_time=0.02,
            write_interval=0.0199,
            params=params,
            model=model,
        )
        last = latest_time(result.case)
        fields[model] = {name: read_field(result.case, name, last) for name in ("U", "p", "alpha.granular")}
    for name, base in fields["base"].items():
        scale = np.abs(base).max()
        assert scale > 0
        difference = np.abs(fields["nonlocal"][name] - base).max() / scale
        assert difference < 1e-9, (name, difference)


def test_coarse_silo_runs_with_the_nonlocal_model(tmp_path, foam_env):
    runs = {}
    for model in ("base", "nonlocal"):
        runs[model] = solver_cases.silo_box(tmp_path / model, **NARROW_BOX, end_time=15.0, model=model)
    nonlocal_run = runs["nonlocal"]
    assert nonlocal_run.finite
    assert -1e-6 <= nonlocal_run.alpha_min and nonlocal_run.alpha_max <= 1 + 1e-5
    drained = {m: r.grain_mass[0] - r.grain_mass[-1] for m, r in runs.items()}
    assert drained["nonlocal"] > 0
    flowed = np.trapezoid(nonlocal_run.outflow, nonlocal_run.time)
    np.testing.assert_allclose(flowed, drained["nonlocal"], rtol=0.01)
    print(
        "narrow silo to t = 15, mass drained: base %.4g, nonlocal %.4g, ratio %.4g"
        % (drained["base"], drained["nonlocal"], drained["nonlocal"] / drained["base"])
    )


def test_spin_up_auto_fails_where_the_rate_never_settles(tmp_path):
    from pysilo import case, config, watches

    # a base-model table whose rate keeps rising, as a silo still accelerating
    folder = tmp_path / "case"
    table = folder / "postProcessing" / "grainVolume" / "0"
    table.mkdir(parents=True)
    t = np.arange(0.0, 20.0, 0.05)
    rows = "\n".join(f"{ti:g} {1000 - ti**2:g}" for ti in t)
    (table / "volFieldValue.dat").write_text("# Time volIntegrate(alpha.granular)\n" + rows + "\n")
    watch = watches.SettlingWatch(folder, rho_granular=0.6)
    assert not any(watch(ti) for ti in t)
    # a steady rate: the last three 2.5-unit bins agree
    steady = folder / "postProcessing" / "grainVolume" / "0" / "volFieldValue.dat"
    steady.write_text(
        "# Time volIntegrate(alpha.granular)\n" + "\n".join(f"{ti:g} {1000 - 3 * ti:g}" for ti in t) + "\n"
    )
    assert watches.SettlingWatch(folder, rho_granular=0.6)(20.0)
    assert case.switch_time(folder) is None
    with pytest.raises(config.ConfigError, match=r"run.spin_up = 'soon' must be in \[0, end_time = 80.0\) or 'auto'"):
        config.from_mapping({"run": {"spin_up": "soon", "model": "nonlocal"}})
    assert config.from_mapping({"run": {"model": "nonlocal"}}).has_spin_up
    assert not config.from_mapping({"run": {"model": "nonlocal", "spin_up": 0}}).has_spin_up
    assert not config.from_mapping({}).has_spin_up


def test_spin_up_is_checked_and_applies_to_extensions_only():
    from pysilo import config

    with pytest.raises(config.ConfigError, match=r"run.spin_up = 90.0 must be in \[0, end_time = 80.0\)"):
        config.from_mapping({"run": {"spin_up": 90.0, "model": "nonlocal"}})
    assert config.from_mapping({"run": {"spin_up": 15.0}}).spin_up_time == 0.0
    assert config.from_mapping({"run": {"spin_up": 15.0, "model": "nonlocal"}}).spin_up_time == 15.0


def test_only_the_rate_form_of_the_local_fluidity_is_offered():
    from pysilo import config

    message = r"rheology.local_fluidity = 'stress' is not offered; allowed: rate"
    with pytest.raises(config.ConfigError, match=message):
        config.from_mapping({"run": {"model": "nonlocal"}, "rheology": {"local_fluidity": "stress"}})
    # the saved configuration of an older case still loads
    saved = config.from_mapping({"run": {"model": "nonlocal"}, "rheology": {"local_fluidity": "rate"}})
    assert saved == config.from_mapping({"run": {"model": "nonlocal"}})


def test_the_rise_of_A_from_the_local_model_lets_the_rate_form_yield_from_rest(tmp_path, foam_env):
    from pysilo import case, config, post
    from pysilo import spin_up as spin_up_module

    # Jumped to A = 0.5 from rest the rate form creeps: the material sits at
    # the eta_max cap, where g_l = |gd|/mu(I) is tiny, a fixed point. With A
    # rising from 0 over 5 the flow starts as the local model's and stays
    drained = {}
    for name, model, continuation in (("base", "base", 0.0), ("jump", "nonlocal", 0.0), ("rise", "nonlocal", 5.0)):
        settings = {
            "silo": dict(NARROW_SILO),
            "insert": {"shape": "none"},
            "mesh": {"cells_across": 40, "orifice_refinement": 0},
            "run": {"model": model, "end_time": 6.0, "spin_up": 0.0, "stop_tolerance": 0, "continuation": continuation},
        }
        run_config = config.from_mapping(settings)
        folder = case.write_case(run_config, tmp_path / name)
        record = spin_up_module.run_configured(folder, progress=False)
        assert record.status == "completed"
        _, mass = post.grain_mass_history(folder, run_config.rheology.rho_bulk)
        drained[name] = mass[0] - mass[-1]
    print("narrow silo from rest, drained by t = 6:", drained)
    assert "continuationTime 5" in (tmp_path / "rise" / "constant" / "transportProperties").read_text()
    assert drained["jump"] < 0.05 * drained["base"]
    assert 0.5 * drained["base"] < drained["rise"] <= 1.01 * drained["base"]


def test_the_start_gives_one_answer_from_rest_and_after_any_spin_up(tmp_path, foam_env):
    """The narrow silo's settled rate from rest (A rising from 0 over 5 as
    the flow starts), after the default start ("auto": the base model until
    its rate settles, then A at once) and after spin-ups of 15 and 30: one
    rate within 1% (measured 6.757 from rest, 6.773 after auto's hand-over
    at 17.6, 6.771 and 6.781 after 15 and 30; docs/extensions.md, "The start"). The run after a spin-up switches
    to the nonlocal model there, and its Q's window starts after it."""
    from pysilo import case, config, post, results
    from pysilo import spin_up as spin_up_module

    rates = {}
    for spin_up in (0.0, "auto", 15.0, 30.0):
        # from rest A rises as the flow starts; after a spin-up the default
        start = {"continuation": 5.0} if spin_up == 0 else {}
        end = 32.0 if spin_up == "auto" else spin_up + 14.0
        settings = {
            "silo": dict(NARROW_SILO),
            "insert": {"shape": "none"},
            # uniform: the nonlocal step is Courant-limited, and the orifice
            # levels' cells would make it four times smaller
            "mesh": {"cells_across": 40, "orifice_refinement": 0},
            "run": {"model": "nonlocal", "spin_up": spin_up, "end_time": end, "stop_tolerance": 0, **start},
        }
        run_config = config.from_mapping(settings)
        assert run_config.continuation == (5.0 if spin_up == 0 else 0.0)
        folder = case.write_case(run_config, tmp_path / f"s{spin_up}")
        record = spin_up_module.run_configured(folder, progress=False)
        assert record.status == "completed" and record.reached_time == pytest.approx(end)
        handover = case.switch_time(folder) if spin_up else 0.0
        if spin_up == "auto":
            assert handover is not None and 5.0 < handover < 20.0
        elif spin_up:
            assert handover == pytest.approx(spin_up)
        if spin_up:
            assert (folder / f"{handover:g}" / "fluidity").is_file() and (folder / f"{end:g}" / "fluidity").is_file()
            assert "muINonlocal" in (folder / "constant" / "transportProperties").read_text()
        if spin_up in ("auto", 15.0):
            q = post.post_process(folder, record).flow_rate
            assert results.load(folder).spin_up_end == pytest.approx(handover) and q.window[0] >= handover
        t, mass = post.grain_mass_history(folder, run_config.rheology.rho_bulk)
        settled = t >= handover + 8.0  # the switch's transient is over
        rates[spin_up] = -np.polyfit(t[settled], mass[settled], 1)[0]
    print("narrow silo, grain-mass rate once settled, from rest (0) and by spin-up:", rates)
    assert max(rates.values()) - min(rates.values()) <= 0.01 * np.mean(list(rates.values()))
