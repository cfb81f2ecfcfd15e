"""Scenario files: one YAML mapping that says everything a run needs.

This module owns the header every node reads (name, channel, vehicle, duration, sample
times, seed, metrics, preview) and checks it with :mod:`auv_graph.schema`. The other
sections belong to the package that uses them, which passes its checks in ``sections``:
``reference`` (auv_reference), ``controller`` (auv_rnf_controller), ``disturbance`` and
``initial`` (auv_plant_sim), each registered under :data:`SECTIONS_GROUP`. A node checks the
header, its own sections and every installed package's (a bad value anywhere stops every node
with one line, not only the node that reads it); the ``auv`` command checks all of them
(``auv_experiments.scenario``). Every error names the full
path of the bad key. See docs/scenarios.md for the schema.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, NamedTuple

from auv_graph.contract import (
    CHANNELS,
    DEFAULT_PREVIEW,
    STATE_PARTS,
    STEERING_CHANNELS,
    measurement_parts,
    publish_order,
)
from auv_graph.schema import ConfigError, Field, Section, integer, nested, number, read_config_file, table, text
from auv_vehicles.folder import available_sets, is_path
from auv_vehicles.params import COEFFICIENTS, FIN_KEYS, VehicleParams, load_params

MAX_STEPS = 20_000_000
"""Most control steps a run may have (the series of one run then take ~2 GB)."""


class ScenarioError(ConfigError):
    """A scenario that cannot run, with the key that is wrong."""


SectionCheck = Callable[[Any, str, Mapping[str, Any]], None]
"""Checks one section: (its value, its path, the checked header); raises ConfigError."""
SECTIONS_GROUP = "auv_graph.scenario_sections"
"""The entry-point group where a package registers the check of each section it owns (name: the
section's key), so every node checks every installed package's sections, not only its own."""


def installed_sections() -> dict[str, SectionCheck]:
    """Each section's check that an installed package registers (:data:`SECTIONS_GROUP`)."""
    from importlib.metadata import entry_points

    return {ep.name: ep.load() for ep in sorted(entry_points(group=SECTIONS_GROUP), key=lambda e: e.name)}


KINDS_GROUP = "auv_rnf_controller.kinds"
"""The entry-point group where each controller kind declares itself (auv_rnf_controller.kinds).
The graph reads from a kind's declaration what it needs of the run (:class:`KindNeeds`), found
by name as the sections' checks are, so the contract carries parts and never a kind's name."""


class KindNeeds(NamedTuple):
    """What a controller kind needs of the graph: the measurement parts it reads beyond its
    channel's, the reference preview [control steps] of a scenario that names none, and whether
    the plant records its ``controller/status`` series in the run."""

    parts: tuple[str, ...] = ()
    preview: int = DEFAULT_PREVIEW
    status_log: bool = False


@cache
def _declared_kind(name: str) -> Any:
    from importlib.metadata import entry_points

    found = list(entry_points(group=KINDS_GROUP, name=name))
    return found[0].load() if found else None


def kind_needs(controller: Mapping | None) -> KindNeeds:
    """The needs of a ``controller`` section's kind (an unknown kind: none; its section's check rejects it)."""
    name = controller.get("kind") if isinstance(controller, Mapping) else None
    declared = _declared_kind(name) if isinstance(name, str) else None
    if declared is None:
        return KindNeeds()
    preview = declared.preview(controller) if declared.preview is not None else DEFAULT_PREVIEW
    parts = declared.parts(controller) if callable(declared.parts) else declared.parts
    return KindNeeds(tuple(parts), preview, bool(declared.status_log))


_MAPPING_WITH_KIND = Field("any", doc="a mapping with a 'kind'")
_POSITIVE = number(None, "fin limit (SI: rad, rad/s, s)", lo=0.0, lo_open=True)
OVERRIDES = Section({
    "scale": table(number(doc="factor"), COEFFICIENTS, "coefficients multiplied by a factor"),
    "set": table(number(doc="SI value"), COEFFICIENTS, "coefficients set to an SI value"),
    "fins": nested(Section({k: _POSITIVE for k in FIN_KEYS}), "fin limits set [rad, rad/s, s]"),
}, "deviations from the parameter set")
VEHICLE = Section({
    "set": text("paper", "a shipped parameter set's name, or a path to a .yaml parameter file"),
    "overrides": nested(OVERRIDES, "the true plant's deviations from the set"),
    "design_overrides": nested(OVERRIDES, "the model the controllers were designed for (default nominal)",
                               nullable=True),
}, "the vehicle")
SAMPLE_TIMES = Section({
    "plant": number(0.01, "plant integration step", "s", lo=0.0, lo_open=True, hi=1.0),
    "control": number(0.05, "control period (a whole multiple of the plant step)", "s", lo=0.0, lo_open=True,
                      hi=10.0),
})
METRICS = Section({"settle_time": number(30.0, "metrics count from this time on", "s", lo=0.0)})
HEADER = Section({
    "name": text(None, "the run's name (default channel-reference-controller)"),
    "vehicle": nested(VEHICLE),
    "channel": Field("any", None, f"the controlled channel ({', '.join(CHANNELS)}), or a steering and a dive "
                     "channel together (vehicle mode, e.g. [yaw, depth])"),
    "reference": _MAPPING_WITH_KIND,
    "controller": _MAPPING_WITH_KIND,
    "disturbance": Field("any", None, "disturbance levels (auv_plant_sim)"),
    "duration": number(600.0, "run length", "s", lo=0.0, lo_open=True, hi=1e6),
    "sample_times": nested(SAMPLE_TIMES),
    "seed": integer(0, "seed of every random process of the run", lo=0, hi=2**63 - 1),
    "metrics": nested(METRICS),
    "initial": Field("any", None, "initial state (auv_plant_sim)"),
    "preview_steps": integer(DEFAULT_PREVIEW, "reference samples published ahead of now (default: 10, or "
                             "what the controller kind declares: a planning kind its horizon)", lo=0, hi=1000),
})
REQUIRED_KEYS = ("channel", "reference", "controller")
PER_CHANNEL = ("reference", "controller")
"""Sections a vehicle-mode scenario gives once per channel."""


@dataclass(frozen=True)
class Scenario:
    """A checked scenario. ``reference``, ``controller``, ``disturbance`` and ``initial``
    are the sections as given (their owners build from them)."""

    name: str
    channel: str
    reference: dict
    controller: dict
    channels: tuple[str, ...] = ()
    vehicle_set: str = "paper"
    vehicle_overrides: dict = field(default_factory=dict)
    design_overrides: dict | None = None
    disturbance: dict = field(default_factory=dict)
    duration: float = 600.0
    plant_dt: float = 0.01
    control_dt: float = 0.05
    seed: int = 0
    settle_time: float = 30.0
    initial: dict = field(default_factory=dict)
    preview_steps: int = 10

    def __post_init__(self) -> None:
        if not self.channels:
            object.__setattr__(self, "channels", (self.channel,))

    @property
    def vehicle_mode(self) -> bool:
        """One controller flies a steering and a dive channel together (``channel: [yaw, depth]``)."""
        return len(self.channels) > 1

    def sub(self, channel: str) -> Scenario:
        """The one-channel view of a vehicle-mode scenario: its channel's reference and controller
        sections under the shared header (itself for a one-channel scenario)."""
        if not self.vehicle_mode:
            return self
        if channel not in self.channels:
            raise ScenarioError(f"channel: {channel} is not one of this scenario's {list(self.channels)}")
        return dataclasses.replace(self, name=f"{self.name}.{channel}", channel=channel, channels=(channel,),
                                   reference=self.reference[channel], controller=self.controller[channel],
                                   preview_steps=self.preview_steps)

    def kinds(self) -> dict[str, str]:
        """The controller kind of each channel."""
        return {ch: str(self.sub(ch).controller.get("kind", "")) for ch in self.channels}

    def kind_needs(self) -> dict[str, KindNeeds]:
        """What each channel's controller kind needs of the graph."""
        return {ch: kind_needs(self.sub(ch).controller) for ch in self.channels}

    def measurement_parts(self) -> tuple[str, ...]:
        """The parts a set must hold before the controller answers it (every channel's)."""
        return tuple(dict.fromkeys(p for ch, needs in self.kind_needs().items()
                                   for p in measurement_parts(ch, needs.parts)))

    def logs_controller_status(self) -> bool:
        """Whether a channel's kind asks the plant to record its ``controller/status`` series."""
        return any(needs.status_log for needs in self.kind_needs().values())

    def publish_order(self, published: Sequence[str] = STATE_PARTS) -> tuple[str, ...]:
        """The ``published`` state parts in the order a plant publishes them: those the controller reads first."""
        return publish_order(self.measurement_parts(), published)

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
            "name": self.name, "channel": list(self.channels) if self.vehicle_mode else self.channel,
            "reference": self.reference,
            "controller": self.controller,
            "vehicle": {"set": self.vehicle_set, "overrides": self.vehicle_overrides},
            "disturbance": self.disturbance, "duration": self.duration,
            "sample_times": {"plant": self.plant_dt, "control": self.control_dt},
            "seed": self.seed, "metrics": {"settle_time": self.settle_time},
            "initial": self.initial, "preview_steps": self.preview_steps,
        }
        if self.design_overrides is not None:
            d["vehicle"]["design_overrides"] = self.design_overrides
        return copy.deepcopy(d)


