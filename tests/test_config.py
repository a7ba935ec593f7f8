"""Run configurations from files: typed, validated once, round-tripped."""

import pytest

from pysilo import config
from pysilo.config import ConfigError
from pysilo.numerics import MODELS


def test_defaults_are_the_reference_case():
    c = config.from_mapping({})
    assert c.scene.insert.shape == "diamond"
    assert c.scene.silo.width == 150.0 and c.scene.silo.orifice == 9.375
    assert c.mesh.cells_across == 128
    assert c.rheology.eta_max == 1800.0


def test_yaml_and_toml_files_round_trip(tmp_path):
    yaml_file = tmp_path / "run.yaml"
    yaml_file.write_text("insert: {shape: circle, gap: 20}\nmesh: {cells_across: 256}\nrheology: {eta_max: 1.0e5}\n")
    c = config.load(yaml_file)
    assert c.scene.insert.bounds()[2] == pytest.approx(20.0)
    assert c.rheology.eta_max == 1e5
    toml_file = tmp_path / "run.toml"
    toml_file.write_text('[insert]\nshape = "square"\n[run]\nend_time = 30\n')
    assert config.load(toml_file).end_time == 30
    saved = config.save(c, tmp_path / "saved.yaml")
    assert config.load(saved) == c


@pytest.mark.parametrize(
    "data, message",
    [
        ({"insrt": {}}, "unknown section"),
        ({"insert": {"shap": "square"}}, "insert.shap"),
        ({"insert": {"shape": "star"}}, "insert.shape = 'star' is unknown"),
        ({"mesh": {"cells_across": 64}}, "4.00 cells across the orifice"),
        ({"mesh": {"cells_across": 130}}, "orifice .* cells wide"),
        ({"run": {"end_time": -1}}, "run.end_time = -1"),
        ({"run": {"model": "magic"}}, "run.model = 'magic' is unknown; allowed: base, dilatancy, nonlocal, both"),
        ({"rheology": {"phi_min": 0.7}}, r"rheology.phi_min = 0.7 must be in \(0, phi_max = 0.6\]"),
        ({"rheology": {"A": -0.5}}, "rheology.A = -0.5 must be a number >= 0"),
        ({"rheology": {"g_insert": -1}}, "rheology.g_insert = -1 must be a number >= 0"),
        ({"rheology": {"eta_max": 0}}, "rheology.eta_max = 0"),
        ({"insert": {"shape": "diamond", "top": None, "gap": 0}}, "overlaps the orifice"),
        ({"rheology": {"mu_s": "lots"}}, "rheology.mu_s = 'lots' must be a positive number"),
        ({"insert": {"shape": "diamond", "top": None, "gap": 0.8}}, "less than one cell"),
        ({"run": {"continuation": 5}}, "run.continuation = 5.0 ramps the nonlocal A, which run.model = 'base'"),
        (
            {"run": {"model": "both", "spin_up": 15, "end_time": 20, "continuation": 5}},
            r"run.continuation = 5.0 must be a time in \[0, end_time - spin_up = 5\)",
        ),
    ],
)
def test_bad_configurations_are_named(data, message):
    with pytest.raises(ConfigError, match=message):
        config.from_mapping(data)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        config.load(tmp_path / "nope.yaml")


def test_the_extensions_default_to_smaller_steps():
    # docs/validation/timestep-study.md: at max dt 0.02 the nonlocal Q is 16% low, the
    # dilatancy's 3.0% high (0.75% at 0.005)
    for model, expected in (("base", 0.02), ("dilatancy", 0.005), ("nonlocal", 0.01), ("both", 0.005)):
        assert config.from_mapping({"run": {"model": model}}).numerics.max_delta_t == expected, model
    chosen = config.from_mapping({"run": {"model": "nonlocal"}, "numerics": {"max_delta_t": 0.02}})
    assert chosen.numerics.max_delta_t == 0.02  # the file's own step wins
    # a saved configuration reads back the same
    saved = config.from_mapping(config.from_mapping({"run": {"model": "both"}}).to_mapping())
    assert saved.numerics.max_delta_t == 0.005


