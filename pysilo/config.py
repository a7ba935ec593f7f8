"""A run's configuration: one typed object, validated once, from a file or a dict.

File form (YAML or TOML), every key optional:

    silo:     {width: 150, height: 150, fill_height: 135, orifice: 9.375, hopper_angle: 90, geometry: planar}
    insert:   {shape: diamond, width: 9.375, height: 9.375, x: 75, top: 75}
    inserts:  [{shape: diamond, x: 50, top: 75}, {shape: circle, x: 100, top: 60}]   # instead: several
    mesh:     {cells_across: 128, refinement: 1}
    rheology: {mu_s: 0.62, dmu: 0.48, I_0: 0.6, eta_max: 1800, phi_max: 0.6, ...}
    numerics: {momentum_predictor: false, max_co: 0.5, max_delta_t: 0.02, ...}
    run:      {end_time: 80, eta_air: 0.001, model: base, stop_tolerance: 0.01}
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from . import schema, units
from .bin_mesh import bin_values, cylinder_values
from .geometry import WEDGE_ANGLE, GeometryError, Insert, Scene, Silo
from .mesh import MeshSettings, mesh_values, resolve_half
from .numerics import (
    DILATANT_MODELS,
    EDGE_FAMILY_MAX_CO,
    ETA_AIR,
    NONLOCAL_MODELS,
    SILO_NUMERICS,
    Model,
    Numerics,
    silo_numerics,
)
from .rheology import MuIParameters

#: run.continuation from rest where the file does not set it: jumped to A
#: from rest the nonlocal models creep at the viscosity cap (a static zone is
#: the rate form's fixed point), so A rises while the flow starts. After a
#: spin-up A is taken at once: both starts reach the state a discharge from
#: rest reaches (docs/extensions.md, "The start and the steady states").
FROM_REST_CONTINUATION = 8.0

#: run.dilatancy_onset of `both` after a spin-up with A at once, where the
#: file does not set it: the dilatancy taken at once on the spin-up's flow,
#: together with A, can arrest the silo (the narrow silo after a spin-up to
#: 15), and a rise of phi_grad over 1 to 8 lands on the state from rest.
BOTH_DILATANCY_ONSET = 5.0


#: run.spin_up's value for a spin-up that lasts until the base model's rate has settled
AUTO = "auto"


class ConfigError(ValueError):
    """A configuration that cannot run; the message names the key and the value."""


@schema.section
class RunSection:
    """The `run` section: each key's type, default and range. What relates
    them (the spin-up within the run, a ramp only for a model that has it)
    is RunConfig.validate's."""

    end_time: float = schema.key(80.0, "the simulated time the run ends at, unless the automatic stop ends it", gt=0)
    eta_air: float = schema.key(ETA_AIR, "the air's dynamic viscosity", gt=0)
    model: Model = schema.key("base", "the rheology: base, dilatancy, nonlocal or both (docs/extensions.md)")
    stop_tolerance: float = schema.key(
        0.01, "stop once Q has converged within this relative tolerance (0: run to end_time)", ge=0, lt=1
    )
    spin_up: float | str = schema.key(
        AUTO,
        "an extension's base-model spin-up: until its rate settles, for a time, or none (from rest)",
        allowed='a time in [0, end_time), or "auto"',
    )
    continuation: float | None = schema.key(
        None, "the time over which the nonlocal A rises from 0", null="8 from rest, 0 after a spin-up"
    )
    dilatancy_onset: float | None = schema.key(
        None, "the time over which the dilatancy's phi_grad rises from 0", null="5 for both after a spin-up, else 0"
    )


#: The run section's defaults, which RunConfig's fields take
RUN = RunSection()