def _kind_section(doc: Mapping, key: str, path: str = "") -> dict:
    value = doc[key]
    if not isinstance(value, Mapping) or not isinstance(value.get("kind"), str):
        raise ScenarioError(f"{path or key}: must be a mapping with a 'kind', got {value!r}")
    return dict(value)


def _channels(value: Any) -> tuple[str, ...]:
    """The header's ``channel``: one of CHANNELS, or [steering, dive] for vehicle mode."""
    if isinstance(value, str) and value in CHANNELS:
        return (value,)
    if isinstance(value, list) and len(value) == 2 and all(isinstance(c, str) and c in CHANNELS for c in value):
        steer = [c for c in value if c in STEERING_CHANNELS]
        if len(steer) == 1:
            return (steer[0], next(c for c in value if c not in STEERING_CHANNELS))
    raise ScenarioError(f"channel: must be one of {', '.join(CHANNELS)}, or a list of one steering channel "
                        f"({', '.join(STEERING_CHANNELS)}) and one dive channel (pitch, depth), got {value!r}")


def _per_channel(doc: dict, key: str, channels: tuple[str, ...]) -> dict:
    """A vehicle-mode section: one mapping with a 'kind' per channel, and no other key."""
    value = doc[key]
    if not isinstance(value, Mapping) or set(value) != set(channels):
        raise ScenarioError(f"{key}: in vehicle mode must map each channel ({', '.join(channels)}) to its own "
                            f"{key} section, got {value!r}")
    return {ch: _kind_section(value, ch, f"{key}.{ch}") for ch in channels}


