"""The one way to declare and check a config section (scenario sections, controller and
RNF settings, reference kinds, disturbances, node parameters).

A :class:`Section` maps each known key to a :class:`Field` (type, range or choices,
default, unit, meaning). ``Section.check(doc, path)`` returns the section with each given
value normalised (ints stay ints, numbers become floats) and raises :class:`ConfigError`
on the first problem, naming the full path of the key::

    controller.gains.yaww: unknown key; known: rudder, yaw, pitch, depth, depth_outer
    disturbance.noise_yaw: must be a number >= 0 [rad], got [1, 2]

Why not pydantic 2 or msgspec: a colcon user installs this stack with rosdep, which takes
the distribution's packages, and those are pydantic 1.x (Ubuntu 24.04, Jazzy's platform:
1.10; Debian 12: 1.10.4, checked with apt-cache) and no msgspec (not in Debian 12). attrs
(22.2 there) checks types but not unknown keys with their paths. One small helper with
the error format above serves every section the same way on every install.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A config value that cannot be used; the message starts with the key's full path."""


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a key that must be given."""

TYPES = ("float", "int", "bool", "str", "choice", "path", "section", "table", "any")


@dataclass(frozen=True)
class Field:
    """One key: its type, default (or REQUIRED), range or choices, unit and meaning.

    ``lo``/``hi`` bound numbers (``lo_open``/``hi_open``: strict); ``nullable`` admits
    None (YAML null); ``section`` is the nested Section of a ``section`` field; a
    ``table`` maps any of ``keys`` (None: any string) to values checked by ``values``.
    """

    type: str
    default: Any = REQUIRED
    doc: str = ""
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[Any, ...] = ()
    nullable: bool = False
    section: Section | None = None
    keys: tuple[str, ...] | None = None
    values: Field | None = None

    def __post_init__(self) -> None:
        if self.type not in TYPES:
            raise ValueError(f"Field type {self.type!r} is not one of {', '.join(TYPES)}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def allowed(self) -> str:
        """What the key accepts, in words (for errors and parameter descriptors)."""
        unit = f" [{self.unit}]" if self.unit else ""
        null = " or null" if self.nullable else ""
        if self.type == "choice":
            return f"one of {', '.join(map(str, self.choices))}{null}"
        if self.type in ("float", "int"):
            noun = "an integer" if self.type == "int" else "a finite number"
            return f"{noun}{_range_text(self)}{unit}{null}"
        return {"bool": "true or false", "str": "a string", "path": "a file path", "section": "a mapping",
                "table": "a mapping", "any": "any value"}[self.type] + null

    def check(self, value: Any, path: str) -> Any:
        """The value normalised, or ConfigError naming ``path``."""
        if value is None and self.nullable:
            return None
        return _CHECKS[self.type](self, value, path)


def _range_text(f: Field) -> str:
    if f.lo is not None and f.hi is not None:
        return f" in {'(' if f.lo_open else '['}{f.lo:g}, {f.hi:g}{')' if f.hi_open else ']'}"
    if f.lo is not None:
        return f" {'>' if f.lo_open else '>='} {f.lo:g}"
    if f.hi is not None:
        return f" {'<' if f.hi_open else '<='} {f.hi:g}"
    return ""


def _bad(f: Field, value: Any, path: str) -> ConfigError:
    return ConfigError(f"{path}: must be {f.allowed()}, got {value!r}")


def _in_range(f: Field, v: float) -> bool:
    if not math.isfinite(v):
        return False
    if f.lo is not None and (v <= f.lo if f.lo_open else v < f.lo):
        return False
    return not (f.hi is not None and (v >= f.hi if f.hi_open else v > f.hi))


def _float(f: Field, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not _in_range(f, float(value)):
        raise _bad(f, value, path)
    return float(value)


def _int(f: Field, value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not _in_range(f, float(value)):
        raise _bad(f, value, path)
    return int(value)


def _bool(f: Field, value: Any, path: str) -> bool:
    if not isinstance(value, bool):
        raise _bad(f, value, path)
    return value


def _str(f: Field, value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise _bad(f, value, path)
    return value


def _choice(f: Field, value: Any, path: str) -> Any:
    if isinstance(value, bool) or value not in f.choices:
        raise _bad(f, value, path)
    return value


def _path(f: Field, value: Any, path: str) -> Any:
    if not isinstance(value, str | os.PathLike) or not str(value):
        raise _bad(f, value, path)
    return value


def _section(f: Field, value: Any, path: str) -> dict:
    return f.section.check(value, path)


def _table(f: Field, value: Any, path: str) -> dict:
    if not isinstance(value, Mapping):
        raise _bad(f, value, path)
    out = {}
    for key, item in value.items():
        if f.keys is not None and key not in f.keys:
            raise ConfigError(f"{path}.{key}: unknown key; known: {', '.join(f.keys)}")
        out[key] = f.values.check(item, f"{path}.{key}") if f.values is not None else item
    return out


_CHECKS: dict[str, Callable[[Field, Any, str], Any]] = {
    "float": _float, "int": _int, "bool": _bool, "str": _str, "choice": _choice, "path": _path,
    "section": _section, "table": _table, "any": lambda f, v, p: v,
}


@dataclass(frozen=True)
class Section:
    """A mapping with known keys; ``check`` takes None as an empty mapping."""

    fields: dict[str, Field] = field(default_factory=dict)
    doc: str = ""

    @property
    def known(self) -> str:
        return ", ".join(self.fields)

    def check(self, doc: Any, path: str, fill: bool = False) -> dict:
        """The given keys checked and normalised (``fill``: every default added too)."""
        if doc is None:
            doc = {}
        if not isinstance(doc, Mapping):
            raise ConfigError(f"{path}: must be a mapping of {self.known}, got {doc!r}")
        for key in doc:
            if key not in self.fields:
                raise ConfigError(f"{_join(path, key)}: unknown key; known: {self.known}")
        out = {}
        for key, f in self.fields.items():
            if key in doc:
                out[key] = f.check(doc[key], _join(path, key))
            elif f.required:
                raise ConfigError(f"{_join(path, key)}: required ({f.doc or f.allowed()})")
            elif fill:
                out[key] = f.default
        return out


def _join(path: str, key: Any) -> str:
    return f"{path}.{key}" if path else str(key)


def number(default: Any = REQUIRED, doc: str = "", unit: str = "", **kw: Any) -> Field:
    return Field("float", default, doc, unit, **kw)


def integer(default: Any = REQUIRED, doc: str = "", unit: str = "", **kw: Any) -> Field:
    return Field("int", default, doc, unit, **kw)


def choice(default: Any, options: tuple[Any, ...], doc: str = "", **kw: Any) -> Field:
    return Field("choice", default, doc, choices=tuple(options), **kw)


def flag(default: Any, doc: str = "", **kw: Any) -> Field:
    return Field("bool", default, doc, **kw)


def text(default: Any = REQUIRED, doc: str = "", **kw: Any) -> Field:
    return Field("str", default, doc, **kw)


def nested(section: Section, doc: str = "", **kw: Any) -> Field:
    return Field("section", kw.pop("default", None), doc or section.doc, section=section, **kw)


def table(values: Field | None, keys: tuple[str, ...] | None = None, doc: str = "", **kw: Any) -> Field:
    return Field("table", kw.pop("default", None), doc, keys=keys, values=values, **kw)


def read_config_file(path: Path, what: str, error: type[ConfigError] = ConfigError) -> Any:
    """The parsed YAML document of a config file (a scenario, a mission); ``error`` (a
    ConfigError) names a missing file or invalid YAML with ``what`` and the path."""
    if not path.is_file():
        raise error(f"{what} file not found: {path}")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML: {exc}") from None