@dataclass(frozen=True)
class RunConfig:
    scene: Scene = field(default_factory=Scene)
    mesh: MeshSettings = field(default_factory=MeshSettings)
    rheology: MuIParameters = field(default_factory=MuIParameters)
    numerics: Numerics | None = None
    """None: the model's defaults (numerics.silo_numerics)."""
    end_time: float = RUN.end_time
    eta_air: float = RUN.eta_air
    model: str = RUN.model
    stop_tolerance: float = RUN.stop_tolerance
    """Stop once Q has converged within this relative tolerance (0: run to
    end_time). 0.01 stopped the default diamond at t = 35 with Q 0.02% from
    its value at t = 80 (README)."""
    spin_up: float | str = RUN.spin_up
    """For an extension: "auto", the base model first, until its outflow rate
    has settled (watches.SettlingWatch), then the extension; or the simulated
    time the base model runs first (0: the extension from rest). Nothing for
    the base model itself. From rest with A at once the capped nonlocal model
    creeps; from a flowing state it flows, and reaches the state that a start
    from rest with A rising reaches (docs/extensions.md, "The start")."""
    continuation: float | None = RUN.continuation
    """For the nonlocal models: the simulated time over which the nonlocal
    amplitude A rises linearly from 0 (the local model) to rheology.A, from
    the model's start (the spin-up's end, or t = 0); 0: A throughout; None:
    the default, FROM_REST_CONTINUATION from rest and 0 after a spin-up,
    which reach one state, the one a discharge from rest reaches. A rise
    after a spin-up continues the local model's flow into another steady
    state (docs/extensions.md, "The start"), a choice the results name."""
    dilatancy_onset: float | None = RUN.dilatancy_onset
    """For the dilatant models: the simulated time over which the dilatancy's
    phi_grad rises linearly from 0 to rheology.phi_grad, from the model's
    start; 0: at once; None: the default, BOTH_DILATANCY_ONSET for `both`
    after a spin-up with A at once, 0 otherwise."""

    material: units.Material | None = None
    """The grains' size and density, which give the results in SI units
    (None: dimensionless only)."""

    def __post_init__(self) -> None:
        from_rest = self.model != "base" and not self.has_spin_up
        if self.continuation is None:
            rise = FROM_REST_CONTINUATION if from_rest and self.model in NONLOCAL_MODELS else 0.0
            object.__setattr__(self, "continuation", rise)
        if self.dilatancy_onset is None:
            jump = self.model == "both" and not from_rest and self.continuation == 0
            object.__setattr__(self, "dilatancy_onset", BOTH_DILATANCY_ONSET if jump else 0.0)
        if self.numerics is None:
            object.__setattr__(self, "numerics", silo_numerics(self.model))
        # the half domain wherever the scene allows it, unless the file says
        object.__setattr__(self, "mesh", resolve_half(self.scene, self.mesh))

    @property
    def domain(self) -> str:
        """'half' (the left half, mirrored: a symmetric scene), 'full', or
        'wedge' (an axisymmetric silo's half domain turned about its axis);
        a 3d bin's 'quarter', 'half' or 'full' by the mirror planes it has."""
        if self.scene.silo.axisymmetric:
            return "wedge"
        if self.scene.silo.is_3d:
            return {0: "full", 1: "half", 2: "quarter"}[len(self.symmetry_planes)]
        return "half" if self.mesh.half else "full"

    def mesh_values(self) -> dict[str, object]:
        """The mesh's template values: the planar or axisymmetric silo's, or a 3d bin's."""
        if not self.scene.silo.is_3d:
            return mesh_values(self.scene, self.mesh)
        self.scene.validate()
        self.mesh.validate()
        if self.scene.silo.section == "circle":
            return cylinder_values(self.scene, self.mesh, self.symmetry_planes)
        return bin_values(self.scene, self.mesh, self.symmetry_planes)

    @property
    def symmetry_planes(self) -> tuple[str, ...]:
        """The mirror planes the mesh ends at: "x" (the half domain's axis, or
        a 3d bin's plane across its width's middle) and "z" (a 3d bin's across
        its depth's middle)."""
        if not self.mesh.half:
            return ()
        return self.scene.silo.bin_symmetry if self.scene.silo.is_3d else ("x",)

    @property
    def domain_share(self) -> float:
        """The share of the silo's grains that the mesh holds: 1 (full), 1/2
        (half), or sin(angle)/(2 pi) (the wedge, whose cells hold their
        meridional areas times r sin(angle))."""
        if self.scene.silo.axisymmetric:
            return math.sin(math.radians(WEDGE_ANGLE)) / (2 * math.pi)
        return 0.5 ** len(self.symmetry_planes)

    @property
    def has_spin_up(self) -> bool:
        """Whether this run starts with the base model: an extension with
        run.spin_up "auto" or > 0."""
        if self.spin_up == AUTO:
            return self.model != "base"
        spin_up = self.spin_up if isinstance(self.spin_up, (int, float)) else 0.0
        return self.model != "base" and spin_up > 0

    @property
    def spin_up_time(self) -> float:
        """The fixed spin-up this run makes: run.spin_up for an extension, 0 for
        base; for "auto" the time is the case's (case.switch_time)."""
        if self.model == "base" or self.spin_up == AUTO:
            return 0.0
        return float(self.spin_up)

    @property
    def start(self) -> str:
        """How the model starts and which of the nonlocal models' steady
        states that reaches, as the results name it ("" for the base model)."""
        if self.model == "base":
            return ""
        onset = f", the dilatancy rising over {self.dilatancy_onset:g}" if self.dilatancy_onset else ""
        if self.model not in NONLOCAL_MODELS:
            return ("after a base-model spin-up" if self.has_spin_up else "from rest") + onset
        if not self.has_spin_up:
            if self.continuation == 0:
                return (
                    "from rest, A at once: the rate form creeps at the viscosity cap (a static zone is its "
                    "fixed point; run.continuation > 0 lets it yield)"
                )
            return f"from rest, A rising over {self.continuation:g}{onset}: the state a discharge from rest reaches"
        if self.continuation == 0:
            return f"after a base-model spin-up, A at once{onset}: the state a discharge from rest reaches"
        return (
            f"after a base-model spin-up, A rising over {self.continuation:g}{onset}: the steady state continued "
            "from the local model's flow, not the one a discharge from rest reaches (run.continuation)"
        )

    def spin_up_config(self) -> RunConfig:
        """The configuration of `config`'s spin-up: the base model to run.spin_up
        (for "auto", at most to end_time: the run stops it once the rate has
        settled), with the base model's step limits (an extension's own may be
        smaller) and its numerics wherever `config` keeps its model's defaults
        (an extension's correctors and flux coupling are not the base model's;
        the settings a user gave are kept). So the spin-ups of every model of
        one scene are one run, which a study makes once (pysilo.study)."""
        own = silo_numerics(self.model)
        base = silo_numerics("base")
        defaults = {
            f.name: getattr(base, f.name)
            for f in dataclasses.fields(base)
            if getattr(self.numerics, f.name) == getattr(own, f.name)
        }
        step = {"max_co": base.max_co, "max_delta_t": base.max_delta_t}
        numerics = dataclasses.replace(self.numerics, **(defaults | step))
        return dataclasses.replace(
            self,
            model="base",
            spin_up=0.0,
            continuation=0.0,
            dilatancy_onset=0.0,
            end_time=self.spin_up_time or self.end_time,
            numerics=numerics,
        )

    def validate(self) -> RunConfig:
        try:
            self.scene.validate()
            self.mesh.validate()
            self.mesh_values()
        except GeometryError as exc:
            raise ConfigError(str(exc)) from exc
        run = {f.name: getattr(self, f.name) for f in dataclasses.fields(RunSection)}
        _build("run", RunSection, run)
        if self.spin_up != AUTO and (
            not isinstance(self.spin_up, (int, float))
            or isinstance(self.spin_up, bool)
            or not 0 <= self.spin_up < self.end_time
        ):
            raise ConfigError(
                f"run.spin_up = {self.spin_up!r} must be in [0, end_time = {self.end_time}) or {AUTO!r} "
                "(until the base model's outflow has settled)"
            )
        self._check_rise("continuation", "the nonlocal A", NONLOCAL_MODELS, at_zero="the nonlocal A throughout")
        self._check_rise("dilatancy_onset", "the dilatancy", DILATANT_MODELS, at_zero="the dilatancy at once")
        onset = self.dilatancy_onset
        if self.model == "both" and self.has_spin_up and self.continuation == 0 and onset == 0:
            raise ConfigError(
                "run.dilatancy_onset = 0 with run.continuation = 0 after a spin-up: the dilatancy and the "
                "nonlocal A taken at once on the spin-up's flow can arrest the silo (the narrow silo after a "
                f"spin-up to 15 creeps at 1/40 of its rate); allowed: run.dilatancy_onset > 0 (default "
                f"{BOTH_DILATANCY_ONSET:g}), a run.continuation > 0, or run.spin_up = 0"
            )
        r = self.rheology
        if not r.phi_min <= r.phi_max:
            raise ConfigError(f"rheology.phi_min = {r.phi_min!r} must be in (0, phi_max = {r.phi_max}]")
        return self

    def _check_rise(self, name: str, what: str, models: tuple[str, ...], at_zero: str) -> None:
        """run.NAME, the time over which `what` rises from 0 at the model's
        start: within the run, and only for the `models` that have it."""
        value = getattr(self, name)
        span = self.end_time - self.spin_up_time
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not 0 <= value < span:
            raise ConfigError(
                f"run.{name} = {value!r} must be a time in [0, end_time - spin_up = {span:g}) (0: {at_zero})"
            )
        if value > 0 and self.model not in models:
            raise ConfigError(
                f"run.{name} = {value!r} ramps {what}, which run.model = {self.model!r} does not have; "
                f"allowed with: {', '.join(models)}"
            )

    def to_mapping(self) -> dict[str, Any]:
        def mapping(insert: Insert) -> dict[str, Any]:
            values = dataclasses.asdict(insert)
            if values["vertices"] is not None:
                values["vertices"] = [list(v) for v in values["vertices"]]
            return values

        scene = self.scene
        inserts = (
            {"inserts": [mapping(i) for i in (scene.insert, *scene.more_inserts)]}
            if scene.more_inserts
            else {"insert": mapping(scene.insert)}
        )
        return {
            "silo": dataclasses.asdict(self.scene.silo),
            **inserts,
            "mesh": dataclasses.asdict(self.mesh),
            "rheology": dataclasses.asdict(self.rheology),
            "numerics": dataclasses.asdict(self.numerics),
            "run": {
                "end_time": self.end_time,
                "eta_air": self.eta_air,
                "model": self.model,
                "stop_tolerance": self.stop_tolerance,
                "spin_up": self.spin_up,
                "continuation": self.continuation,
                "dilatancy_onset": self.dilatancy_onset,
            },
        } | ({"material": self.material.to_mapping()} if self.material else {})


