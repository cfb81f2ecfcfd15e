"""The node graph's contract, as pure code: topic names, the time grid, scenario overrides.

Every node of the graph (plant, reference, controller) reads the same scenario file and
builds its core from it through :mod:`auv_bringup.closed_loop`, so the three agree on
the channel, the sample times and the seed without a word on the wire. See
docs/interfaces.md for the contract a vehicle driver implements.

Time: a stamp is integer nanoseconds. Control step k has the stamp ``k·dt_ns`` in
lockstep (sim time starts at 0); any stamp maps back to the nearest grid index
``round(stamp_ns / dt_ns)``, and the step's time is ``k·dt`` exactly as offline.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from auv_bringup.scenario import Scenario, ScenarioError, load_scenario, scenario_from_dict

MODES = ("lockstep", "realtime")
NEUTRAL = (0.0, 0.0)
"""The safe fin command (rudder, stern) [rad]: fins amidships."""

ATTITUDE = "state/attitude"
DEPTH = "state/depth"
FINS = "state/fins"
COMMAND = "cmd/fins"
STATUS = "controller/status"
TRUE_STATE = "sim/true_state"
CLOCK = "/clock"
FRAME_NED = "ned"
"""Earth frame (north, east, down); attitude is the Euler ZYX angles of the body in it."""
FRAME_BODY = "base_link_frd"
"""Body frame (forward, right, down); fin angles and commands are given in it."""
TRUE_STATE_NAMES = ("v", "r", "psi", "q", "theta", "z", "rudder", "stern")
STATE_PARTS = ("attitude", "depth", "fins")
"""The parts of a measurement set, one topic each (ATTITUDE, DEPTH, FINS)."""
CHANNEL_PARTS = {"rudder": ("fins",), "yaw": ("attitude",), "pitch": ("attitude",),
                 "depth": ("attitude", "depth")}
"""The parts each channel's controllers read (depth: the cascade's inner loop reads the
pitch of ``attitude``). The controller answers a set once it holds these (and its kind's
:data:`KIND_PARTS`); the plant publishes them first."""
KIND_PARTS = {"rnf": ("fins",), "lqi": ("true_state",)}
"""Parts a controller kind reads beyond its channel's: the RNF's fin-rate guard reads the
measured fin angle, the LQI oracle the true state."""
MAX_LEAD = 50
"""Most reference samples published beyond the preview horizon (reference node's lead_steps)."""
SCENARIO_DIR = Path(__file__).parent / "scenarios"


def measurement_parts(channel: str, kind: str = "") -> tuple[str, ...]:
    """The parts a set must hold before a controller of ``kind`` on ``channel`` answers it."""
    own = CHANNEL_PARTS[channel]
    return own + tuple(p for p in KIND_PARTS.get(kind, ()) if p not in own)


def publish_order(channel: str, kind: str = "") -> tuple[str, ...]:
    """The state parts in the order a plant publishes them: those the controller reads first."""
    first = tuple(p for p in measurement_parts(channel, kind) if p in STATE_PARTS)
    return first + tuple(p for p in STATE_PARTS if p not in first)


def reference_topic(channel: str) -> str:
    return f"reference/{channel}"


def reference_depth(preview_steps: int) -> int:
    """Keep-last depth of the reference topic: more than the samples published ahead at once."""
    return 2 * preview_steps + MAX_LEAD + 50


def step_ns(dt: float) -> int:
    """A sample time in integer nanoseconds."""
    return int(round(dt * 1e9))


def grid_index(stamp_ns: int, dt_ns: int) -> int:
    """The control step a stamp belongs to: round(stamp / dt), in integers."""
    return (int(stamp_ns) + dt_ns // 2) // dt_ns


def split_ns(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a builtin_interfaces/Time."""
    return divmod(int(ns), 1_000_000_000)


def resolve_scenario(value: str) -> Path:
    """A scenario path, or the name of one shipped in auv_bringup/scenarios (without .yaml)."""
    path = Path(value).expanduser()
    if path.is_file() or not value or "/" in value:
        return path
    shipped = SCENARIO_DIR / f"{value.removesuffix('.yaml')}.yaml"
    return shipped if shipped.is_file() else path


def graph_scenario(value: str, seed: int = -1, duration: float = 0.0, plant_rate: float = 0.0) -> Scenario:
    """The scenario a node runs: the file, with the seed (>= 0), duration (> 0) and plant
    rate (> 0, realtime only) overrides applied and everything validated again."""
    if not value:
        raise ScenarioError("no scenario given (a path to a scenario YAML or a shipped scenario's name)")
    scn = load_scenario(resolve_scenario(value))
    doc = scn.to_dict()
    if seed >= 0:
        doc["seed"] = int(seed)
    if duration > 0:
        doc["duration"] = float(duration)
    if plant_rate > 0:
        doc["sample_times"]["plant"] = 1.0 / plant_rate
    return scenario_from_dict(doc, str(value))


class ReferenceSchedule:
    """Which reference samples to publish by when, in batches.

    ``values[i]`` is r(t_i) of the scenario, i = 0 … steps + preview. ``epoch`` is the
    grid index the scenario's t = 0 falls on (0 in lockstep, the start in realtime).
    Once fewer than ``keep`` samples past the present are out, the samples up to
    ``ahead`` steps past it go out together: a batch wakes the subscribers once, not
    once per sample.
    """

    def __init__(self, values: np.ndarray, ahead: int, keep: int, epoch: int = 0) -> None:
        self.values = np.asarray(values, dtype=float)
        self.ahead, self.keep, self.epoch = int(ahead), int(keep), int(epoch)
        self.next = 0

    def due(self, now_index: int) -> list[tuple[int, float]]:
        """(grid index, value) of the samples to publish at ``now_index`` (often none)."""
        now = now_index - self.epoch
        if self.next > now + self.keep:
            return []
        last = min(now + self.ahead, self.values.size - 1)
        out = [(self.epoch + i, float(self.values[i])) for i in range(self.next, last + 1)]
        self.next = max(self.next, last + 1)
        return out

    @property
    def finished(self) -> bool:
        return self.next >= self.values.size


def finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)
