"""Axisymmetric silos: the half domain turned about the axis as a wedge."""

import math

import numpy as np
import pytest
from solver_cases import NARROW_SILO

from pysilo import case, config, foam, post, run
from pysilo.fields import cell_centres, function_object_table, read_field, write_internal_field


def axisymmetric(silo: dict | None = None, insert: dict | None = None, **mesh) -> config.RunConfig:
    return config.from_mapping(
        {
            "silo": {"geometry": "axisymmetric", **(silo or {})},
            "insert": insert or {"shape": "none"},
            "mesh": mesh,
            "run": {"end_time": 30.0, "stop_tolerance": 0.0},
        }
    )


def test_the_wedge_holds_the_cylinder_and_the_cone(tmp_path, foam_env):
    flat = axisymmetric()
    assert flat.domain == "wedge" and flat.mesh.half
    folder = case.write_case(flat, tmp_path / "flat")
    quality = case.mesh_quality(flat, folder)
    assert quality.ok
    # the cells' volumes, scaled to the whole silo, against pi R^2 H
    assert quality.area_error < 1e-3
    assert flat.scene.silo.volume == pytest.approx(math.pi * 75**2 * 150)
    # a cone insert above a 30 degree conical hopper: both cut exactly
    cone = axisymmetric({"hopper_angle": 30.0}, {"shape": "triangle_up"})
    folder = case.write_case(cone, tmp_path / "cone")
    quality = case.mesh_quality(cone, folder)
    assert quality.ok
    assert quality.area_error < 1e-5
    expected = math.pi * (9.375**2) * 9.375 / 3  # the cone: base radius W, height W
    assert quality.insert_area == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize(
    "data, message",
    [
        ({"insert": {"shape": "diamond", "x": 50}}, "axisymmetric.* insert.x = 50 is off the axis x = 75"),
        ({"mesh": {"half": False}}, "axisymmetric' is meshed as a wedge of the half domain; leave mesh.half"),
        ({"silo": {"geometry": "spherical"}}, "silo.geometry = 'spherical' is unknown; allowed: planar, axisymmetric"),
    ],
)
def test_what_an_axisymmetric_silo_cannot_be_is_refused(data, message):
    silo = {"geometry": "axisymmetric", **data.get("silo", {})}
    with pytest.raises(config.ConfigError, match=message):
        config.from_mapping({**data, "silo": silo})


def test_the_strain_rate_holds_the_hoop_strain(tmp_path, foam_env):
    # a radial flow u_r = c r: d(u_r)/dr = c and the hoop strain u_r/r = c,
    # so |gd| = sqrt(2 D:D) = 2c; in the planar silo the same field has no
    # hoop strain and |gd| = sqrt(2) c
    c = 0.01
    shear = {}
    for geometry in ("axisymmetric", "planar"):
        settings = config.from_mapping(
            {
                "silo": {**NARROW_SILO, "geometry": geometry},
                "insert": {"shape": "none"},
                "mesh": {"cells_across": 40, "orifice_refinement": 0, "half": True},
            }
        )
        folder = case.write_case(settings, tmp_path / geometry)
        centres = cell_centres(folder)
        r = settings.scene.silo.axis - centres[:, 0]
        velocity = np.zeros((len(r), 3))
        velocity[:, 0] = -c * r  # outwards, away from the axis at the right
        write_internal_field(folder, "U", "0", velocity)
        foam.run(["postProcess", "-func", "grad(U)", "-time", "0"], folder, log_name="gradU")
        gradient = read_field(folder, "grad(U)", "0").reshape(-1, 3, 3)
        strain = 0.5 * (gradient + gradient.transpose(0, 2, 1))
        rate = np.sqrt(2 * np.einsum("cij,cij->c", strain, strain))
        # away from the walls, the base, the top and the axis's first cells
        dx = settings.scene.silo.width / 40
        inner = (r > 2 * dx) & (r < settings.scene.silo.axis - 2 * dx)
        inner &= (centres[:, 1] > 2 * dx) & (centres[:, 1] < 50)
        shear[geometry] = np.median(rate[inner]), np.ptp(rate[inner])
    assert shear["axisymmetric"][0] == pytest.approx(2 * c, rel=1e-3)
    assert shear["axisymmetric"][1] < 1e-3 * c
    assert shear["planar"][0] == pytest.approx(math.sqrt(2) * c, rel=1e-3)


def test_a_coarse_axisymmetric_discharge_conserves_the_grains(tmp_path, foam_env):
    settings = axisymmetric({**NARROW_SILO, "geometry": "axisymmetric"}, cells_across=40, orifice_refinement=0)
    folder = case.write_case(settings, tmp_path / "narrow")
    record = run.run_case(folder, progress=False)
    assert record.status == "completed"
    results = post.post_process(folder, record)
    # Q is the whole cylinder's volume rate: measured 116.4 (against the
    # planar narrow silo's 25.3 per unit depth)
    assert 80 < results.flow_rate.Q < 160
    volume = function_object_table(folder, "grainVolume")
    outflow = function_object_table(folder, "outflow")
    lost = volume[0, 1] - volume[-1, 1]
    drained = np.trapezoid(np.interp(volume[:, 0], outflow[:, 0], outflow[:, 1]), volume[:, 0])
    assert lost > 0.03 * volume[0, 1]  # a cylinder drains a small share of itself by t = 30
    assert drained == pytest.approx(lost, rel=0.005)
    # the fill, scaled to the whole silo, is the cylinder below the fill
    # (the cells whose centres are below it)
    silo = settings.scene.silo
    dx = silo.width / 40
    fill = np.floor(silo.fill_height / dx + 0.5) * dx
    assert volume[0, 1] / settings.domain_share == pytest.approx(math.pi * (silo.width / 2) ** 2 * fill, rel=1e-6)
