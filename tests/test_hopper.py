"""A hopper's discharge: the narrow silo (docs/model.md) with a flat base and
with 30 degree hopper walls, coarse and uniform, on the half domain."""

import numpy as np
import pytest
from solver_cases import NARROW_SILO

from pysilo import case, config, post, run
from pysilo.fields import function_object_table


def discharge(folder, hopper_angle: float):
    c = config.from_mapping(
        {
            "silo": {**NARROW_SILO, "hopper_angle": hopper_angle},
            "insert": {"shape": "none"},
            "mesh": {"cells_across": 40, "orifice_refinement": 0},
            "run": {"end_time": 30.0, "stop_tolerance": 0.0},
        }
    )
    assert c.mesh.half
    case.write_case(c, folder)
    record = run.run_case(folder, progress=False)
    assert record.status == "completed"
    return c, post.post_process(folder, record)


def test_steep_hopper_walls_discharge_faster_and_leave_no_dead_zone(tmp_path, foam_env):
    # measured: Q 25.34 flat, 35.18 at 30 degrees; static fractions 0.031 and 0
    _, flat = discharge(tmp_path / "flat", 90.0)
    hopper_config, hopper = discharge(tmp_path / "hopper", 30.0)
    assert hopper.flow_rate.Q > 1.25 * flat.flow_rate.Q
    assert flat.static_fraction.total > 0.01
    assert hopper.static_fraction.total < 0.2 * flat.static_fraction.total
    # what left the silo went out through the orifice: the grain volume's
    # loss against the integrated outflow, within 1%
    volume = function_object_table(tmp_path / "hopper", "grainVolume")
    outflow = function_object_table(tmp_path / "hopper", "outflow")
    lost = volume[0, 1] - volume[-1, 1]
    drained = np.trapezoid(np.interp(volume[:, 0], outflow[:, 0], outflow[:, 1]), volume[:, 0])
    assert lost > 0.2 * volume[0, 1]
    assert drained == pytest.approx(lost, rel=0.01)
    # the fill starts as the silo's area below the fill (the cells whose
    # centres are below it) less what the hopper walls cut off (half domain)
    silo = hopper_config.scene.silo
    dx = silo.width / 40
    fill = np.floor(silo.fill_height / dx + 0.5) * dx
    below_fill = fill * silo.width - 0.5 * (silo.width - silo.orifice) * silo.hopper_height
    assert volume[0, 1] == pytest.approx(0.5 * below_fill, rel=1e-3)
