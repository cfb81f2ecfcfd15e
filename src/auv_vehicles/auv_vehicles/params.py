"""Vehicle parameter sets: YAML files with the unit and source of every value.

A set is loaded by a shipped vehicle's name (``paper``, ``paper-literal``, ``remus100``), a
vehicle folder's path or a ``params.yaml`` path (:mod:`auv_vehicles.folder`), converted to SI
(degrees become radians once, here), and may be overridden:
``{"scale": {"N_r": 0.7}, "set": {"u0": 1.5}}``. It remembers its folder, where the designs
made for the vehicle are, and the name of the plant model that flies it (``model:``, default
:data:`DEFAULT_MODEL`; the simulator's table of models, ``auv_plant_sim.models``, says which
names are installed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from auv_vehicles.folder import params_file
from auv_vehicles.yaml_files import read_yaml

COEFFICIENTS = (
    "m", "g", "u0", "x_G", "z_G", "z_B", "I_z", "I_y", "W",
    "Y_vdot", "Y_rdot", "N_vdot", "N_rdot", "Y_v", "Y_r", "N_v", "N_r", "Y_delta", "N_delta",
    "M_qdot", "M_q", "M_delta",
)
OPTIONAL_COEFFICIENTS = ("Z_wdot", "Z_qdot", "M_wdot", "Z_w", "Z_q", "M_w", "Z_delta")
"""The heave coefficients of :func:`auv_vehicles.models.dive_heave_model`, which a set may give
(``auv identify`` writes M_w; the others are mirrored from the sway ones where absent)."""
FIN_KEYS = ("max_angle", "max_rate", "time_constant")
_TO_SI = {"deg": math.pi / 180.0, "deg/s": math.pi / 180.0}
DEFAULT_MODEL = "linear"
"""The plant model of a parameter set that names none: the linearised steering and dive planes."""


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
    folder: Path | None = None
    """The vehicle's folder (its designs are in ``folder/designs``); None for a set made in code."""
    model: str = DEFAULT_MODEL
    """The plant model the simulator flies this set with (``model:`` in params.yaml)."""
    nonlinear: dict[str, float] = field(default_factory=dict)
    """A nonlinear plant model's own coefficients (the optional ``nonlinear:`` section, SI), each
    with its unit and source like ``parameters:``; the model that reads them checks their names."""

    def __getitem__(self, key: str) -> float:
        return self.values[key]


def _si(entry: Any, key: str, where: str) -> float:
    if not isinstance(entry, dict) or "value" not in entry or "unit" not in entry:
        raise ValueError(f"{where}: '{key}' must be a mapping with 'value', 'unit' and 'source'")
    value = float(entry["value"])
    if not math.isfinite(value):
        raise ValueError(f"{where}: '{key}' is not finite ({entry['value']!r})")
    return value * _TO_SI.get(str(entry["unit"]), 1.0)


def _nonlinear(section: Any, where: str) -> tuple[dict[str, float], dict[str, str]]:
    """The optional ``nonlinear:`` section in SI, and each value's source (keyed ``nonlinear.<name>``)."""
    if not isinstance(section, dict):
        raise ValueError(f"{where}: 'nonlinear' must be a mapping of coefficients, got {type(section).__name__}")
    values = {str(k): _si(v, f"nonlinear.{k}", where) for k, v in section.items()}
    sources = {f"nonlinear.{k}": str(v.get("source", "")) for k, v in section.items()}
    return values, sources


def load_params(name_or_path: str | Path = "paper", overrides: dict | None = None) -> VehicleParams:
    """Load a vehicle's parameter set (shipped name, folder or YAML path) and apply overrides."""
    path = params_file(name_or_path)
    doc = read_yaml(path)
    where = str(path)
    params = doc.get("parameters", {})
    missing = [k for k in COEFFICIENTS if k not in params]
    if missing:
        raise ValueError(f"{where}: missing parameters {missing}")
    unknown = sorted(set(params) - set(COEFFICIENTS) - set(OPTIONAL_COEFFICIENTS))
    if unknown:
        raise ValueError(f"{where}: unknown parameters {unknown}; allowed: {', '.join(COEFFICIENTS)}")
    values = {k: _si(params[k], k, where) for k in (*COEFFICIENTS, *OPTIONAL_COEFFICIENTS) if k in params}
    fins_doc = doc.get("fins", {})
    fins = FinLimits(**{k: _si(fins_doc.get(k), k, where) for k in FIN_KEYS})
    sources = {k: str(params[k].get("source", "")) for k in values}
    nonlinear, nonlinear_sources = _nonlinear(doc.get("nonlinear", {}), where)
    model = doc.get("model", DEFAULT_MODEL)
    if not (isinstance(model, str) and model):
        raise ValueError(f"{where}: 'model' must be a plant model's name, got {model!r}")
    vp = VehicleParams(name=str(doc.get("name", path.stem)), values=values, fins=fins,
                       sources=sources | nonlinear_sources, folder=path.parent, model=model, nonlinear=nonlinear)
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
    return replace(vp, name=vp.name + suffix, values=values, fins=fins)