def test_nonlocal_models_default_to_a_courant_limited_step():
    # docs/extensions.md: the nonlocal Q converges in the step at a Courant number of about 0.04
    base = config.from_mapping({})
    assert (base.numerics.max_co, base.numerics.max_delta_t) == (0.5, 0.02)
    for model, max_delta_t in (("nonlocal", 0.01), ("both", 0.005)):  # both: also the dilatancy's
        numerics = config.from_mapping({"run": {"model": model}}).numerics
        assert (numerics.max_co, numerics.max_delta_t) == (0.04, max_delta_t)
    own = config.from_mapping({"run": {"model": "nonlocal"}, "numerics": {"max_co": 0.2}}).numerics
    assert own.max_co == 0.2
    # the typed object built in Python takes the same defaults as a file
    assert config.RunConfig(model="nonlocal").numerics == config.from_mapping({"run": {"model": "nonlocal"}}).numerics
    assert config.RunConfig().numerics.max_delta_t == 0.02


def test_a_spin_up_runs_at_the_base_models_step():
    extension = config.from_mapping({"run": {"model": "nonlocal", "spin_up": 15.0}})
    spin_up = extension.spin_up_config()
    assert (spin_up.model, spin_up.end_time, spin_up.spin_up) == ("base", 15.0, 0.0)
    assert (spin_up.numerics.max_co, spin_up.numerics.max_delta_t) == (0.5, 0.02)
    assert (extension.numerics.max_co, extension.numerics.max_delta_t) == (0.04, 0.01)
    # the base model's correctors and flux coupling too, unless the user set them
    assert spin_up.numerics == config.from_mapping({}).numerics
    own = config.from_mapping({"run": {"model": "nonlocal", "spin_up": 15.0}, "numerics": {"n_correctors": 4}})
    assert own.spin_up_config().numerics.n_correctors == 4


def test_each_model_brings_its_own_numerics():
    from pysilo.numerics import NONLOCAL_MAX_CO

    base, dilatancy, fluidity, both = (config.from_mapping({"run": {"model": m}}).numerics for m in MODELS)
    # the extensions' face flux correction is coupled fully (docs/extensions.md,
    # docs/extensions.md); the base model keeps OpenFOAM's
    assert base.ddt_phi_coeff is None
    assert dilatancy.ddt_phi_coeff == fluidity.ddt_phi_coeff == both.ddt_phi_coeff == 1.0
    assert both.max_co == fluidity.max_co == NONLOCAL_MAX_CO and dilatancy.max_co == base.max_co
    # a file's own numerics keys are kept, the rest is the model's
    assert dilatancy.max_delta_t == 0.005 and both.max_delta_t == 0.005 and base.max_delta_t == 0.02
    kept = config.from_mapping({"run": {"model": "dilatancy"}, "numerics": {"max_delta_t": 0.02}}).numerics
    assert kept.max_delta_t == 0.02 and kept.ddt_phi_coeff == 1.0
    with pytest.raises(ConfigError, match=r"numerics.ddt_phi_coeff = 1.5 must be a number in \[0, 1\]"):
        config.from_mapping({"numerics": {"ddt_phi_coeff": 1.5}})


def test_the_linear_solvers_settings_reach_fvsolution_and_bad_ones_are_named(tmp_path):
    from pysilo import case
    from pysilo.templating import render_case

    chosen = {"pressure_smoother": "DIC", "pressure_tolerance": 1e-8, "pressure_rel_tol": 0.05, "n_alpha_correctors": 2}
    render_case(["common", "silo"], tmp_path, case.case_values(config.from_mapping({"numerics": chosen})))
    solution = case.FoamFile(tmp_path / "system" / "fvSolution")
    assert solution[("solvers", "p_rgh", "smoother")] == "DIC"
    assert solution[("solvers", "p_rgh", "tolerance")] == pytest.approx(1e-8)
    assert solution[("solvers", "p_rgh", "relTol")] == pytest.approx(0.05)
    assert solution[("solvers", "p_rghFinal", "relTol")] == 0
    assert solution[("solvers", '"alpha.granular.*"', "nAlphaCorr")] == 2
    for key, value, allowed in (
        ("pressure_smoother", "ILU", "allowed: DIC, GaussSeidel"),
        ("pressure_tolerance", 0.01, r"in \(0, 0.001\)"),
        ("pressure_rel_tol", 1.0, r"in \[0, 1\)"),
        ("n_alpha_correctors", 0, "whole number >= 1"),
        ("n_correctors", 1.5, "whole number >= 1"),
    ):
        with pytest.raises(ConfigError, match=f"numerics.{key} = {value!r} .*{allowed}"):
            config.from_mapping({"numerics": {key: value}})