def set_dotted(data: dict[str, Any], key: str, value: Any, what: str = "key") -> None:
    """Set `section.name` (a study's grid key, an optimiser's space key, the
    command line's --set) to `value` in a configuration mapping."""
    section, dot, name = key.strip().partition(".")
    if not dot or not section or not name or "." in name:
        raise ConfigError(f"{what} {key!r} must be section.name, e.g. insert.width")
    data.setdefault(section, {})[name] = value


def apply_setting(data: dict[str, Any], item: str) -> None:
    """Set `section.name=value` (the command line's --set) in a configuration
    mapping, the value read as YAML (numbers, lists, null)."""
    key, sep, text = item.partition("=")
    if not sep or key.count(".") != 1:
        raise ConfigError(f"--set {item!r}: expected section.name=value, e.g. insert.width=12")
    set_dotted(data, key, yaml.safe_load(text), "--set")


def from_mapping(data: Mapping[str, Any]) -> RunConfig:
    """Build and validate a RunConfig; unknown keys are errors, not ignored."""
    sections = {"silo", "insert", "inserts", "mesh", "rheology", "numerics", "run", "material"}
    unknown = set(data) - sections
    if unknown:
        raise ConfigError(f"unknown section(s) {', '.join(sorted(unknown))}; allowed: {', '.join(sorted(sections))}")
    try:
        data, material = units.to_dimensionless(data)
    except units.UnitError as exc:
        raise ConfigError(str(exc)) from None
    silo = _build("silo", Silo, data.get("silo", {}))
    if "inserts" in data:
        if "insert" in data:
            raise ConfigError("give either insert (one) or inserts (a list), not both")
        listed = data["inserts"]
        if not isinstance(listed, list) or not listed:
            raise ConfigError(f"inserts = {listed!r} must be a list of one or more inserts (mappings)")
        inserts = [_insert(f"inserts[{n}]", silo, values) for n, values in enumerate(listed, start=1)]
    else:
        inserts = [_insert("insert", silo, data.get("insert", {}))]
    run = _build("run", RunSection, data.get("run", {}))
    config = RunConfig(
        scene=Scene(silo=silo, insert=inserts[0], more_inserts=tuple(inserts[1:])),
        mesh=_build("mesh", MeshSettings, data.get("mesh", {})),
        rheology=_build("rheology", MuIParameters, _rheology(data.get("rheology", {}))),
        numerics=_build(
            "numerics",
            Numerics,
            {**_default_numerics(run.model, data.get("mesh", {})), **data.get("numerics", {})},
        ),
        **{f.name: getattr(run, f.name) for f in dataclasses.fields(RunSection)},
        material=material,
    )
    return config.validate()


