"""The configuration's keys, typed once: each section is a pydantic
dataclass whose fields carry the key's type, default, range and
description (`key`). From them come the checks of a file's values, the
refusals that name the key, the value and what is allowed, and the key
table of docs/configuration.md (`key_table`). Checks that relate keys
(a packing below phi_max, an insert inside the silo) stay with the
configuration and the geometry.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from typing import Annotated, Any, Literal, get_args, get_origin, get_type_hints

from annotated_types import Ge, Gt, Le, Lt
from pydantic import Field, TypeAdapter, ValidationError
from pydantic.dataclasses import dataclass as pydantic_dataclass
from pydantic.fields import FieldInfo


def section(cls: type) -> type:
    """A configuration section: a frozen dataclass checked on construction
    (pydantic's lax mode: a float may be written as an int or, as YAML 1.1
    reads 1.0e5, as a string; a whole key is strict, see Whole)."""
    return pydantic_dataclass(frozen=True)(cls)


def key(
    default: Any,
    description: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    null: str | None = None,
    allowed: str | None = None,
) -> Any:
    """A key's default, its range (gt, ge, lt, le) and what it is; `null`
    says what null means where the key may be null, `allowed` the values in
    words where the key's checks are the configuration's (not a range)."""
    extra = {k: v for k, v in (("null", null), ("allowed", allowed)) if v is not None} or None
    return Field(default, description=description, gt=gt, ge=ge, lt=lt, le=le, json_schema_extra=extra)


#: A whole number: 1.5 and true are refused rather than rounded
Whole = Field(strict=True)


class SchemaError(ValueError):
    """A section's value outside its key's type or range; the message names
    `section.key`, the value and what is allowed."""


def build(name: str, cls: type, values: Mapping[str, Any]) -> Any:
    """`cls` (a section) from a file's mapping, unknown keys refused."""
    if not isinstance(values, Mapping):
        raise SchemaError(f"section {name} must be a mapping, got {values!r}")
    allowed = {f.name for f in dataclasses.fields(cls)}
    unknown = set(values) - allowed
    if unknown:
        raise SchemaError(
            f"unknown key(s) {', '.join(f'{name}.{k}' for k in sorted(unknown))}; allowed: {', '.join(sorted(allowed))}"
        )
    try:
        if hasattr(cls, "__pydantic_fields__"):
            return cls(**values)
        # a plain dataclass (the geometry's, which checks its ranges as a
        # scene): its values' types only
        return _adapter(cls).validate_python(dict(values))
    except ValidationError as exc:
        first = exc.errors()[0]
        field = str(first["loc"][0]) if first["loc"] else ""
        value = values.get(field, first.get("input"))
        raise SchemaError(f"{name}.{field} = {value!r} {refusal(cls, field)}") from None


@functools.cache
def _adapter(cls: type) -> TypeAdapter:
    return TypeAdapter(cls)


def refusal(cls: type, name: str) -> str:
    """What a bad value of key `name` of section `cls` is told."""
    info = field_info(cls, name)
    _, choices, _ = _kind(info)
    if choices is not None:
        return f"is unknown; allowed: {', '.join(map(str, choices))}"
    return f"must be {allowed(info)}"


def allowed(info: FieldInfo) -> str:
    """The values a key takes, in words: 'a positive number', 'a whole
    number from 0 to 3', 'true or false', ..., 'or null (...)'."""
    kind, choices, nullable = _kind(info)
    given = (info.json_schema_extra or {}).get("allowed")  # type: ignore[union-attr]
    if given:
        return str(given)
    bounds = {type(m): m for m in info.metadata if isinstance(m, (Gt, Ge, Lt, Le))}
    if choices is not None:
        words = "one of " + ", ".join(map(str, choices))
    elif kind is bool:
        words = "true or false"
    elif kind is str:
        words = "a name"
    else:
        number = "a whole number" if kind is int else "a number"
        low = bounds.get(Gt) or bounds.get(Ge)
        high = bounds.get(Lt) or bounds.get(Le)
        if low is not None and high is not None:
            if kind is int:
                words = f"{number} from {_bound(low)} to {_bound(high)}"
            else:
                left = "(" if isinstance(low, Gt) else "["
                right = ")" if isinstance(high, Lt) else "]"
                words = f"{number} in {left}{_bound(low)}, {_bound(high)}{right}"
        elif isinstance(low, Gt) and _bound(low) == 0:
            words = "a positive number"
        elif low is not None:
            words = f"{number} {'>' if isinstance(low, Gt) else '>='} {_bound(low)}"
        elif high is not None:
            words = f"{number} {'<' if isinstance(high, Lt) else '<='} {_bound(high)}"
        else:
            words = number
    if nullable:
        meaning = (info.json_schema_extra or {}).get("null")  # type: ignore[union-attr]
        words += ", or null" + (f" ({meaning})" if meaning else "")
    return words


def field_info(cls: type, name: str) -> FieldInfo:
    if hasattr(cls, "__pydantic_fields__"):
        return cls.__pydantic_fields__[name]  # type: ignore[attr-defined]
    return FieldInfo.from_annotation(get_type_hints(cls)[name])


def key_table(name: str, cls: type) -> list[str]:
    """The section's keys as a Markdown table: key, default, allowed values
    and what the key is."""
    lines = ["| key | default | allowed | what it is |", "|---|---|---|---|"]
    for field in dataclasses.fields(cls):
        info = field_info(cls, field.name)
        shown = _shown(info.default)
        lines.append(f"| `{name}.{field.name}` | {shown} | {allowed(info)} | {info.description or ''} |")
    return lines


def _shown(default: Any) -> str:
    if default is None:
        return "null"
    if isinstance(default, bool):
        return str(default).lower()
    return f"{default:g}" if isinstance(default, float) else str(default)


def _bound(bound: Gt | Ge | Lt | Le) -> float | int:
    value = getattr(bound, type(bound).__name__.lower())
    return int(value) if isinstance(value, float) and value.is_integer() else value


def _kind(info: FieldInfo) -> tuple[type | None, tuple[Any, ...] | None, bool]:
    """The key's base type, its choices (a Literal) and whether it may be null."""
    annotation = info.annotation
    args = get_args(annotation)
    nullable = type(None) in args
    if nullable:
        annotation = next(a for a in args if a is not type(None))
    if get_origin(annotation) is Annotated:
        annotation = get_args(annotation)[0]
    if get_origin(annotation) is Literal:
        return str, get_args(annotation), nullable
    return annotation if isinstance(annotation, type) else None, None, nullable