def test_a_model_set_on_the_command_line_brings_its_numerics(tmp_path):
    from pysilo.cli import _config, build_parser

    file = tmp_path / "run.yaml"
    file.write_text("run: {model: dilatancy}\nnumerics: {max_co: 0.3}\n")
    args = build_parser().parse_args(["run", str(file), "--set", "run.model=nonlocal"])
    numerics = _config(args).numerics
    assert numerics.n_correctors == 3  # the nonlocal model's, not the file's model's
    assert numerics.max_delta_t == 0.01 and numerics.max_co == 0.3  # nonlocal's step, the file's Courant number


def test_continuation_starts_where_the_nonlocal_model_does(tmp_path):
    from pysilo import case, spin_up
    from pysilo.templating import render_case

    fixed = config.from_mapping({"run": {"model": "both", "spin_up": 15, "continuation": 5}})
    values = case.case_values(fixed)
    render_case(["common", "silo"], tmp_path, values)
    coefficients = ("granular", "muINonlocalCoeffs")
    transport = case.FoamFile(tmp_path / "constant" / "transportProperties")
    assert transport[(*coefficients, "continuationTime")] == 5
    assert transport[(*coefficients, "continuationStart")] == 15
    # with run.spin_up "auto" the switch sets the start
    spin_up.start_continuation(tmp_path, 17.25)
    assert case.FoamFile(tmp_path / "constant" / "transportProperties")[(*coefficients, "continuationStart")] == 17.25
    # without a continuation nothing is written, and the switch adds nothing
    plain = case.case_values(config.from_mapping({"run": {"model": "nonlocal", "continuation": 0}}))
    render_case(["common", "silo"], tmp_path / "plain", plain)
    spin_up.start_continuation(tmp_path / "plain", 17.25)
    assert "continuation" not in (tmp_path / "plain" / "constant" / "transportProperties").read_text()


@pytest.mark.parametrize(
    ("model", "spin_up", "continuation", "onset"),
    [
        # after a spin-up A at once; `both`'s dilatancy rises meanwhile
        ("nonlocal", "auto", 0.0, 0.0),
        ("both", "auto", 0.0, config.BOTH_DILATANCY_ONSET),
        ("both", 15.0, 0.0, config.BOTH_DILATANCY_ONSET),
        # from rest A rises while the flow starts, and the dilatancy with it
        ("nonlocal", 0.0, config.FROM_REST_CONTINUATION, 0.0),
        ("both", 0.0, config.FROM_REST_CONTINUATION, 0.0),
        ("dilatancy", "auto", 0.0, 0.0),
        ("base", "auto", 0.0, 0.0),
    ],
)
def test_each_model_starts_on_the_state_a_discharge_from_rest_reaches(model, spin_up, continuation, onset):
    run_config = config.from_mapping({"run": {"model": model, "spin_up": spin_up}})
    assert (run_config.continuation, run_config.dilatancy_onset) == (continuation, onset)
    assert ("the state a discharge from rest reaches" in run_config.start) == (model in ("nonlocal", "both"))


def test_the_other_state_is_a_named_choice_and_the_jam_is_refused():
    continued = config.from_mapping({"run": {"model": "both", "spin_up": 15, "continuation": 3}})
    # the rise after the local flow keeps the dilatancy at once, as measured
    assert continued.dilatancy_onset == 0.0
    assert "continued from the local model's flow" in continued.start
    with pytest.raises(ConfigError, match=r"run.dilatancy_onset = 0 with run.continuation = 0 after a spin-up"):
        config.from_mapping({"run": {"model": "both", "spin_up": 15, "continuation": 0, "dilatancy_onset": 0}})
    ramped = r"run.dilatancy_onset = 2.0 ramps the dilatancy, which run.model = 'nonlocal'"
    with pytest.raises(ConfigError, match=ramped):
        config.from_mapping({"run": {"model": "nonlocal", "dilatancy_onset": 2}})
    negative = r"run.dilatancy_onset = -1.0 must be a time in \[0, end_time - spin_up = 65\)"
    with pytest.raises(ConfigError, match=negative):
        config.from_mapping({"run": {"model": "both", "spin_up": 15, "dilatancy_onset": -1}})
    assert (
        "creeps at the viscosity cap"
        in config.from_mapping({"run": {"model": "nonlocal", "spin_up": 0, "continuation": 0}}).start
    )


