"""The node graph's contract, as pure code: channels, topic names, frames, the time grid.

Every node of the graph (plant, reference, controller) reads the same scenario file
(:mod:`auv_graph.scenario`) and builds its own core from it, so the three agree on the
channel, the sample times and the seed without a word on the wire. See
docs/interfaces.md for the contract a vehicle driver implements.

Time: a stamp is integer nanoseconds. Control step k has the stamp ``k·dt_ns`` in
lockstep (sim time starts at 0); any stamp maps back to the nearest grid index
``round(stamp_ns / dt_ns)``, and the step's time is ``k·dt`` exactly as offline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

from auv_graph.schema import Section, flag, number

CHANNELS = ("rudder", "yaw", "pitch", "depth")
"""The paper's four control channels: the rudder servo, yaw (via the rudder), pitch and
depth (via the stern planes)."""
STEERING_CHANNELS = ("rudder", "yaw")
"""Channels that command the rudder; the others command the stern planes."""
MODES = ("lockstep", "realtime")
NEUTRAL = (0.0, 0.0)
"""The safe fin command (rudder, stern) [rad]: fins amidships."""

ATTITUDE = "state/attitude"
DEPTH = "state/depth"
FINS = "state/fins"
RATES = "state/rates"
"""The body's angular rates (geometry_msgs/Vector3Stamped: x = p roll rate, y = q pitch rate,
z = r yaw rate [rad/s], about the FRD body axes, frame :data:`FRAME_BODY`): a gyro's reading, with
its noise and bias. Optional: a plant publishes it with ``publish_rates``, a driver if it has a
gyro, the ``imu_adapter`` from ``sensor_msgs/Imu``; no shipped controller kind reads it yet."""
COMMAND = "cmd/fins"
STATUS = "controller/status"
TRUE_STATE = "sim/true_state"
PLANT_STATUS = "sim/status"
"""The plant's end of the run, once (diagnostic_msgs/DiagnosticArray, reliable, volatile): its
outcome (:data:`RUN_OUTCOMES`), the last step and why, so the other nodes end with it."""
RUN_OUTCOMES = ("complete", "diverged", "aborted")
VEHICLE_STATUS = "vehicle/status"
"""A driver's declaration, once at its start (diagnostic_msgs/DiagnosticArray, reliable,
transient local): value ``max_fin_angle`` [rad], the fins' limit, which the controller keeps its
commands to (docs/interfaces.md, "Declaring the vehicle")."""
MAX_FIN_ANGLE = "max_fin_angle"
CLOCK = "/clock"
FRAME_NED = "ned"
"""Earth frame (north, east, down); attitude is the Euler ZYX angles of the body in it."""
FRAME_BODY = "base_link_frd"
"""Body frame (forward, right, down); fin angles and commands are given in it."""
TRUE_STATE_NAMES = ("v", "r", "psi", "q", "theta", "z", "rudder", "stern")
TRUE_OUTPUT = {"rudder": "rudder", "yaw": "psi", "pitch": "theta", "depth": "z"}
"""The true-state entry that is each channel's output: what the metrics score."""


def true_output(channel: str, true_state) -> float:
    """A channel's noise-free output from a true state in :data:`TRUE_STATE_NAMES` order."""
    return float(true_state[TRUE_STATE_NAMES.index(TRUE_OUTPUT[channel])])
PART_TOPICS = {"attitude": ATTITUDE, "depth": DEPTH, "fins": FINS, "rates": RATES, "true_state": TRUE_STATE}
"""The topic of each measurement part."""
PART_FRAMES = {"attitude": FRAME_NED, "depth": FRAME_NED, "fins": FRAME_BODY, "rates": FRAME_BODY, "true_state": ""}
"""The header.frame_id each measurement part must carry (the true state: any)."""
STATUS_STATES = ("waiting", "running", "degraded", "fault")
"""controller/status ``state``: waiting (for its first complete measurement set or its
reference), running, degraded (running, with a warning: a measurement rate off the control
rate, a QoS mismatch), fault (no valid measurement: fins neutral); ``reason`` says why."""
RATE_TOLERANCE = 0.10
"""Measurement sets arriving more than this fraction off the control period are a warning."""
STATE_PARTS = ("attitude", "depth", "fins")
"""The parts of a measurement set, one topic each (ATTITUDE, DEPTH, FINS)."""
CHANNEL_PARTS = {"rudder": ("fins",), "yaw": ("attitude",), "pitch": ("attitude",),
                 "depth": ("attitude", "depth")}
