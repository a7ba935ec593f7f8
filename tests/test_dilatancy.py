"""Pseudo-dilatancy in granularInterFoam (SPEC 4), experimental: the base
model recovered with phi_grad = 0, and the model refused unless asked for.

What SPEC 4 asks beyond this (grain mass conserved over a discharge, a
coarse silo with dilatancy) does not hold yet: docs/dilatancy.md."""

import numpy as np
import pytest

from pysilo import config, validation
from pysilo.fields import latest_time, read_field
from pysilo.rheology import MuIParameters

NARROW_SILO = dict(width=46.875, height=60.9375, fill_height=50.0, cells_across=40)


def test_dilatancy_is_refused_unless_asked_for(monkeypatch):
    monkeypatch.delenv("PYSILO_EXPERIMENTAL", raising=False)
    for model in ("dilatancy", "both"):
        with pytest.raises(config.ConfigError, match=f"run.model = '{model}'.*PYSILO_EXPERIMENTAL"):
            config.from_mapping({"run": {"model": model}})
    assert config.from_mapping({"run": {"model": "nonlocal"}}).model == "nonlocal"


def test_phi_grad_zero_reproduces_the_base_model(tmp_path, foam_env, monkeypatch):
    # eight steps, as for A = 0: round-off grows by about 1.5 per step at the onset
    monkeypatch.setenv("PYSILO_EXPERIMENTAL", "1")
    fields = {}
    for model, params in (("base", MuIParameters()), ("dilatancy", MuIParameters(phi_grad=0.0))):
        result = validation.silo_box(
            tmp_path / model, **NARROW_SILO, end_time=0.02, write_interval=0.0199,
            params=params, model=model,
        )
        last = latest_time(result.case)
        fields[model] = {name: read_field(result.case, name, last) for name in ("U", "p", "alpha.granular")}
    np.testing.assert_allclose(read_field(tmp_path / "dilatancy", "packing", last), 0.6, rtol=1e-9)
    for name, base in fields["base"].items():
        difference = np.abs(fields["dilatancy"][name] - base).max() / np.abs(base).max()
        assert difference < 1e-9, (name, difference)
