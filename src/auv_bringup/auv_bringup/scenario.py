"""Scenario files: one YAML mapping that says everything a run needs, validated.

Every error names the bad key and what is allowed. See docs/scenarios.md for the schema.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.params import VehicleParams, available_sets, load_params
from auv_rnf_controller.base import CHANNELS
from auv_rnf_controller.factory import KINDS

TOP_KEYS = ("name", "vehicle", "channel", "reference", "controller", "disturbance", "duration",
            "sample_times", "seed", "metrics", "initial", "preview_steps")
REQUIRED = ("channel", "reference", "controller")
INITIAL_KEYS = ("v", "r", "psi", "q", "theta", "z")


class ScenarioError(ValueError):
    """A scenario that cannot run, with the key that is wrong."""


@dataclass(frozen=True)
class Scenario:
    name: str
    channel: str
    reference: dict
    controller: dict
    vehicle_set: str = "paper"
    vehicle_overrides: dict = field(default_factory=dict)
    design_overrides: dict | None = None
    disturbance: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    duration: float = 600.0
    plant_dt: float = 0.01
    control_dt: float = 0.05
    seed: int = 0
    settle_time: float = 30.0
    initial: dict = field(default_factory=dict)
    preview_steps: int = 10

    @property
    def steps(self) -> int:
        return int(round(self.duration / self.control_dt))

    @property
    def substeps(self) -> int:
        return int(round(self.control_dt / self.plant_dt))

    def vehicle_params(self) -> VehicleParams:
        """The true plant (with any perturbation)."""
        return load_params(self.vehicle_set, self.vehicle_overrides)

    def design_params(self) -> VehicleParams:
        """The model the controllers were designed for (nominal unless said otherwise)."""
        return load_params(self.vehicle_set, self.design_overrides or {})

    def to_dict(self) -> dict[str, Any]:
        d = {
            "name": self.name, "channel": self.channel, "reference": self.reference,
            "controller": self.controller,
            "vehicle": {"set": self.vehicle_set, "overrides": self.vehicle_overrides},
            "disturbance": {k: v for k, v in self.disturbance.__dict__.items()},
            "duration": self.duration,
            "sample_times": {"plant": self.plant_dt, "control": self.control_dt},
            "seed": self.seed, "metrics": {"settle_time": self.settle_time},
            "initial": self.initial, "preview_steps": self.preview_steps,
        }
        if self.design_overrides is not None:
            d["vehicle"]["design_overrides"] = self.design_overrides
        return copy.deepcopy(d)


def _positive(d: dict, key: str, where: str, default: float) -> float:
    v = d.get(key, default)
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise ScenarioError(f"{where}{key}: must be a number, got {v!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ScenarioError(f"{where}{key}: must be a finite number > 0, got {v}")
    return v


def _check_keys(d: Any, allowed: tuple[str, ...], where: str) -> dict:
    if d is None:
        return {}
    if not isinstance(d, dict):
        raise ScenarioError(f"{where}: must be a mapping, got {type(d).__name__}")
    bad = sorted(set(d) - set(allowed))
    if bad:
        raise ScenarioError(f"{where}: unknown key(s) {bad}; allowed: {', '.join(allowed)}")
    return d


def _vehicle(doc: dict) -> tuple[str, dict, dict | None]:
    v = _check_keys(doc.get("vehicle", {}), ("set", "overrides", "design_overrides"), "vehicle")
    name = v.get("set", "paper")
    if not (str(name).endswith((".yaml", ".yml")) or name in available_sets()):
        raise ScenarioError(f"vehicle.set: '{name}' is not one of {', '.join(available_sets())} "
                            "(or a path to a .yaml parameter file)")
    return str(name), dict(v.get("overrides") or {}), v.get("design_overrides")


def scenario_from_dict(doc: dict, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping; raises ScenarioError naming the bad key."""
    if not isinstance(doc, dict):
        raise ScenarioError(f"{source}: the top level must be a mapping")
    _check_keys(doc, TOP_KEYS, source)
    missing = [k for k in REQUIRED if k not in doc]
    if missing:
        raise ScenarioError(f"{source}: missing required key(s) {missing}")
    channel = doc["channel"]
    if channel not in CHANNELS:
        raise ScenarioError(f"channel: '{channel}' is not one of {', '.join(CHANNELS)}")
    ref = doc["reference"]
    if not isinstance(ref, dict) or "kind" not in ref:
        raise ScenarioError("reference: must be a mapping with a 'kind'")
    ctrl = doc["controller"]
    if not isinstance(ctrl, dict) or ctrl.get("kind") not in KINDS:
        got = ctrl.get("kind") if isinstance(ctrl, dict) else ctrl
        raise ScenarioError(f"controller.kind: '{got}' is not one of {', '.join(KINDS)}")
    vset, overrides, design = _vehicle(doc)
    st = _check_keys(doc.get("sample_times", {}), ("plant", "control"), "sample_times")
    plant_dt = _positive(st, "plant", "sample_times.", 0.01)
    control_dt = _positive(st, "control", "sample_times.", 0.05)
    ratio = control_dt / plant_dt
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ScenarioError(f"sample_times.control ({control_dt}) must be a whole multiple of "
                            f"sample_times.plant ({plant_dt})")
    met = _check_keys(doc.get("metrics", {}), ("settle_time",), "metrics")
    initial = _check_keys(doc.get("initial", {}), INITIAL_KEYS, "initial")
    seed = doc.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ScenarioError(f"seed: must be an integer >= 0, got {seed!r}")
    try:
        dist = DisturbanceConfig.from_dict(doc.get("disturbance"))
        scn = Scenario(
            name=str(doc.get("name", f"{channel}-{ref['kind']}-{ctrl['kind']}")), channel=channel,
            reference=dict(ref), controller=dict(ctrl), vehicle_set=vset, vehicle_overrides=overrides,
            design_overrides=design, disturbance=dist, duration=_positive(doc, "duration", "", 600.0),
            plant_dt=plant_dt, control_dt=control_dt, seed=seed,
            settle_time=float(met.get("settle_time", 30.0)), initial={k: float(v) for k, v in initial.items()},
            preview_steps=int(doc.get("preview_steps", 10)),
        )
        scn.vehicle_params()
        scn.design_params()
    except ScenarioError:
        raise
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    if scn.preview_steps < 0:
        raise ScenarioError(f"preview_steps: must be >= 0, got {scn.preview_steps}")
    return scn


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    return scenario_from_dict(doc, str(path))