def _insert(section: str, silo: Silo, values: Any) -> Insert:
    """One insert from its mapping: centred on the silo's axis unless placed."""
    if not isinstance(values, Mapping):
        raise ConfigError(f"{section} must be a mapping, got {values!r}")
    values = dict(values)
    if values.get("x") is None:  # null, or not given: on the axis
        values["x"] = silo.axis
    if "gap" in values and "top" not in values:
        values["top"] = None
    if values.get("vertices") is not None:
        values["vertices"] = tuple(tuple(float(c) for c in v) for v in values["vertices"])
    return _build(section, Insert, values)


def _rheology(data: Mapping[str, Any]) -> dict[str, Any]:
    """The rheology section; `local_fluidity: rate`, which saved
    configurations of older cases carry, is the model's only form."""
    data = dict(data)
    form = data.pop("local_fluidity", "rate")
    if form != "rate":
        raise ConfigError(
            f"rheology.local_fluidity = {form!r} is not offered; allowed: rate (the model's g_l = |gd|/mu(I)). "
            "A local fluidity from the lagged stress ratio is an unstable iteration (docs/extensions.md)"
        )
    return data


def _default_numerics(model: Any, mesh: Any) -> dict[str, Any]:
    """The model's numerics, with the step a mesh refined at the orifice's
    edges needs (EDGE_FAMILY_MAX_CO)."""
    # an unknown model is refused by validate(), with its name
    numerics = dataclasses.asdict(silo_numerics(model) if isinstance(model, str) else SILO_NUMERICS)
    edges = mesh.get("edge_refinement", 0) if isinstance(mesh, Mapping) else 0
    if isinstance(edges, int) and edges > 0:
        numerics["max_co"] = min(numerics["max_co"], EDGE_FAMILY_MAX_CO)
    return numerics