def test_the_dilatancy_onset_starts_where_the_model_does(tmp_path):
    from pysilo import case, spin_up
    from pysilo.templating import render_case

    render_case(["common", "silo"], tmp_path, case.case_values(config.from_mapping({"run": {"model": "both"}})))
    transport = case.FoamFile(tmp_path / "constant" / "transportProperties")
    assert transport[("dilatancy", "onsetTime")] == config.BOTH_DILATANCY_ONSET
    spin_up.start_continuation(tmp_path, 16.5)
    assert case.FoamFile(tmp_path / "constant" / "transportProperties")[("dilatancy", "onsetStart")] == 16.5
    render_case(
        ["common", "silo"],
        tmp_path / "rest",
        case.case_values(config.from_mapping({"run": {"model": "both", "spin_up": 0}})),
    )
    assert "onset" not in (tmp_path / "rest" / "constant" / "transportProperties").read_text()


def test_several_inserts_from_a_list_and_back():
    data = {"inserts": [{"shape": "diamond", "x": 45, "top": 80}, {"shape": "circle", "x": 105, "gap": 30}]}
    c = config.from_mapping(data)
    assert [i.shape for i in c.scene.inserts] == ["diamond", "circle"]
    assert c.scene.more_inserts[0].bottom == pytest.approx(30.0)
    again = config.from_mapping(c.to_mapping())
    assert again.scene == c.scene and "insert" not in c.to_mapping()
    # one insert keeps the single form
    assert "inserts" not in config.from_mapping({"insert": {"shape": "square"}}).to_mapping()
    with pytest.raises(config.ConfigError, match="either insert .* or inserts .*, not both"):
        config.from_mapping({**data, "insert": {"shape": "square"}})
    with pytest.raises(config.ConfigError, match="inserts = \\[\\] must be a list of one or more"):
        config.from_mapping({"inserts": []})
    with pytest.raises(config.ConfigError, match=r"unknown key\(s\) inserts\[2\].size"):
        config.from_mapping({"inserts": [{"shape": "diamond"}, {"shape": "circle", "size": 3}]})
    # a gap of fewer than three cells is refused before meshing, with the resolution
    close = {"inserts": [{"shape": "square", "x": 45, "top": 80}, {"shape": "square", "x": 57, "top": 80}]}
    with pytest.raises(config.ConfigError, match=r"inserts\[1\] and inserts\[2\] are 2.625 apart, less than 3 cells"):
        config.from_mapping(close)


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        (
            "bad.yaml",
            "silo: {width: 100\n",
            r"bad.yaml, line 2, column 1: not valid YAML: while parsing a flow mapping",
        ),
        ("tab.yaml", "silo:\n\twidth: 100\n", r"tab.yaml, line 2, column 1: not valid YAML"),
        ("list.yaml", "- 1\n- 2\n", r"list.yaml must hold a mapping of sections at its top level, got a list"),
        ("bad.toml", "silo = {width = \n", r"bad.toml is not valid TOML: .*line 1, column 17"),
    ],
)
def test_a_file_that_does_not_parse_is_named_with_its_line(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        config.read_mapping(path)


def test_study_and_optimisation_files_that_do_not_parse_are_named(tmp_path):
    from pysilo import optimise, study

    path = tmp_path / "s.yaml"
    path.write_text("grid: [1,\n")
    with pytest.raises(ConfigError, match=r"study file .*s.yaml, line 2, column 1: not valid YAML"):
        study.load_study(str(path))
    with pytest.raises(ConfigError, match=r"optimisation file .*s.yaml, line 2, column 1: not valid YAML"):
        optimise.load_optimisation(path)
