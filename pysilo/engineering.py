"""A run's results in an engineer's units, where its material gives the
scale (units.Material): the mass discharge rate, the time to empty, the
static (dead-zone) mass and where it sits, and the flow pattern."""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import mesh_error
from .results import Results

#: The share of the walls in contact with the grains where the grains move
#: above which a silo discharges in mass flow (Jenike's definition: every
#: grain moves whenever any is drawn), below it in funnel flow
MASS_FLOW_WALL_SHARE = 0.95

#: The fractions of the fill whose emptying time the results give
EMPTYING_FRACTIONS = (0.5, 0.9)


@dataclass(frozen=True)
class Engineering:
    """SI figures of one run. A planar silo's masses and rates are per metre
    of depth (`per_depth`); an axisymmetric silo's are the whole silo's."""

    material: str
    per_depth: bool
    mass_rate: float
    """The grains' discharge, kg/s (per metre of depth where per_depth)."""
    mass_rate_uncertainty: float
    mass_rate_mesh_corrected: float | None
    """At the converged mesh's Q where the mesh error of this scene is known."""
    fill_mass: float
    """The grains filled in, kg (per metre of depth)."""
    emptying_time: dict[str, float]
    """Seconds to discharge each fraction of the fill at the steady rate
    (the rate does not depend on the fill height while the silo is well
    filled, so the figure is a lower bound near the end)."""
    static_mass: float
    """The grains at rest at the static fraction's time, kg (per metre)."""
    static_mass_by_zone: dict[str, float]
    flow_pattern: str
    """"mass flow" where the grains move along at least
    MASS_FLOW_WALL_SHARE of the walls, else "funnel flow"."""
    wall_moving_share: float

    @property
    def unit(self) -> str:
        return "kg/(s m)" if self.per_depth else "kg/s"

    @property
    def mass_unit(self) -> str:
        return "kg/m" if self.per_depth else "kg"


def engineering(results: Results) -> Engineering:
    """The SI figures of `results`, whose configuration names a material."""
    config = results.config
    material = config.material
    if material is None:
        raise ValueError("the results have no material: give one (material: ...) for SI figures")
    # Q is a volume per time in a cylinder and a 3d bin, per unit depth in a planar silo
    volume_rate = config.scene.silo.axisymmetric or config.scene.silo.is_3d
    q = results.flow_rate
    bulk_mass = material.mass_rate(1.0, volume_rate) * material.time  # kg per unit of bulk area or volume
    error = mesh_error.estimate(config)
    corrected = None if error.signed is None else material.mass_rate(error.corrected(q.Q), volume_rate)
    s = results.static_fraction
    static_bulk = s.total * results.bulk_at_static
    return Engineering(
        material=material.name,
        per_depth=not volume_rate,
        mass_rate=material.mass_rate(q.Q, volume_rate),
        mass_rate_uncertainty=material.mass_rate(q.uncertainty, volume_rate),
        mass_rate_mesh_corrected=corrected,
        fill_mass=results.fill_bulk * bulk_mass,
        emptying_time={
            f"{fraction:g}": fraction * results.fill_bulk / q.Q * material.time if q.Q > 0 else math.inf
            for fraction in EMPTYING_FRACTIONS
        },
        static_mass=static_bulk * bulk_mass,
        static_mass_by_zone={k: share * results.bulk_at_static * bulk_mass for k, share in s.zones.items()},
        flow_pattern="mass flow" if s.wall_moving_share >= MASS_FLOW_WALL_SHARE else "funnel flow",
        wall_moving_share=s.wall_moving_share,
    )


def summary(results: Results) -> str:
    """The printed lines of the SI figures."""
    e = engineering(results)
    m = results.config.material
    assert m is not None
    corrected = f" (at the converged mesh {e.mass_rate_mesh_corrected:.3g})" if e.mass_rate_mesh_corrected else ""
    times = ", ".join(f"{100 * float(k):.0f}% in {_duration(v)}" for k, v in e.emptying_time.items())
    zones = ", ".join(f"{k.replace('_', ' ')} {v:.3g}" for k, v in e.static_mass_by_zone.items() if v > 0)
    return (
        f"  in SI ({e.material}: d = {1e3 * m.d:g} mm, rho_s = {m.rho_s:g} kg/m^3): discharge "
        f"{e.mass_rate:.3g} +- {e.mass_rate_uncertainty:.2g} {e.unit}{corrected}; fill {e.fill_mass:.3g} "
        f"{e.mass_unit}, emptied {times} at that rate\n"
        f"  static mass {e.static_mass:.3g} {e.mass_unit}" + (f" ({zones})" if zones else "") + f"; {e.flow_pattern} "
        f"(the grains move along {100 * e.wall_moving_share:.0f}% of the walls; mass flow from "
        f"{100 * MASS_FLOW_WALL_SHARE:.0f}%)"
    )


def _duration(seconds: float) -> str:
    if seconds >= 7200:
        return f"{seconds / 3600:.3g} h"
    if seconds >= 120:
        return f"{seconds / 60:.3g} min"
    return f"{seconds:.3g} s"