def _vehicle_set(v: dict) -> str:
    name = str(v.get("set", "paper"))
    if not (is_path(name) or name in available_sets()):
        raise ScenarioError(f"vehicle.set: '{name}' is not one of {', '.join(available_sets())} "
                            "(or the path of a vehicle folder or of its params.yaml)")
    return name


def _sample_times(st: dict, duration: float) -> tuple[float, float]:
    plant_dt, control_dt = st.get("plant", 0.01), st.get("control", 0.05)
    ratio = control_dt / plant_dt
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ScenarioError(f"sample_times.control ({control_dt}) must be a whole multiple of "
                            f"sample_times.plant ({plant_dt})")
    if duration / control_dt > MAX_STEPS:
        raise ScenarioError(f"duration: {duration:g} s at sample_times.control {control_dt:g} s is "
                            f"{duration / control_dt:.3g} steps; at most {MAX_STEPS}")
    return plant_dt, control_dt


def scenario_from_dict(doc: Any, source: str = "scenario",
                       sections: Mapping[str, SectionCheck] | None = None) -> Scenario:
    """Check a scenario mapping (the header, and each section in ``sections`` by its owner's check)."""
    if not isinstance(doc, Mapping):
        raise ScenarioError(f"{source}: the top level must be a mapping, got {type(doc).__name__}")
    try:
        head = HEADER.check(doc, "")
        missing = [k for k in REQUIRED_KEYS if k not in doc]
        if missing:
            raise ScenarioError(f"{missing[0]}: required ({HEADER.fields[missing[0]].doc or 'see docs/scenarios.md'})")
        channels = _channels(head["channel"])
        if len(channels) == 1:
            ref, ctrl = _kind_section(head, "reference"), _kind_section(head, "controller")
            label, ref_kind, ctrl_kind = channels[0], ref["kind"], ctrl["kind"]
        else:
            ref, ctrl = _per_channel(head, "reference", channels), _per_channel(head, "controller", channels)
            label = "+".join(channels)
            ref_kind = "+".join(dict.fromkeys(ref[c]["kind"] for c in channels))
            ctrl_kind = "+".join(dict.fromkeys(ctrl[c]["kind"] for c in channels))
        vehicle = head.get("vehicle", {})
        duration = head.get("duration", 600.0)
        plant_dt, control_dt = _sample_times(head.get("sample_times", {}), duration)
        scn = Scenario(
            name=head.get("name") or f"{label}-{ref_kind}-{ctrl_kind}", channel=label, channels=channels,
            reference=ref, controller=ctrl, vehicle_set=_vehicle_set(vehicle),
            vehicle_overrides=dict(vehicle.get("overrides") or {}), design_overrides=vehicle.get("design_overrides"),
            disturbance=dict(doc.get("disturbance") or {}), duration=duration, plant_dt=plant_dt,
            control_dt=control_dt, seed=head.get("seed", 0),
            settle_time=head.get("metrics", {}).get("settle_time", 30.0), initial=dict(doc.get("initial") or {}),
            preview_steps=head.get("preview_steps", max(kind_needs(ctrl[c]).preview for c in channels)
                                   if len(channels) > 1 else kind_needs(ctrl).preview),
        )
        scn.vehicle_params()
        scn.design_params()
        for key, check in (sections or {}).items():
            if key in PER_CHANNEL and len(channels) > 1:
                for ch in channels:
                    check(doc[key][ch], f"{key}.{ch}", head | {"channel": ch})
            else:
                check(doc.get(key), key, head | {"channel": channels[0]} if len(channels) > 1 else head)
    except ValueError as exc:  # ConfigError, and a parameter file's own errors
        raise ScenarioError(f"{source}: {exc}" if source != "scenario" else str(exc)) from None
    return scn


