"""Vehicle parameter sets: YAML files with the unit and source of every value.

A set is loaded by name (``paper``, ``paper-literal``, ``remus100``: the folder
``auv_vehicles/vehicles/<name>/``, whose ``params.yaml`` it reads) or by path, converted to SI (degrees become radians once,
here), and may be overridden: ``{"scale": {"N_r": 0.7}, "set": {"u0": 1.5}}``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from auv_vehicles.yaml_files import read_yaml

VEHICLES_DIR = Path(__file__).parent / "vehicles"
"""One folder per shipped vehicle: ``<name>/params.yaml`` (and, from later issues on, the
controller designs made for it)."""

COEFFICIENTS = (
    "m", "g", "u0", "x_G", "z_G", "z_B", "I_z", "I_y", "W",
    "Y_vdot", "Y_rdot", "N_vdot", "N_rdot", "Y_v", "Y_r", "N_v", "N_r", "Y_delta", "N_delta",
    "M_qdot", "M_q", "M_delta",
)
FIN_KEYS = ("max_angle", "max_rate", "time_constant")
_TO_SI = {"deg": math.pi / 180.0, "deg/s": math.pi / 180.0}


@dataclass(frozen=True)
class FinLimits:
    """Fin servo: saturation [rad], rate limit [rad/s], first-order lag [s]."""

    max_angle: float
    max_rate: float
    time_constant: float


@dataclass(frozen=True)
class VehicleParams:
    """One parameter set in SI units."""

    name: str
    values: dict[str, float]
    fins: FinLimits
    sources: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, key: str) -> float:
        return self.values[key]


def available_sets() -> list[str]:
    """Names of the shipped parameter sets."""
    return sorted(p.parent.name for p in VEHICLES_DIR.glob("*/params.yaml"))


def _si(entry: Any, key: str, where: str) -> float:
    if not isinstance(entry, dict) or "value" not in entry or "unit" not in entry:
        raise ValueError(f"{where}: '{key}' must be a mapping with 'value', 'unit' and 'source'")
    value = float(entry["value"])
    if not math.isfinite(value):
        raise ValueError(f"{where}: '{key}' is not finite ({entry['value']!r})")
    return value * _TO_SI.get(str(entry["unit"]), 1.0)


def _resolve(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise ValueError(f"parameter file not found: {path}")
        return path
    path = VEHICLES_DIR / str(name_or_path) / "params.yaml"
    if not path.is_file():
        raise ValueError(f"unknown parameter set '{name_or_path}'; available: {', '.join(available_sets())}")
    return path


def load_params(name_or_path: str | Path = "paper", overrides: dict | None = None) -> VehicleParams:
    """Load a parameter set by name or YAML path and apply overrides."""
    path = _resolve(name_or_path)
    doc = read_yaml(path)
    where = str(path)
    params = doc.get("parameters", {})
    missing = [k for k in COEFFICIENTS if k not in params]
    if missing:
        raise ValueError(f"{where}: missing parameters {missing}")
    unknown = sorted(set(params) - set(COEFFICIENTS))
    if unknown:
        raise ValueError(f"{where}: unknown parameters {unknown}; allowed: {', '.join(COEFFICIENTS)}")
    values = {k: _si(params[k], k, where) for k in COEFFICIENTS}
    fins_doc = doc.get("fins", {})
    fins = FinLimits(**{k: _si(fins_doc.get(k), k, where) for k in FIN_KEYS})
    sources = {k: str(params[k].get("source", "")) for k in COEFFICIENTS}
    vp = VehicleParams(name=str(doc.get("name", path.stem)), values=values, fins=fins, sources=sources)
    return apply_overrides(vp, overrides or {})


def apply_overrides(vp: VehicleParams, overrides: dict) -> VehicleParams:
    """Scale or set coefficients (SI), or fin limits via ``fins: {max_angle: ...}`` [rad].

    The scenario's ``vehicle.overrides`` section is checked (types, ranges, known keys)
    by ``auv_graph.scenario``; here an unknown name is still an error, for callers in code.
    """
    values = dict(vp.values)
    for kind in ("scale", "set"):
        for key, val in (overrides.get(kind) or {}).items():
            if key not in values:
                raise ValueError(f"vehicle.overrides.{kind}.{key}: unknown coefficient; known: "
                                 f"{', '.join(COEFFICIENTS)}")
            values[key] = values[key] * float(val) if kind == "scale" else float(val)
    fin_over = overrides.get("fins") or {}
    unknown = sorted(set(fin_over) - set(FIN_KEYS)) + sorted(set(overrides) - {"scale", "set", "fins"})
    if unknown:
        raise ValueError(f"vehicle.overrides: unknown key {unknown[0]!r}; known: scale, set, fins "
                         f"(fins: {', '.join(FIN_KEYS)})")
    fins = replace(vp.fins, **{k: float(v) for k, v in fin_over.items()}) if fin_over else vp.fins
    suffix = "" if not (overrides.get("scale") or overrides.get("set")) else "*"
    return VehicleParams(name=vp.name + suffix, values=values, fins=fins, sources=vp.sources)
