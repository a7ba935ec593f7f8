"""Numerical and material settings shared by every case: PIMPLE and time
step, output, and the values of constant/transportProperties. This module is
the one home of their defaults; the templates have none of their own."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Annotated, Literal, get_args

from pydantic import StrictBool

from .rheology import MuIParameters
from .schema import Whole, key, section

#: Air's dynamic viscosity in rho_s d sqrt(g d). The model leaves it open; real air
#: is about 7e-5 for 1 mm grains of 2500 kg/m^3. 1e-3 is kept for a milder
#: contrast with the grains' eta (up to 1800); it is 6 orders below that.
ETA_AIR = 1e-3


#: The GAMG smoothers offered for the pressure (fvSolution p_rgh)
PressureSmoother = Literal["DIC", "GaussSeidel", "symGaussSeidel", "DICGaussSeidel"]
PRESSURE_SMOOTHERS = get_args(PressureSmoother)


@section
class Numerics:
    """PIMPLE and time-step settings of a run; the defaults are a silo's
    with the base model (silo_numerics: the extensions'), from
    benchmarks/timestep_study.py (docs/solver.md): the momentum predictor off
    (its implicit mu(I) stress jams the discharge at this step) and SIMPLEC,
    whose Q at max dt 0.02 equals PISO's at 0.00125 in the reference silo.
    The linear solvers are set for cost (docs/accuracy.md): two pressure
    correctors, one MULES correction, a Gauss-Seidel-smoothed pressure whose
    first corrector stops at a fifth of its initial residual; against three
    correctors, two MULES corrections, DIC and 1%, they move the default
    case's Q by -0.17%. The pressure stays at 1e-8: at 1e-7 the face flux's
    divergence lets alpha overshoot 1 by 1e-4, against 2e-5."""

    momentum_predictor: StrictBool = key(False, "solve the momentum equation before the pressure (PIMPLE)")
    n_outer_correctors: Annotated[int, Whole] = key(1, "PIMPLE's outer correctors a step", ge=1)
    n_correctors: Annotated[int, Whole] = key(2, "pressure correctors a step", ge=1)
    max_co: float = key(0.5, "the largest Courant number a step may reach", gt=0)
    max_alpha_co: float = key(0.5, "the largest Courant number of the interface", gt=0)
    max_delta_t: float = key(0.02, "the largest step", gt=0)
    delta_t: float = key(1e-3, "the first step (and every step without adjust_time_step)", gt=0)
    adjust_time_step: StrictBool = key(True, "size the steps by max_co and max_delta_t")
    consistent: StrictBool = key(
        True,
        "SIMPLEC in the pressure corrector: the mobility of a cell moving with its neighbours, which under "
        "the eta_max cap is about 260 times that of PISO's 1/A at dt 0.02 and 128 across (docs/solver.md)",
    )
    consistent_max_ratio: float = key(
        1e4, "the largest ratio of SIMPLEC's mobility to 1/A (pimpleFoam's 10 undoes most of the gain)", gt=0
    )
    max_viscous_number: float | None = key(
        None, "a bound on the viscous number dt sum(nu |Sf| deltaCoeff)/V", gt=0, null="no bound"
    )
    ddt_phi_coeff: float | None = key(
        None,
        "the face flux's ddtCorr coefficient; 1 makes a steady flux independent of dt (the extensions take it)",
        ge=0,
        le=1,
        null="OpenFOAM's own, 1 - |phi - U_f.S|/|phi|",
    )
    n_alpha_correctors: Annotated[int, Whole] = key(1, "MULES corrections of the phase fraction (nAlphaCorr)", ge=1)
    pressure_smoother: PressureSmoother = key("GaussSeidel", "the smoother of the pressure's GAMG solver")
    pressure_tolerance: float = key(
        1e-8, "the pressure's absolute tolerance, to which the last corrector of a step solves", gt=0, lt=1e-3
    )
    pressure_rel_tol: float = key(
        0.2, "the relative tolerance of the pressure correctors before the last of a step", ge=0, lt=1
    )

    def values(self) -> dict[str, object]:
        """The template values: every key by its own name, OpenFOAM's yes
        and no for the switches."""
        return {
            f.name: ("yes" if value else "no") if isinstance(value := getattr(self, f.name), bool) else value
            for f in fields(self)
        }


#: The default numerics of silo runs (the base model's)
SILO_NUMERICS = Numerics()
#: interFoam's own settings, for the solver's checks against known answers
#: (the incline, the sheared layer, the collapsing column)
INTERFOAM_NUMERICS = Numerics(
    momentum_predictor=True,
    n_correctors=3,
    max_delta_t=0.05,
    consistent=False,
    n_alpha_correctors=2,
    pressure_smoother="DIC",
    pressure_rel_tol=0.01,
)

#: The Courant limit of a mesh refined at the orifice's edges
#: (mesh.edge_refinement above 0), unless numerics.max_co is set: the edge
#: family's Q converges in the step there, the default 0.5 is 1% to 5% low
#: (docs/accuracy.md)
EDGE_FAMILY_MAX_CO = 0.125

#: The default step of the models with the nonlocal fluidity: a Courant
#: number of 0.04, and dt at most 0.01. Above a Courant number of about 0.05
#: the fluidity, solved once a step from the step before's velocity, is
#: unstable, and corrected within the step it is steady but leaves the state
#: reached from rest: Q is 9% and 12% low at 0.06 and 0.08 on the default
#: mesh, 10% to 18% at 0.06 to 0.08 on 128 uniform; at 0.04, with the ddtCorr
#: coefficient below, it is within 0.5% of its dt -> 0 value on both
#: (docs/extensions.md, "Why a larger step fails")
NONLOCAL_MAX_CO = 0.04
NONLOCAL_MAX_DELTA_T = 0.01
#: The nonlocal models keep three pressure correctors: with two their
#: default step is unstable on 128 uniform (Q 5.9% low, the outflow
#: oscillating by 2.5%; docs/accuracy.md, "The linear solvers' settings")
NONLOCAL_N_CORRECTORS = 3
#: The nonlocal models' ddtCorr coupling coefficient (Numerics.ddt_phi_coeff).
#: With OpenFOAM's own, on 128 uniform below the step's stability limit, Q
#: falls by 0.7% at each halving of the step (22.82, 22.66, 22.50 at Courant
#: numbers 0.04, 0.02, 0.01) and no dt -> 0 value is in sight; with 1 it
#: converges (22.74, 22.70, 22.67; docs/extensions.md, "The time step")
NONLOCAL_DDT_PHI_COEFF = 1.0

#: The dilatant models' ddtCorr coupling coefficient (Numerics.ddt_phi_coeff)
#: and their largest step. With the coefficient 1, on the default mesh
#: (reference silo, after a spin-up), Q converges at first order as the step
#: halves (14.244, 14.178, 14.138 at max dt 0.01 to 0.0025) and is within
#: 1% of its dt -> 0 value from max dt 0.005 (+0.6%; docs/extensions.md)
DILATANT_DDT_PHI_COEFF = 1.0
DILATANT_MAX_DELTA_T = 0.005


#: The file whose appearance in a case makes its solver write its time and
#: stop (controlDict's abort function object; pysilo.run creates it). Not a
#: signal: OpenFOAM's stopAtWriteNow handler writes inside the handler and
#: deadlocked the solver in a futex wait when it arrived inside malloc.
STOP_FILE = "pysilo.stop"


@dataclass(frozen=True)
class Output:
    """What a case writes: controlDict's write settings and function objects."""

    write_control: str = "adjustable"
    write_format: str = "binary"
    write_precision: int = 12
    #: controlDict's functions entries (the silo's: '#include "siloFunctions"')
    functions: str = ""

    def values(self) -> dict[str, object]:
        return {
            "write_control": self.write_control,
            "write_format": self.write_format,
            "write_precision": self.write_precision,
            "functions": self.functions,
            "stop_file": STOP_FILE,
        }


#: The rheology models (docs/model.md) and what each switches on.
Model = Literal["base", "dilatancy", "nonlocal", "both"]
MODELS = get_args(Model)
#: the models with the pseudo-dilatancy, and those with the nonlocal fluidity
DILATANT_MODELS = ("dilatancy", "both")
NONLOCAL_MODELS = ("nonlocal", "both")


def silo_numerics(model: str = "base") -> Numerics:
    """The default numerics of a silo run with `model`: SILO_NUMERICS, with
    the nonlocal models' smaller step and three pressure correctors, the flux
    correction coefficient of 1 of the nonlocal and the dilatant models, and
    the dilatant models' step of at most 0.005."""
    numerics = SILO_NUMERICS
    if model in NONLOCAL_MODELS:
        numerics = replace(
            numerics,
            max_co=NONLOCAL_MAX_CO,
            max_delta_t=NONLOCAL_MAX_DELTA_T,
            n_correctors=NONLOCAL_N_CORRECTORS,
            ddt_phi_coeff=NONLOCAL_DDT_PHI_COEFF,
        )
    if model in DILATANT_MODELS:
        numerics = replace(
            numerics,
            ddt_phi_coeff=DILATANT_DDT_PHI_COEFF,
            max_delta_t=min(numerics.max_delta_t, DILATANT_MAX_DELTA_T),
        )
    return numerics


def transport_values(
    params: MuIParameters,
    eta_air: float = ETA_AIR,
    granular_model: str = "muI",
    nu_granular: float | None = None,
    model: str = "base",
    continuation: tuple[float, float] = (0.0, 0.0),
    dilatancy_onset: tuple[float, float] = (0.0, 0.0),
) -> dict[str, object]:
    """Template values of constant/transportProperties (and 0/fluidity);
    `continuation` is the nonlocal A's rise and `dilatancy_onset` phi_grad's
    (each its time, and when it starts)."""
    if model not in MODELS:
        raise ValueError(f"model = {model!r} is unknown; allowed: {', '.join(MODELS)}")
    nonlocal_model = model in NONLOCAL_MODELS
    if nonlocal_model and granular_model == "muI":
        granular_model = "muINonlocal"
    values: dict[str, object] = {
        "model": model,
        "granular_model": granular_model,
        "nonlocal": nonlocal_model,
        "dilatancy": model in DILATANT_MODELS,
        "phi_max": params.phi_max,
        "phi_min": params.phi_min,
        "phi_grad": params.phi_grad,
        "relaxation_strain": params.relaxation_strain,
        "dilatation_bound": params.dilatation_bound,
        "unresolved_layers": params.unresolved_layers,
        "A": params.A,
        "continuation_time": continuation[0],
        "continuation_start": continuation[1],
        "onset_time": dilatancy_onset[0],
        "onset_start": dilatancy_onset[1],
        "g_insert": params.g_insert,
        "mu_s": params.mu_s,
        "dmu": params.dmu,
        "I_0": params.I_0,
        "d": params.d,
        "rho_s": params.rho_s,
        "eta_max": params.eta_max,
        "eta_min": params.eta_min,
        "gamma_dot_min": params.gamma_dot_min,
        "rho_granular": params.rho_bulk,
        "rho_air": params.rho_air,
        "nu_air": eta_air / params.rho_air,
    }
    if granular_model not in ("muI", "muINonlocal"):
        if nu_granular is None:
            raise ValueError("nu_granular is needed when granular_model is not muI")
        values["nu_granular"] = nu_granular
    return values
