"""Sweeps: concurrent cases, a failure recorded while the rest carry on, and a
sweep killed in the middle and resumed without lost or duplicated rows."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import yaml
from solver_cases import NARROW_SILO

from pysilo import case as case_module
from pysilo import study as study_module
from pysilo.config import ConfigError

#: The narrow silo's Q at 40 cells across with the default orifice levels:
#: the reference silo's default mesh at the orifice, whose Q is 30.4
#: (docs/accuracy.md); measured 30.0 with the diamond and 30.1 with the
#: square by t = 12
NARROW_Q = 30.4
SMALL = {
    "silo": dict(NARROW_SILO),
    "insert": {"top": 35.0},
    "mesh": {"cells_across": 40},
    "run": {"end_time": 12.0},
}
CASES = [
    {"insert.shape": "diamond"},
    {"insert.shape": "square"},
    # made to fail: too short a run for a steady flow rate
    {"insert.shape": "circle", "run.end_time": 1.0},
]


def write_study(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump({"name": "tiny", "base": SMALL, "cases": CASES}))
    return path


def test_tiny_sweep_records_its_failure_and_carries_on(tmp_path, foam_env):
    study = study_module.load_study(str(write_study(tmp_path)))
    table = study_module.run_study(study, tmp_path / "sweep", jobs=2)
    assert len(table) == 3
    done = table[table.status == "completed"]
    assert sorted(done["insert.shape"]) == ["diamond", "square"]
    # the narrow silo's cells at the orifice are the reference silo's default
    # mesh's, whose Q without an insert is 30.4: within the short run's fit
    # uncertainty (about 0.8) and the narrow walls' effect
    assert done.Q.to_numpy() == pytest.approx(NARROW_Q, rel=0.05)
    assert (done.cells > 1000).all() and (done.wall_time > 0).all()
    failed = table[table.status == "failed"].iloc[0]
    assert failed["insert.shape"] == "circle" and "steady" in failed.reason
    on_disk = pd.read_parquet(tmp_path / "sweep" / "table.parquet")
    assert list(on_disk.case) == list(table.case)
    assert pd.read_csv(tmp_path / "sweep" / "table.csv").shape[0] == 3
    # the report builds from that table and holds each figure
    from pysilo.report import build_report

    page = build_report(tmp_path / "sweep")
    text = page.read_text()
    for figure in ("flow_rate.png", "static_fraction.png"):
        assert figure in text and (page.parent / figure).stat().st_size > 5000
    assert all(text.count(f"_{kind}.png") == 2 for kind in ("velocity", "pressure", "static"))
    assert "failed" in text and "wall_time" in text


@pytest.mark.slow
def test_killed_sweep_resumes_without_lost_or_duplicated_rows(tmp_path, foam_env):
    path = write_study(tmp_path)
    directory = tmp_path / "killed"
    command = [sys.executable, "-m", "pysilo.cli", "study", str(path), "--dir", str(directory), "--jobs", "2"]
    proc = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    # kill once at least one case has run for a while
    while time.time() < deadline and not list(directory.glob("cases/*/[1-9]*")):
        time.sleep(0.5)
    time.sleep(2.0)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (directory / "table.csv").exists()  # it really died mid-sweep
    study = study_module.load_study(str(path))
    table = study_module.run_study(study, directory, jobs=2)
    assert sorted(table.case) == sorted(s.id for s in study.cases())
    assert table.case.is_unique
    assert (table.status == "completed").sum() == 2


@pytest.mark.parametrize(
    "content, message",
    [
        ({"grid": {"insert.shape": "diamond"}}, "must be a non-empty list"),
        ({"grid": {"insert.shape": ["diamond"]}, "cases": [{}]}, "either grid or cases"),
        ({"grid": {"insert.shape": ["star"]}}, "insert.shape = 'star' is unknown"),
        ({"grid": {"shape": ["diamond"]}}, "must be section.name"),
    ],
)
def test_bad_studies_are_named(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(content))
    with pytest.raises(ConfigError, match=message):
        study_module.load_study(str(path)).cases()


def test_presets_expand():
    shapes = study_module.load_study("shapes").cases()
    assert [c.parameters["insert.shape"] for c in shapes] == [
        "none",
        "diamond",
        "square",
        "circle",
        "triangle_up",
        "triangle_down",
    ]
    sizes = study_module.load_study("sizes").cases()
    assert len(sizes) == 50  # 5 widths x 5 gaps x base and nonlocal
    assert {c.parameters["run.model"] for c in sizes} == {"base", "nonlocal"}
    extensions = study_module.load_study("extensions").cases()
    assert len(extensions) == 24  # 6 shapes x 4 models
    assert {c.parameters["run.model"] for c in extensions} == {"base", "dilatancy", "nonlocal", "both"}
    assert all(c.config["run"]["spin_up"] == 15.0 for c in extensions)


@pytest.mark.slow
def test_sweep_on_a_dask_cluster(tmp_path, foam_env):
    from dask.distributed import LocalCluster

    path = tmp_path / "dask.yaml"
    # and two extensions that continue one spin-up, too short for a Q
    short = {"run.model": "dilatancy", "run.spin_up": 1.0, "run.end_time": 1.5}
    cases = [*CASES[:2], {**short, "rheology.relaxation_strain": 0.5}, {**short, "rheology.relaxation_strain": 1.0}]
    path.write_text(yaml.safe_dump({"name": "dask", "base": SMALL, "cases": cases}))
    study = study_module.load_study(str(path))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        address = cluster.scheduler_address
        table = study_module.run_study(study, tmp_path / "on-dask", scheduler=address)
    assert list(table.status) == ["completed", "completed", "failed", "failed"]
    assert table.Q.iloc[:2].to_numpy() == pytest.approx(NARROW_Q, rel=0.05)
    assert table.reason.iloc[2:].str.contains("steady window").all()
    (spin_up,) = (tmp_path / "on-dask" / "spin-ups").iterdir()
    for spec in study.cases()[2:]:
        continued = case_module.shared_spin_up(tmp_path / "on-dask" / "cases" / spec.id)
        assert continued["folder"] == str(spin_up) and continued["time"] == 1.0


def completed_row(**values) -> dict:
    """A completed case of a study table: made-up figures, `values` on top."""
    return {
        "status": "completed",
        "Q_uncertainty": 0.1,
        "static_above_insert": 0.0,
        "static_rest": 0.01,
        "wall_time": 1.0,
        "steps": 10,
        "cells": 100,
        "cells_across": 128,
        **values,
    }


def size_row(w: float, g: float) -> dict:
    """A case of a width x gap study, with a made-up Q and static fraction."""
    return completed_row(
        case=f"w{w}-g{g}",
        **{"insert.width": w, "insert.gap": g},
        Q=20.0 + 0.1 * w - 0.01 * g,
        static_fraction=0.01 * w,
    )


def test_report_maps_over_insert_width_and_height(tmp_path):
    from pysilo.report import build_report

    rows = [size_row(w, g) for w in (5.0, 10.0, 20.0) for g in (2.0, 10.0, 20.0, 40.0)]
    pd.DataFrame(rows).to_parquet(tmp_path / "table.parquet")
    page = build_report(tmp_path)
    for figure in ("map_Q.png", "map_static_fraction.png"):
        assert figure in page.read_text() and (page.parent / figure).stat().st_size > 5000


def test_report_sets_each_extension_against_the_base_model(tmp_path):
    from pysilo.report import build_report

    shapes = ("none", "diamond", "circle")
    rows = [
        completed_row(
            case=f"{s}-{m}",
            **{"insert.shape": s, "run.model": m},
            model=m,
            Q=(20.0 if m == "base" else 15.0) + i,
            static_fraction=0.02 if m == "base" else 0.1,
        )
        for i, s in enumerate(shapes)
        for m in ("base", "nonlocal")
    ]
    pd.DataFrame(rows).to_parquet(tmp_path / "table.parquet")
    page = build_report(tmp_path).read_text()
    for figure in ("extensions_Q.png", "extensions_static_fraction.png"):
        assert figure in page and (tmp_path / "report" / figure).stat().st_size > 5000
    assert "<th>insert.shape</th>" in page and "<th>run.model</th>" in page
    # Q 15, 16, 17 against 20, 21, 22: ratios 0.75, 0.7619, 0.7727
    ratios = pd.read_csv(tmp_path / "report" / "extension_ratios.csv")
    assert ratios.Q_ratio.to_numpy() == pytest.approx([15 / 20, 16 / 21, 17 / 22], rel=1e-12)
    assert ratios.Q_ratio_uncertainty.iloc[0] == pytest.approx(0.75 * (0.1**2 / 15**2 + 0.1**2 / 20**2) ** 0.5)
    assert ratios.static_rest_change.to_numpy() == pytest.approx([0.0] * 3)
    assert "| diamond | nonlocal | 16.000 | 21.000 | 0.7619 +- " in (tmp_path / "report" / "extensions.md").read_text()


def ratio_cases(ratios: list[float], uncertainty: float) -> pd.DataFrame:
    """Base and nonlocal rows whose Q ratios are `ratios`, each Q known to `uncertainty`."""
    rows = []
    for i, r in enumerate(ratios):
        for model, q in (("base", 30.0), ("nonlocal", 30.0 * r)):
            rows.append(
                completed_row(
                    case=f"s{i}-{model}", model=model, Q=q, Q_uncertainty=uncertainty, **{"insert.shape": f"s{i}"}
                )
            )
    return pd.DataFrame(rows)


def test_extension_spread_finds_the_case_that_breaks_the_pattern():
    from pysilo import extensions

    keys = ["insert.shape"]
    # five ratios agreeing to 0.001 and one 0.02 off, each ratio known to about 0.001
    spread_out = [0.500, 0.501, 0.499, 0.500, 0.520, 0.5005]
    per_case = extensions.ratios(ratio_cases(spread_out, 0.03), keys)
    summary = extensions.spread(per_case, keys).iloc[0]
    assert summary.cases == 6 and summary.Q_ratio_mean == pytest.approx(0.50342, abs=1e-5)
    assert summary.furthest == "s4" and summary.furthest_score > 10 and not summary.pattern_holds
    # the same spread with ten times the uncertainty: no case stands out
    summary = extensions.spread(extensions.ratios(ratio_cases(spread_out, 0.9), keys), keys)
    assert summary.iloc[0].pattern_holds and summary.iloc[0].furthest_score < 3


def test_report_maps_each_model_of_the_size_study(tmp_path):
    from pysilo.report import build_report

    rows = [
        {**size_row(w, g), "case": f"w{w}-g{g}-{m}", "run.model": m, "model": m}
        for w in (5.0, 10.0, 20.0)
        for g in (2.0, 10.0, 20.0)
        for m in ("base", "nonlocal")
    ]
    pd.DataFrame(rows).to_parquet(tmp_path / "table.parquet")
    page = build_report(tmp_path).read_text()
    for model in ("base", "nonlocal"):
        for column in ("Q", "static_fraction"):
            figure = f"map_{column}_{model}.png"
            assert figure in page and (tmp_path / "report" / figure).stat().st_size > 5000


def test_time_step_error_is_looked_up_from_the_study(tmp_path):
    from pysilo.mesh_error import known_dt_error

    study = tmp_path / "timestep.csv"
    study.write_text(
        "variant,solver,cells_across,max_dt,Q,error\n"
        "granular,granularInterFoam,128,0.02,20.6,-0.094\n"
        "interFoam,interFoam,128,0.02,20.6,-0.094\n"
        "granular,granularInterFoam,128,0.0025,22.7,\n"
        "granular-bounded,granularInterFoam,128,0.01,22.7,-0.001\n"
        "dilatancy,granularInterFoam,128,0.02,13.9,0.031\n"
    )
    refined = tmp_path / "refined.csv"
    refined.write_text(
        "variant,solver,cells_across,orifice_refinement,max_dt,Q,error\n"
        "granular,granularInterFoam,128,0,0.02,20.6,-0.094\n"
        "granular,granularInterFoam,128,2,0.02,30.4,0.004\n"
    )
    assert known_dt_error(128, 0.02, path=refined) == pytest.approx(-0.094)
    assert known_dt_error(128, 0.02, orifice_refinement=2, path=refined) == pytest.approx(0.004)
    assert known_dt_error(128, 0.02, orifice_refinement=1, path=refined) is None
    assert known_dt_error(128, 0.02, path=study) == pytest.approx(-0.094)
    assert known_dt_error(128, 0.02, "dilatancy", path=study) == pytest.approx(0.031)  # the model's own
    assert known_dt_error(128, 0.02, "nonlocal", path=study) is None
    assert known_dt_error(128, 0.0025, path=study) is None  # no error column: not measured
    assert known_dt_error(128, 0.01, path=study) is None  # only the default variant counts
    assert known_dt_error(256, 0.02, path=study) is None
    assert known_dt_error(128, 0.02, path=tmp_path / "missing.csv") is None
    # the step is the smaller of max dt's and the Courant limit's: a row is
    # found only at its own limit, and a row without one ran at 0.5
    courant = tmp_path / "courant.csv"
    courant.write_text(
        "variant,solver,cells_across,orifice_refinement,max_dt,max_co,Q,error\n"
        "nonlocal,granularInterFoam,128,2,0.01,0.04,30.1,0.002\n"
        "nonlocal,granularInterFoam,128,2,0.01,,26.3,-0.06\n"
    )
    assert known_dt_error(128, 0.01, "nonlocal", 2, path=courant, max_co=0.04) == pytest.approx(0.002)
    assert known_dt_error(128, 0.01, "nonlocal", 2, path=courant) == pytest.approx(-0.06)
    assert known_dt_error(128, 0.01, "nonlocal", 2, path=courant, max_co=0.02) is None


def test_only_the_default_coupling_gets_the_measured_time_step_error():
    import dataclasses

    from pysilo import config, study
    from pysilo.mesh_error import known_dt_error
    from pysilo.numerics import SILO_NUMERICS

    measured = known_dt_error(128, SILO_NUMERICS.max_delta_t)
    assert measured is not None and abs(measured) < 0.01  # pysilo/data/timestep-study.csv: +0.01%
    default = config.from_mapping({"mesh": {"cells_across": 128, "orifice_refinement": 0}})
    assert study._dt_error(default) == pytest.approx(measured)
    for change in (
        {"consistent": False},
        {"momentum_predictor": True},
        {"max_viscous_number": 40.0},
        {"n_correctors": 4},
        {"pressure_tolerance": 1e-9},
    ):
        other = dataclasses.replace(default, numerics=dataclasses.replace(default.numerics, **change))
        assert study._dt_error(other) is None, change
    refined = dataclasses.replace(default, mesh=dataclasses.replace(default.mesh, orifice_refinement=3))
    assert study._dt_error(refined) is None  # not measured on that mesh
    courant = dataclasses.replace(default, numerics=dataclasses.replace(default.numerics, max_co=0.04))
    assert study._dt_error(courant) is None  # not measured at that Courant limit
    material = dataclasses.replace(default, rheology=dataclasses.replace(default.rheology, mu_s=0.5))
    assert study._dt_error(material) is None  # measured for the default material only
    # an extension's parameter is not the base model's: a base run saved with
    # another dilatation bound keeps its error; a dilatancy run does not
    bound = dataclasses.replace(default, rheology=dataclasses.replace(default.rheology, dilatation_bound=0.2))
    assert study._dt_error(bound) == pytest.approx(measured)
    dilatant = config.from_mapping(
        {"run": {"model": "dilatancy", "spin_up": 15.0}, "rheology": {"dilatation_bound": 0.2}}
    )
    assert study._dt_error(dilatant) is None
    assert study._dt_error(config.from_mapping({"run": {"model": "dilatancy", "spin_up": 15.0}})) is not None
    # a model on a mesh the time-step study has not run it on has no error, not base's
    unmeasured = {"run": {"model": "nonlocal", "spin_up": 15.0}, "mesh": {"orifice_refinement": 1}}
    assert study._dt_error(config.from_mapping(unmeasured)) is None
    # on the default mesh the nonlocal model's own error, at its own step
    nonlocal_error = study._dt_error(config.from_mapping({"run": {"model": "nonlocal", "spin_up": 15.0}}))
    assert nonlocal_error is not None and abs(nonlocal_error) < 0.01


def test_signed_mesh_error_and_reference_are_looked_up(tmp_path):
    from pysilo.mesh_error import mesh_error

    ladder = tmp_path / "ladder.csv"
    ladder.write_text(
        "shape,model,cells_across,orifice_refinement,edge_refinement,half,end_time,Q,Q_error,Q_signed_error,"
        "reference,reference_Q,reference_uncertainty\n"
        "none,base,128,2,0,True,40,30.45,0.148,-0.148,edge family at 128,35.74,0.12\n"
        "none,base,128,0,0,True,40,24.66,0.31,-0.31,edge family at 128,35.74,\n"
    )
    error = mesh_error("none", "base", 128, 2, path=ladder)
    assert error is not None
    assert error.signed == pytest.approx(-0.148)
    assert error.reference == pytest.approx(35.74)
    assert error.reference_uncertainty == pytest.approx(0.12)
    assert 30.45 / (1 + error.signed) == pytest.approx(35.74, rel=1e-3)
    assert mesh_error("none", "base", 128, 0, path=ladder).reference_uncertainty is None
    assert mesh_error("none", "base", 128, 2, 1, path=ladder) is None
    # a ladder without the signed columns gives no reference
    old = tmp_path / "old.csv"
    old.write_text("shape,model,cells_across,orifice_refinement,half,end_time,Q,Q_error,reference\n")
    assert mesh_error("none", "base", 128, 2, path=old) is None


@pytest.mark.slow
def test_extensions_of_one_scene_share_one_spin_up(tmp_path, foam_env):
    """The spin-up is run once for the cases of a scene, and a case that
    continues it gives the Q and the steps of the same case run on its own."""
    from pysilo import config, pipeline, results
    from pysilo import spin_up as spin_up_module

    base = {**SMALL, "insert": {"top": 35.0, "shape": "diamond"}}
    base["run"] = {"end_time": 12.0, "spin_up": 3.0, "stop_tolerance": 0, "model": "dilatancy"}
    # the relaxation strain is the dilatancy's alone: one spin-up for both
    study = study_module.Study("shared", base, {"rheology.relaxation_strain": [0.5, 1.0]})
    table = study_module.run_study(study, tmp_path / "sweep", jobs=2)
    assert list(table.status) == ["completed", "completed"]
    (spin_up,) = (tmp_path / "sweep" / "spin-ups").iterdir()
    done = spin_up_module.finished_spin_up(spin_up)
    assert done["time_name"] == "3" and done["steps"] > 50
    assert (table.shared_spin_up_steps == done["steps"]).all()
    spec = study.cases()[0]
    alone = pipeline.run_silo(config.from_mapping(spec.config), tmp_path / "alone", progress=False).results
    shared = results.load(tmp_path / "sweep" / "cases" / spec.id)
    assert shared.flow_rate.Q == pytest.approx(alone.flow_rate.Q, rel=1e-9)
    assert shared.cost.steps + done["steps"] == alone.cost.steps
    assert alone.cost.shared_spin_up_steps == 0
    # the second case is another material after the same start
    assert table.Q.iloc[1] != pytest.approx(table.Q.iloc[0], rel=1e-3)


def test_the_models_of_a_scene_have_one_spin_up():
    def key(**run):
        data = {"run": {"spin_up": 15.0, **run}}
        return study_module.spin_up_key(config.from_mapping(data))

    from pysilo import config

    # the spin-up is the base model's with its own numerics, whatever the
    # extension's step, correctors and flux coupling
    assert key(model="dilatancy") == key(model="nonlocal") == key(model="both", stop_tolerance=0.002)
    assert key(model="nonlocal") != key(model="nonlocal", spin_up=10.0)
    with_own_correctors = config.from_mapping(
        {"run": {"model": "nonlocal", "spin_up": 15.0}, "numerics": {"n_correctors": 4}}
    )
    assert study_module.spin_up_key(with_own_correctors) != key(model="nonlocal")
    assert key(model="base") is None and key(model="nonlocal", spin_up="auto") is None


def test_a_failed_shared_spin_up_fails_its_cases_with_its_reason(tmp_path):
    spec = study_module.CaseSpec("model-nonlocal", {"run.model": "nonlocal"}, {"run": {"model": "nonlocal"}})
    # run.spin_up auto is the run's own affair: there is no fixed spin-up to share
    spin_up = study_module.run_shared_spin_up(spec, tmp_path / "spin-up")
    assert "run.spin_up = 'auto'" in spin_up.reason
    row = study_module.run_one(spec, tmp_path / "case", spin_up=spin_up)
    assert row["status"] == "failed" and "its shared spin-up" in row["reason"] and "'auto'" in row["reason"]
    assert "'auto'" in (tmp_path / "case" / "failed.json").read_text()