def load_scenario(path: str | Path, sections: Mapping[str, SectionCheck] | None = None) -> Scenario:
    """Read and check a scenario YAML file."""
    doc = read_config_file(Path(path), "scenario", ScenarioError)
    return scenario_from_dict(doc, str(path), sections)


def shipped_scenarios_dirs() -> list[Path]:
    """Where the shipped scenarios are installed: ``share/auv_bringup/scenarios`` under each
    ament prefix (the ament index's rule; found by path, so no import of auv_bringup)."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return [Path(p) / "share" / "auv_bringup" / "scenarios" for p in prefixes]


def resolve_scenario(value: str) -> Path:
    """A scenario path, or the name of a shipped one (without .yaml)."""
    path = Path(value).expanduser()
    if path.is_file() or not value or "/" in value:
        return path
    for d in shipped_scenarios_dirs():
        shipped = d / f"{value.removesuffix('.yaml')}.yaml"
        if shipped.is_file():
            return shipped
    return path


def graph_scenario(value: str, seed: int = -1, duration: float = 0.0, plant_rate: float = 0.0,
                   sections: Mapping[str, SectionCheck] | None = None) -> Scenario:
    """The scenario a node runs: the file, with the seed (>= 0), duration (> 0) and plant
    rate (> 0, realtime only) overrides applied and everything checked again."""
    if not value:
        raise ScenarioError("no scenario given (a path to a scenario YAML or a shipped scenario's name)")
    path = resolve_scenario(value)
    scn = load_scenario(path, sections)
    doc = scn.to_dict()
    if seed >= 0:
        doc["seed"] = int(seed)
    if duration > 0:
        doc["duration"] = float(duration)
    if plant_rate > 0:
        doc["sample_times"]["plant"] = 1.0 / plant_rate
    return scenario_from_dict(doc, str(value), sections)
