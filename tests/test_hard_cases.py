"""Hard cases (docs/solver.md): each completes with bounded fields and
conserved grain mass; none stops, hangs or quietly returns garbage. (That a
failing run stops with OpenFOAM's reason or the watch's diagnosis is
tests/test_run.py's.)"""

import numpy as np
import pytest
from solver_cases import NARROW_SILO

from pysilo import case, config, run
from pysilo.fields import function_object_table, latest_time, read_field
from pysilo.numerics import DILATANT_MODELS

# uniform, as docs/solver.md measured them: the default orifice boxes
# would cover most of this narrow silo's width
NARROW = {
    "silo": dict(NARROW_SILO),
    "insert": {"shape": "none"},
    "mesh": {"cells_across": 40, "orifice_refinement": 0},
    "run": {"end_time": 20.0, "spin_up": 0.0},  # from rest, as measured
}

HARD_CASES = {
    "eta_max 1e5": {"rheology": {"eta_max": 1e5}},
    "insert one cell above the orifice": {
        "insert": {"shape": "square", "width": 9.375, "height": 9.375, "top": None, "gap": 1.171875},
    },
    "orifice of 4 d": {
        "silo": {"width": 48.0, "height": 60.0, "fill_height": 50.0, "orifice": 4.0},
        "mesh": {"cells_across": 96, "orifice_refinement": 0},
        "run": {"end_time": 10.0},
    },
    # from rest with A at once, as measured: the creep at the viscosity cap
    "A = 2": {"run": {"model": "nonlocal", "continuation": 0.0}, "rheology": {"A": 2.0}},
    "phi_grad = 1": {"run": {"model": "dilatancy"}, "rheology": {"phi_grad": 1.0}},
    "maxCo = 1": {"numerics": {"max_co": 1.0, "max_alpha_co": 1.0}},
    "filled to 10 d": {"silo": {**NARROW_SILO, "fill_height": 10.0}},
}


def _merge(base, change):
    merged = {k: dict(v) for k, v in base.items()}
    for section, values in change.items():
        merged.setdefault(section, {}).update(values)
    return merged


def outcome(folder):
    """'completed' with its checks, or the runner's diagnosis."""
    try:
        record = run.run_case(folder, progress=False)
    except run.RunError as failure:
        return {"status": "stopped", "reason": str(failure)}
    settings = config.load(folder / case.CONFIG_NAME)
    # with dilatancy the function objects give grain mass, not volume
    dilatant = settings.model in DILATANT_MODELS
    density = 1.0 if dilatant else settings.rheology.rho_bulk
    volume = function_object_table(folder, "grainMass" if dilatant else "grainVolume")
    flow = function_object_table(folder, "outflow")
    lost = (volume[0, 1] - volume[-1, 1]) * density
    out = np.trapezoid(np.interp(volume[:, 0], flow[:, 0], flow[:, 1]), volume[:, 0]) * density
    last = latest_time(folder)
    alpha = read_field(folder, "alpha.granular", last)
    fields_finite = all(np.isfinite(read_field(folder, n, last)).all() for n in ("U", "p_rgh"))
    packing = read_field(folder, "packing", last) if dilatant else None
    return {
        "status": "completed",
        "packing_range": None if packing is None else (float(packing.min()), float(packing.max())),
        "reached": record.reached_time,
        "steps": record.steps,
        "wall_time": record.wall_time,
        "finite": fields_finite and np.isfinite(alpha).all(),
        "alpha_range": (float(alpha.min()), float(alpha.max())),
        "lost": lost,
        "balance": out / lost - 1 if lost > 0 else 0.0,
        "fill": volume[0, 1] * density,
    }


@pytest.mark.parametrize("name", list(HARD_CASES))
def test_hard_case(tmp_path, foam_env, name):
    folder = case.write_case(config.from_mapping(_merge(NARROW, HARD_CASES[name])), tmp_path / "case")
    result = outcome(folder)
    print(f"\nhard case {name!r}: {result}")
    # every hard case completes with the default coupling: a stop is a regression
    assert result["status"] == "completed", result["reason"]
    assert result["finite"]
    low, high = result["alpha_range"]
    # MULES overshoots by up to 4e-6 by the insert, by 8.8e-5 with the
    # dilatation's source at phi_grad = 1 (docs/solver.md)
    assert -1e-6 <= low and high <= 1 + 1e-4
    # grain mass: what left the silo went out through the orifice
    assert abs(result["lost"] * result["balance"]) <= 0.005 * max(result["lost"], 1e-3 * result["fill"])
    if result["packing_range"] is not None:
        low, high = result["packing_range"]
        assert 0.2 - 1e-9 <= low and high <= 0.6 + 1e-9  # phi_min, phi_max