def load(path: Path) -> RunConfig:
    """Read a YAML (.yaml, .yml) or TOML (.toml) configuration file."""
    return from_mapping(read_mapping(path))


def read_mapping(path: Path) -> dict[str, Any]:
    """A configuration file's sections as written, before the defaults: what
    the command line's overrides go into, so that a model set there brings
    its own default numerics."""
    return parse_file(path, "configuration file")


def parse_file(path: Path, kind: str) -> dict[str, Any]:
    """A YAML or TOML file's top-level mapping; a file that does not parse,
    or whose top level is not a mapping, is a ConfigError naming the file,
    the line and the column, and what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{kind} {path} does not exist")
    text = path.read_text()
    if path.suffix == ".toml":
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{kind} {path} is not valid TOML: {exc}") from None
    elif path.suffix in (".yaml", ".yml"):
        try:
            data = yaml.safe_load(text)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            where = f", line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            what = " ".join(str(part) for part in (exc.context, exc.problem) if part)
            raise ConfigError(f"{kind} {path}{where}: not valid YAML: {what}") from None
        except yaml.YAMLError as exc:
            raise ConfigError(f"{kind} {path}: not valid YAML: {exc}") from None
        data = {} if data is None else data
    else:
        raise ConfigError(f"{kind} {path}: use .yaml, .yml or .toml")
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{kind} {path} must hold a mapping of sections at its top level, got a {type(data).__name__}: {data!r:.60}"
        )
    return dict(data)


def save(config: RunConfig, path: Path) -> Path:
    Path(path).write_text(yaml.safe_dump(config.to_mapping(), sort_keys=False))
    return Path(path)


def _build(section: str, cls: type, values: Mapping[str, Any]):
    """A section from its mapping, its keys and their types checked by the
    schema (the ranges too for numerics, mesh and rheology; the geometry
    checks its own as a scene)."""
    try:
        return schema.build(section, cls, values)
    except schema.SchemaError as exc:
        raise ConfigError(str(exc)) from None


#: Where docs/configuration.md holds the generated tables
TABLES_BEGIN = "<!-- key tables: written by pysilo.config.write_key_tables('docs/configuration.md') -->"
TABLES_END = "<!-- end of the key tables -->"


def key_tables() -> str:
    """The key tables of the sections the schema types, as docs/configuration.md holds them."""
    blocks = [TABLES_BEGIN]
    for name, cls in (("mesh", MeshSettings), ("rheology", MuIParameters), ("numerics", Numerics), ("run", RunSection)):
        blocks += ["", f"### {name}", "", *schema.key_table(name, cls)]
    return "\n".join([*blocks, "", TABLES_END])


def write_key_tables(page: Path | str) -> None:
    """Replace the key tables in `page` (between TABLES_BEGIN and TABLES_END)."""
    page = Path(page)
    text = page.read_text()
    start, end = text.index(TABLES_BEGIN), text.index(TABLES_END) + len(TABLES_END)
    page.write_text(text[:start] + key_tables() + text[end:])