"""The parts each channel's controllers read (depth: the cascade's inner loop reads the
pitch of ``attitude``). The controller answers a set once it holds these (and the parts its
kind declares it reads besides: auv_rnf_controller.kinds); the plant publishes them first."""
DEFAULT_PREVIEW = 10
"""Preview of a scenario that names none, for a kind that declares no preview of its own."""
MAX_LEAD = 50
"""Most reference samples published beyond the preview horizon (reference node's lead_steps)."""


def measurement_parts(channel: str, kind_parts: Sequence[str] = ()) -> tuple[str, ...]:
    """The parts a set must hold before a controller on ``channel`` that also reads ``kind_parts`` answers it."""
    own = CHANNEL_PARTS[channel]
    return own + tuple(p for p in kind_parts if p not in own)


def publish_order(parts_read: Sequence[str], published: Sequence[str] = STATE_PARTS) -> tuple[str, ...]:
    """The ``published`` state parts in the order a plant publishes them: those the controller reads
    first (``state/rates`` is one where the plant publishes it)."""
    first = tuple(p for p in parts_read if p in published)
    return first + tuple(p for p in published if p not in first)


def absolute_reference(spec: Mapping) -> bool:
    """A reference the vehicle flies from where it is (a heading in NED, a depth below the
    surface), shaped by the controller's governor: a mission, or a spec marked ``absolute``.
    Every other reference is the paper's: a deviation around the start, as given."""
    return spec.get("kind") == "mission" or spec.get("absolute") is True


GOVERNOR = Section({
    "adapt": flag(False, "watch the vehicle fly: lower the governor's rate and acceleration while the fins saturate "
                  "or the output lags, learn the steady rate per unit fin online, recover slowly"),
    "floor": number(0.4, "the lowest share of the design rate and acceleration the adaptation may lower them to",
                    lo=0.0, lo_open=True, hi=1.0),
    "estimate": flag(True, "with adapt: the online estimate may lower the rate too (false: the watch alone; "
                     "the estimate is still shown)"),
}, "the governor of an absolute reference (auv_rnf_controller.rate_adaptation)")
"""The ``governor`` key of an absolute reference: whether its limits adapt in flight, and how far."""


def governor_settings(spec: Mapping) -> dict:
    """A reference spec's ``governor`` settings, checked, every default filled in."""
    return GOVERNOR.check(spec.get("governor"), "reference.governor", fill=True)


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


def finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


_OUTPUT_INDEX = {"yaw": 2, "pitch": 1, "depth": 3, "rudder": 4}


class Measurements(NamedTuple):
    """What a vehicle (simulated or real) reports; angles in rad, depth in m (down +).

    Immutable, and a tuple: built once per control step by the plant's log and the
    controller's loop, where a frozen dataclass costs three times as much to make.
    """

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    depth: float = 0.0
    rudder: float = 0.0
    stern: float = 0.0
    p: float = math.nan
    q: float = math.nan
    r: float = math.nan
    """The gyro's roll, pitch and yaw rates [rad/s] about the FRD body axes (``state/rates``); NaN
    where the set holds no rates (only a kind that reads them waits for them)."""

    def output(self, channel: str) -> float:
        """The measured output of a control channel."""
        return self[_OUTPUT_INDEX[channel]]


RATE_OF = {"yaw": "r", "pitch": "q", "depth": "q"}
"""The body rate (a :class:`Measurements` field) about each channel's axis: what a filter reading
the gyro takes of ``state/rates`` (the rudder channel has none)."""


def body_rate(channel: str, meas: Measurements) -> float:
    """The gyro's rate about a channel's axis (:data:`RATE_OF`)."""
    return getattr(meas, RATE_OF[channel])


def measurements(m: dict[str, float]) -> Measurements:
    """A vehicle's readings (the simulator's ``measure()`` mapping) as Measurements."""
    return Measurements(m["roll"], m["pitch"], m["yaw"], m["depth"], m["rudder"], m["stern"])


def fin_index(channel: str) -> int:
    """The fin a channel commands: 0 the rudder, 1 the stern planes."""
    return 0 if channel in STEERING_CHANNELS else 1


def fin_command(channel: str, u: float) -> tuple[float, float]:
    """(rudder, stern) command for a channel's u; the other fin is held at zero."""
    return (u, 0.0) if channel in STEERING_CHANNELS else (0.0, u)
