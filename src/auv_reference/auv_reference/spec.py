"""Reference-signal specs: the parameter schema of every kind and its validation.

A spec is a plain mapping (one entry of a scenario YAML file) with ``kind`` and that kind's
parameters. All values are SI: times in s, angles in rad, depths in m, rates in rad/s;
only ``frequency_hz``, ``f0`` and ``f1`` are in Hz, as their names say. Kind-specific
times (``at``, sweep and hold times, the CSV time column) count from ``start``.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a parameter that the spec must give."""


@dataclass(frozen=True)
class Param:
    """One spec parameter: its default (or ``REQUIRED``), allowed range and meaning."""

    default: Any
    rule: str
    doc: str

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


_NUMBER_RULES: dict[str, Callable[[float], bool]] = {
    "finite": lambda x: True,
    ">= 0": lambda x: x >= 0,
    "> 0": lambda x: x > 0,
    ">= 1": lambda x: x >= 1,
}

_COMMON = {
    "offset": Param(0.0, "finite", "value before start, and the centre of the signal [rad or m]"),
    "start": Param(0.0, "finite", "time the signal begins [s]; kind-specific times count from here"),
}

_PREFILTER = {
    "zeta": Param(1.0, ">= 1", "prefilter damping; >= 1 so the smoothed signal never overshoots"),
    "dt": Param(0.01, "> 0", "grid step on which the prefilter is discretised (exact ZOH) [s]"),
}

_KINDS: dict[str, dict[str, Param]] = {
    "sine": {
        "amplitude": Param(REQUIRED, ">= 0", "peak |r - offset| [rad or m]"),
        "period": Param(None, "> 0", "period [s]; give this or frequency_hz"),
        "frequency_hz": Param(None, "> 0", "frequency [Hz]; give this or period"),
        "phase": Param(0.0, "finite", "phase at start [rad]"),
    },
    "random": {
        "amplitude": Param(REQUIRED, ">= 0", "levels are uniform in [-amplitude, amplitude] [rad or m]"),
        "hold_min": Param(5.0, "> 0", "shortest time between level changes [s]"),
        "hold_max": Param(20.0, "> 0", "longest time between level changes [s]"),
        "omega_n": Param(1.0, "> 0", "prefilter natural frequency [rad/s]"),
        **_PREFILTER,
        "seed": Param(None, "integer >= 0", "overrides the run seed when given"),
    },
    "step": {
        "amplitude": Param(REQUIRED, "finite", "size of the step, either sign [rad or m]"),
        "at": Param(0.0, ">= 0", "time of the step after start [s]"),
    },
    "square": {
        "amplitude": Param(REQUIRED, ">= 0", "|r - offset| of both levels, +amplitude first [rad or m]"),
        "period": Param(REQUIRED, "> 0", "period [s]"),
        "omega_n": Param(None, "> 0", "prefilter natural frequency [rad/s]; none: sharp edges"),
        **_PREFILTER,
    },
    "chirp": {
        "amplitude": Param(REQUIRED, ">= 0", "peak |r - offset| [rad or m]"),
        "f0": Param(REQUIRED, ">= 0", "frequency at start [Hz]"),
        "f1": Param(REQUIRED, ">= 0", "frequency at the end of the sweep, and after it [Hz]"),
        "duration": Param(None, "> 0", "length of the linear sweep [s]; none: run duration - start"),
    },
    "csv": {
        "path": Param(REQUIRED, "path", "CSV file with columns time,value (a header line is allowed)"),
    },
}


def signal_kinds() -> dict[str, dict[str, Param]]:
    """Every signal kind and its parameters (common ones first) with defaults, rules and meanings."""
    return {kind: {**_COMMON, **params} for kind, params in _KINDS.items()}


def parse_spec(spec: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """Validate ``spec`` and return its kind and every parameter of that kind, defaults filled in.

    Raises ValueError naming the bad key and what it allows.
    """
    if not isinstance(spec, Mapping):
        raise ValueError(f"reference spec must be a mapping with 'kind', got {type(spec).__name__}")
    kinds = signal_kinds()
    kind = spec.get("kind")
    if not isinstance(kind, str) or kind not in kinds:
        raise ValueError(f"reference 'kind' {kind!r} is unknown; allowed: {', '.join(kinds)}")
    schema = kinds[kind]
    unknown = [key for key in spec if key != "kind" and key not in schema]
    if unknown:
        raise ValueError(f"{kind}: unknown parameter {unknown[0]!r}; allowed: {', '.join(schema)}")
    params = {name: _resolve(kind, name, param, spec) for name, param in schema.items()}
    _check_together(kind, params)
    return kind, params


def _resolve(kind: str, name: str, param: Param, spec: Mapping[str, Any]) -> Any:
    if name not in spec:
        if param.required:
            raise ValueError(f"{kind}: missing required parameter {name!r} ({param.doc})")
        return param.default
    value = spec[name]
    if value is None and param.default is None:
        return None
    return _check_value(kind, name, param.rule, value)


def _check_value(kind: str, name: str, rule: str, value: Any) -> Any:
    where = f"{kind} {name!r}"
    if rule == "path":
        if not isinstance(value, str | os.PathLike) or not str(value):
            raise ValueError(f"{where} must be a file path, got {value!r}")
        return value
    if rule == "integer >= 0":
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise ValueError(f"{where} must be an integer >= 0, got {value!r}")
        return int(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{where} must be a number ({rule}), got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{where} must be finite ({rule}), got {value!r}")
    if not _NUMBER_RULES[rule](number):
        raise ValueError(f"{where} must be {rule}, got {value!r}")
    return number


def _check_together(kind: str, p: dict[str, Any]) -> None:
    """Constraints that involve more than one parameter."""
    if kind == "sine" and (p["period"] is None) == (p["frequency_hz"] is None):
        raise ValueError("sine: give exactly one of 'period' [s] or 'frequency_hz' [Hz]")
    if kind == "random":
        if p["hold_min"] > p["hold_max"]:
            raise ValueError(f"random 'hold_min' ({p['hold_min']}) must be <= 'hold_max' ({p['hold_max']})")
        if p["dt"] > p["hold_min"]:
            raise ValueError(f"random 'dt' ({p['dt']}) must be <= 'hold_min' ({p['hold_min']})")
    if kind == "square" and p["omega_n"] is not None and p["dt"] > p["period"] / 2:
        raise ValueError(f"square 'dt' ({p['dt']}) must be <= 'period' / 2 ({p['period'] / 2})")
