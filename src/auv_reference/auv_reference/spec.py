"""Reference-signal specs: the parameter schema of every kind and its validation.

A spec is a plain mapping (one entry of a scenario YAML file) with ``kind`` and that kind's
parameters. All values are SI: times in s, angles in rad, depths in m, rates in rad/s;
only ``frequency_hz``, ``f0`` and ``f1`` are in Hz, as their names say. Kind-specific
times (``at``, sweep and hold times, the CSV time column) count from ``start``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_graph.contract import GOVERNOR
from auv_graph.contract import absolute_reference as is_absolute
from auv_graph.schema import REQUIRED, ConfigError, Field, Section, integer, nested, number


def Param(default: Any, rule: str, doc: str) -> Field:
    """One spec parameter as a schema Field: its default (or REQUIRED), rule and meaning."""
    nullable = default is None
    if rule == "path":
        return Field("path", default, doc, nullable=nullable)
    if rule == "integer >= 0":
        return integer(default, doc, lo=0, nullable=nullable)
    bound = {"finite": {}, ">= 0": {"lo": 0.0}, "> 0": {"lo": 0.0, "lo_open": True}, ">= 1": {"lo": 1.0}}[rule]
    return number(default, doc, **bound, nullable=nullable)


_COMMON: dict[str, Field] = {
    "offset": Param(0.0, "finite", "value before start, and the centre of the signal [rad or m]"),
    "start": Param(0.0, "finite", "time the signal begins [s]; kind-specific times count from here"),
    "absolute": Field("bool", False, "yaw and depth only: the values are a heading in NED [rad] or a depth "
                      "below the surface [m, >= 0], shaped from where the vehicle is (always so for a mission)"),
    "governor": nested(GOVERNOR, "an absolute reference only: whether the governor's limits adapt in flight"),
}

_PREFILTER = {
    "zeta": Param(1.0, ">= 1", "prefilter damping; >= 1 so the smoothed signal never overshoots"),
    "dt": Param(0.01, "> 0", "grid step on which the prefilter is discretised (exact ZOH) [s]"),
}

_KINDS: dict[str, dict[str, Field]] = {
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
    "mission": {
        "legs": Field("any", None, "the legs inline: a list of [duration [s], setpoint [rad or m]]"),
        "path": Param(None, "path", "a mission file (legs: a list of {duration, heading, depth}); give this "
                      "or legs"),
        "field": Field("choice", None, "the mission file's column this channel follows (default: heading "
                       "for yaw, depth for depth)", choices=("heading", "depth"), nullable=True),
    },
}
ABSOLUTE_CHANNELS = ("yaw", "depth")
"""The channels whose references can be absolute (shaped from the vehicle's state)."""
MISSION_FIELD = {"yaw": "heading", "depth": "depth"}


def signal_kinds() -> dict[str, dict[str, Field]]:
    """Every signal kind and its parameters (common ones first) with defaults, rules and meanings."""
    return {kind: {**_COMMON, **params} for kind, params in _KINDS.items()}


def parse_spec(spec: Mapping[str, Any], where: str = "reference") -> tuple[str, dict[str, Any]]:
    """Validate ``spec`` and return its kind and every parameter of that kind, defaults filled in.

    Raises ConfigError (a ValueError) naming the bad key's path (``where.key``) and what it allows.
    """
    kinds = signal_kinds()
    kind_field = Field("choice", REQUIRED, "the signal kind", choices=tuple(kinds))
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where}: must be a mapping with 'kind', got {type(spec).__name__}")
    if "kind" not in spec:
        raise ConfigError(f"{where}.kind: required; one of {', '.join(kinds)}")
    kind = kind_field.check(spec["kind"], f"{where}.kind")
    params = Section({"kind": kind_field, **kinds[kind]}).check(spec, where, fill=True)
    params.pop("kind")
    _check_together(kind, params, where)
    return kind, params


def _check_together(kind: str, p: dict[str, Any], where: str) -> None:
    """Constraints that involve more than one parameter."""
    if kind == "sine" and (p["period"] is None) == (p["frequency_hz"] is None):
        raise ValueError("sine: give exactly one of 'period' [s] or 'frequency_hz' [Hz]")
    if kind == "random":
        if p["hold_min"] > p["hold_max"]:
            raise ConfigError(f"{where}: random 'hold_min' ({p['hold_min']}) must be <= 'hold_max' ({p['hold_max']})")
        if p["dt"] > p["hold_min"]:
            raise ConfigError(f"{where}: random 'dt' ({p['dt']}) must be <= 'hold_min' ({p['hold_min']})")
    if kind == "square" and p["omega_n"] is not None and p["dt"] > p["period"] / 2:
        raise ConfigError(f"{where}: square 'dt' ({p['dt']}) must be <= 'period' / 2 ({p['period'] / 2})")
    if kind == "mission" and (p["legs"] is None) == (p["path"] is None):
        raise ConfigError(f"{where}: mission: give exactly one of 'legs' (inline) or 'path' (a mission file)")
    if kind == "mission" and p["legs"] is not None:
        mission_legs(p["legs"], f"{where}.legs")


def mission_legs(legs: Any, where: str) -> list[tuple[float, float]]:
    """Inline legs checked: a non-empty list of [duration > 0 [s], finite setpoint]."""
    if not isinstance(legs, list) or not legs:
        raise ConfigError(f"{where}: must be a non-empty list of [duration, setpoint], got {legs!r}")
    out = []
    for i, leg in enumerate(legs):
        if not (isinstance(leg, list | tuple) and len(leg) == 2):
            raise ConfigError(f"{where}[{i}]: must be [duration [s], setpoint], got {leg!r}")
        duration = number(REQUIRED, "leg duration", "s", lo=0.0, lo_open=True).check(leg[0], f"{where}[{i}][0]")
        value = number(REQUIRED, "setpoint").check(leg[1], f"{where}[{i}][1]")
        out.append((duration, value))
    return out


def with_channel(spec: Mapping[str, Any], channel: str) -> dict[str, Any]:
    """The spec with a mission file's column defaulted from the channel (heading for yaw, depth for depth)."""
    out = dict(spec)
    if out.get("kind") == "mission" and out.get("path") is not None and out.get("field") is None:
        out["field"] = MISSION_FIELD.get(channel, "heading")
    return out


def check_reference(value: Any, path: str = "reference", header: Mapping[str, Any] | None = None) -> None:
    """The scenario's ``reference`` section, as every entry point checks it: its kind's
    parameters, and for an absolute reference its channel (yaw or depth) and, on depth, no
    setpoint above the surface."""
    parse_spec(value, path)
    if value.get("governor") and not is_absolute(value):
        raise ConfigError(f"{path}.governor: only an absolute reference (a mission, or absolute: true) is shaped "
                          "by the governor")
    channel = (header or {}).get("channel")
    if not is_absolute(value) or channel is None:
        return
    if channel not in ABSOLUTE_CHANNELS:
        raise ConfigError(f"{path}: an absolute reference (or a mission) is for "
                          f"{' or '.join(ABSOLUTE_CHANNELS)}, not {channel}")
    if channel == "depth":
        from auv_reference.signals import make_signal

        sig = make_signal(with_channel(value, channel), float((header or {}).get("duration", 600.0)), 0)
        lowest = sig.offset + float(sig.values.min()) if value.get("kind") == "mission" else sig.offset - sig.bound
        if lowest < 0.0:
            raise ConfigError(f"{path}: an absolute depth reference reaches {lowest:g} m, above the surface; "
                              "depths are metres below it (>= 0)")


SECTIONS = {"reference": check_reference}
"""What the reference node checks of a scenario besides the header."""
