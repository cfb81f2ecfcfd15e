"""What the graph's three nodes share on the ROS side: QoS, typed parameters, messages, main().

Parameters are declared with a ParameterDescriptor each (description, range, read-only);
a bad value stops the node at start with an error that names the parameter and its
range, and a non-zero exit (:func:`run_node`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
)
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSPolicyKind, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.task import Future

from auv_graph import cdr
from auv_graph.contract import MODES, PLANT_STATUS, split_ns
from auv_graph.publisher_gid import GidTake, endpoint_gid
from auv_graph.scenario import Scenario, ScenarioError, SectionCheck, graph_scenario, installed_sections
from auv_graph.schema import ConfigError, Field
from auv_graph.step_executor import StepExecutor, freeze_heap

STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
"""Measurements, commands, status and the true state: reliable, keep last 10, volatile."""
LOG_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
"""STATE_QOS with a deep reader history, for a subscription that logs every sample (the
plant's ``controller/status``): in lockstep the executor may run a burst of up to
TAKE_BURST command callbacks, each one a step with its own status, before it takes the
statuses, and a keep-last-10 reader would drop the oldest of them."""
PUBLISH_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
"""STATE_QOS with a deep writer history: a reliable keep-last writer drops a sample a slow
reader has not acknowledged once ``depth`` newer ones are out, and a lockstep run outruns a
recorder that stalls for 20 ms by 10 steps; 5000 steps are ~10 s of lockstep. Compatible
with every STATE_QOS subscriber (depth does not take part in matching)."""
NEWEST_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
"""A realtime plant's (or driver's) ``cmd/fins`` reader: only the newest command matters, and a
reliable reader that missed samples (the plant stalled 2 s) holds every newer one back until
the writer's next heartbeat repairs the gap, which kept the fins neutral for ~2 s while
commands flowed. A best-effort reader matches the controller's reliable writer and takes
what comes; a recorder still reads reliably."""
VEHICLE_STATUS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""``vehicle/status``, a driver's declaration: published once, so a late controller gets it too."""
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
"""/clock as rclpy's time source subscribes to it. The lockstep plant's /clock *writer* is
PUBLISH_QOS (reliable, deep history), which matches these best-effort readers too: a
best-effort writer's samples are gone when a busy recorder's transport drops them (102 of
2,400 at load 8), a reliable one repairs them."""
INT_MAX = 2**31 - 1
ACK_SLICE_S = 1.0
"""The longest one wait for acknowledgments lasts (:meth:`GraphNode.await_acks`)."""
WAIT_POLL_S = 0.02


def reference_qos(depth: int) -> QoSProfile:
    """Reliable and transient-local, so a late joiner gets the samples ahead of now."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def reference_publish_qos(depth: int) -> QoSProfile:
    """The reference writer: :func:`reference_qos` with at least PUBLISH_QOS's history. Its readers
    keep ``depth``, but a keep-last writer overwrites a sample a slow reader (a recorder on a loaded
    machine) has not acknowledged yet, and the reference runs ahead; 120 samples lost 21 of 2,411."""
    return reference_qos(max(depth, PUBLISH_QOS.depth))


class ParameterError(ValueError):
    """A parameter value a node cannot start with; the message names the parameter."""


class StartTimeoutError(RuntimeError):
    """What a node waited for at start did not come within ``start_timeout``: a fault, exit 1."""


@dataclass(frozen=True)
class Param:
    """A node parameter: its default fixes the type (a tuple: a string array); lo/hi a range,
    choices a set of strings. Checked with the same :class:`~auv_graph.schema.Field` as
    every config section, and declared with a descriptor that says the same."""

    name: str
    default: Any
    description: str
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = True

    @property
    def field(self) -> Field:
        if self.choices:
            return Field("choice", self.default, self.description, choices=self.choices)
        if isinstance(self.default, tuple):
            return Field("any", self.default, self.description)
        kind = {bool: "bool", int: "int", float: "float", str: "str"}[type(self.default)]
        return Field(kind, self.default, self.description, lo=self.lo, hi=self.hi)

    def allowed(self) -> str:
        return "a string array, e.g. [recorder]" if isinstance(self.default, tuple) else self.field.allowed()

    def descriptor(self, writable: bool = False) -> ParameterDescriptor:
        """Its descriptor (``writable``: not read-only yet, while a string array gets its default)."""
        d = ParameterDescriptor(description=self.description, read_only=self.read_only and not writable)
        if isinstance(self.default, tuple):
            d.type = ParameterType.PARAMETER_STRING_ARRAY
        if self.choices:
            d.additional_constraints = self.allowed()
        if self.lo is not None and isinstance(self.default, float):
            d.floating_point_range = [FloatingPointRange(from_value=float(self.lo), to_value=float(self.hi))]
        elif self.lo is not None:
            d.integer_range = [IntegerRange(from_value=int(self.lo), to_value=int(self.hi), step=1)]
        return d


COMMON = (
    Param("scenario", "", "scenario YAML (path, or the name of a shipped scenario): the one source of "
          "the plant, reference and controller settings, read by all three nodes"),
    Param("mode", "realtime", "time mode: lockstep (plant publishes /clock, steps on each command) or "
          "realtime (wall-clock timer)", choices=MODES),
    Param("seed", -1, "overrides the scenario's seed (-1: the scenario's)", lo=-1, hi=INT_MAX),
    Param("duration", 0.0, "overrides the scenario's duration [s] (0: the scenario's)", lo=0.0, hi=1e6),
    Param("wait_for_subscriber_nodes", (), "names of nodes (e.g. [recorder]) that must subscribe to every "
          "per-run topic this node publishes before it publishes anything, so a recording holds every "
          "message; empty (the default): no wait"),
    Param("peer_timeout", 5.0, "wall seconds a peer the node needs may be gone once the run is under way "
          "(the plant: the controller's commands; the controller: the measurements; the lockstep reference: "
          "/clock) before the node gives up with a message and exit code 1", lo=0.1, hi=3600.0),
    Param("start_timeout", 30.0, "wall seconds to wait at start for what the node needs (the subscriber "
          "nodes above; the plant: also the controller and, in lockstep, the reference) before giving up "
          "with exit code 1", lo=0.0, hi=3600.0),
)


def fq_name(namespace: str, name: str) -> str:
    """A node's fully qualified name from its namespace and name."""
    return f"{namespace.rstrip('/')}/{name}"


def with_gid(sub: Any) -> Any:
    """Make a subscription's callback get ``(msg, publisher GID)`` (:mod:`auv_graph.publisher_gid`;
    it needs the :class:`~auv_graph.step_executor.StepExecutor`, which :func:`run_node` spins)."""
    sub.gid_take = GidTake(sub)
    return sub


UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The name the graph gives an endpoint whose node discovery has not named yet."""


def publishers_of(node: Node, topic: str) -> list[tuple[str, bytes]]:
    """(fully qualified node name, endpoint GID) of every publisher of ``topic`` whose node
    the graph has named (an endpoint is listed a moment before its node's name arrives)."""
    infos = node.get_publishers_info_by_topic(node.resolve_topic_name(topic))
    return [(fq_name(i.node_namespace, i.node_name), endpoint_gid(i)) for i in infos if i.node_name != UNKNOWN_NODE]


def check_given(node: Node, declared: set[str] | None = None, settings_known: bool = True) -> None:
    """ParameterError for a given parameter name that no graph node declares (a misspelling:
    :mod:`auv_graph.startup`); ``settings_known``: controller settings (``yaw.kp``, …) count as
    known, which every node but the controller, once it has declared its own, may take on trust."""
    from auv_graph.startup import unknown_parameter_error

    declared = set(node._parameters) if declared is None else declared
    unknown = unknown_parameter_error(node._parameter_overrides, declared, node.get_name(), settings_known)
    if unknown:
        raise ParameterError(unknown)


def declare(node: Node, params: tuple[Param, ...], also_known: Sequence[str] = ()) -> dict[str, Any]:
    """Declare parameters and return their values; ParameterError names the first bad one, or
    a given name that no graph node declares (:func:`check_given`; ``also_known``: names this node
    does not declare but lets pass, e.g. the common ones of a node that is no GraphNode)."""
    check_given(node, set(node._parameters) | {p.name for p in params} | set(also_known))
    values = {}
    for p in params:
        default = Parameter.Type.STRING_ARRAY if isinstance(p.default, tuple) else p.default
        try:
            value = node.declare_parameter(p.name, default, p.descriptor(writable=isinstance(p.default, tuple))).value
        except InvalidParameterValueException as exc:
            raise ParameterError(f"parameter '{p.name}' must be {p.allowed()} ({p.description}): "
                                 f"{exc}") from None
        except (InvalidParameterTypeException, ParameterUninitializedException) as exc:
            kind = type(p.default).__name__
            raise ParameterError(f"parameter '{p.name}' must be a {kind} {p.allowed()} "
                                 f"(e.g. {p.name}:={p.default!r}): {exc}") from None
        if isinstance(p.default, tuple):
            values[p.name] = tuple(value or ())
            _set_string_array(node, p, value)
            continue
        try:
            values[p.name] = p.field.check(value, f"parameter '{p.name}'")
        except ConfigError as exc:
            raise ParameterError(str(exc)) from None
    return values


def _set_string_array(node: Node, p: Param, value: list[str] | None) -> None:
    """A string-array parameter given no value gets its (empty) default, then its read-only
    descriptor: declared by type alone it would stay unset, and one unset parameter makes the
    node's get_parameters service answer nothing (so ``ros2 param dump`` could not dump it)."""
    if value is None:
        node.set_parameters([Parameter(p.name, Parameter.Type.STRING_ARRAY, list(p.default))])
    node.set_descriptor(p.name, p.descriptor())


def use_sim_time(node: Node) -> None:
    """Follow /clock (lockstep: the plant's)."""
    node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])


def to_time(ns: int) -> Time:
    sec, nanosec = split_ns(ns)
    return Time(sec=sec, nanosec=nanosec)


def time_ns(t: Time) -> int:
    """A builtin_interfaces/Time in integer nanoseconds."""
    return t.sec * 1_000_000_000 + t.nanosec


def stamp_ns(msg: Any) -> int:
    """header.stamp in integer nanoseconds."""
    return time_ns(msg.header.stamp)


def vector3(ns: int, frame: str, x: float, y: float, z: float = 0.0) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.header.stamp, msg.header.frame_id = to_time(ns), frame
    msg.vector.x, msg.vector.y, msg.vector.z = float(x), float(y), float(z)
    return msg


def point(ns: int, frame: str, x: float, y: float = 0.0, z: float = 0.0) -> PointStamped:
    msg = PointStamped()
    msg.header.stamp, msg.header.frame_id = to_time(ns), frame
    msg.point.x, msg.point.y, msg.point.z = float(x), float(y), float(z)
    return msg


def vector_values(msg: Vector3Stamped) -> tuple[float, float, float]:
    return msg.vector.x, msg.vector.y, msg.vector.z


def point_values(msg: PointStamped) -> tuple[float, float, float]:
    return msg.point.x, msg.point.y, msg.point.z


def joint_positions(msg: Any) -> tuple[float, ...]:
    return tuple(msg.position)


def stamped_of(msg: Any) -> cdr.Stamped:
    """A Vector3Stamped or PointStamped message as the :class:`~auv_graph.cdr.Stamped` its bytes read as."""
    v = msg.vector if hasattr(msg, "vector") else msg.point
    return cdr.Stamped(stamp_ns(msg), msg.header.frame_id, (v.x, v.y, v.z))


def stamped_reader(msg_type: Any) -> Callable[[bytes], cdr.Stamped]:
    """A raw Vector3Stamped / PointStamped sample as a :class:`~auv_graph.cdr.Stamped` (any encoding
    :mod:`auv_graph.cdr` does not read goes through rclpy)."""
    def fallback(data: bytes) -> cdr.Stamped:
        return stamped_of(deserialize_message(data, msg_type))

    def read(data: bytes) -> cdr.Stamped:
        return cdr.read_stamped(data, fallback)
    return read


def read_clock(data: bytes) -> int:
    """A raw /clock sample's time [ns]."""
    from rosgraph_msgs.msg import Clock

    return cdr.read_clock(data, lambda raw: time_ns(deserialize_message(raw, Clock).clock))


def read_status(data: bytes) -> tuple[int, dict[str, float | str]]:
    """A raw controller/status sample: its stamp [ns] and :func:`parse_status`'s values."""
    return cdr.read_status(data, _parse_status_bytes)


def status_reader(keys: Sequence[str]) -> Callable[[bytes], tuple[int, dict[str, float | str]]]:
    """:func:`read_status` of only ``keys`` (and ``mode``): a reader that never looks at the rest
    skips their conversion (a sample that goes through rclpy has them all)."""
    keep = frozenset(k.encode() for k in keys)

    def read(data: bytes) -> tuple[int, dict[str, float | str]]:
        return cdr.read_status(data, _parse_status_bytes, keep)
    return read


def _parse_status_bytes(data: bytes) -> tuple[int, dict[str, float | str]]:
    msg = deserialize_message(data, DiagnosticArray)
    return stamp_ns(msg), parse_status(msg)


LEVELS = {"running": DiagnosticStatus.OK, "waiting": DiagnosticStatus.WARN,
          "measurement-timeout": DiagnosticStatus.ERROR}


def status_array(ns: int, name: str, hardware_id: str, status: dict[str, Any]) -> DiagnosticArray:
    """controller/status: one DiagnosticStatus, message = mode, values as exact text (repr)."""
    mode = str(status.get("mode", ""))
    values = [KeyValue(key=k, value=v if isinstance(v, str) else repr(float(v)))
              for k, v in status.items() if k != "mode"]
    level = DiagnosticStatus.WARN if status.get("state") == "degraded" else LEVELS.get(mode, DiagnosticStatus.WARN)
    st = DiagnosticStatus(level=level, name=name, message=mode,
                          hardware_id=hardware_id, values=values)
    msg = DiagnosticArray(status=[st])
    msg.header.stamp = to_time(ns)
    return msg


OUTCOME_LEVELS = {"complete": DiagnosticStatus.OK, "diverged": DiagnosticStatus.WARN,
                  "aborted": DiagnosticStatus.ERROR}


def run_end_array(ns: int, name: str, outcome: str, step: int, steps: int, reason: str) -> DiagnosticArray:
    """sim/status: the plant's end of the run (message = outcome)."""
    values = [KeyValue(key="step", value=str(step)), KeyValue(key="steps", value=str(steps)),
              KeyValue(key="reason", value=reason)]
    msg = DiagnosticArray(status=[DiagnosticStatus(level=OUTCOME_LEVELS[outcome], name=name, message=outcome,
                                                   hardware_id="plant_sim", values=values)])
    msg.header.stamp = to_time(ns)
    return msg


def parse_status(msg: DiagnosticArray) -> dict[str, float | str]:
    """The numbers of a controller/status message back (text values stay text)."""
    out: dict[str, float | str] = {}
    for st in msg.status[:1]:
        out["mode"] = st.message
        for kv in st.values:
            try:
                out[kv.key] = float(kv.value)
            except ValueError:
                out[kv.key] = kv.value
    return out


def _incompatible(topic: str, report: Callable[[str, str], None]) -> Callable[[Any], None]:
    """A QoS-incompatibility event handler that names the topic and the policy that did not match."""
    def callback(info: Any) -> None:
        try:
            policy = QoSPolicyKind(info.last_policy_kind).name.lower()
        except ValueError:
            policy = str(info.last_policy_kind)
        report(topic, policy)
    return callback


class GraphNode(Node):
    """A graph node: declares its parameters, and ``finished`` carries its exit code.

    Its time source is fixed by its mode: ``use_sim_time`` is true only for a node that follows
    the lockstep plant's /clock (``follows_clock``: the reference), given otherwise it stops the
    node at start, and a change at runtime is refused with the reason (it would be ignored).
    """

    follows_clock = False
    """True for a node that follows /clock in lockstep."""
    time_sources = {"realtime": "it runs on wall time", "lockstep": "it runs on wall time"}
    """What the node's time is in each mode (said when ``use_sim_time`` is refused)."""

    def __init__(self, name: str, params: tuple[Param, ...], sections: Mapping[str, SectionCheck]) -> None:
        super().__init__(name)
        self.finished = Future()
        self.sections = sections
        self.refusal_counted = False
        self.p = declare(self, COMMON + params)
        if self.get_parameter("use_sim_time").value and not self.sim_time:
            raise ParameterError(f"parameter 'use_sim_time': {self.time_source()}; it must be false")

    @property
    def sim_time(self) -> bool:
        """Whether this node follows /clock."""
        return self.follows_clock and self.lockstep

    def time_source(self) -> str:
        return f"in {self.p['mode']} {self.time_sources[self.p['mode']]}"

    def accept_changes(self) -> None:
        """From now on (the node is built), parameter changes go through :meth:`on_set`."""
        self.add_on_set_parameters_callback(self._on_set)

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == "use_sim_time" and bool(p.value) != self.sim_time:
                return SetParametersResult(successful=False, reason=f"use_sim_time is fixed by the mode: "
                                           f"{self.time_source()}")
        return self.on_set([p for p in params if p.name != "use_sim_time"])

    def run_publishers(self) -> list:
        """The publishers whose samples readers must have before this node ends (:meth:`finish_acked`)."""
        return []

    def follow_plant(self) -> None:
        """End with the plant's run: its sim/status says the run is over (complete or diverged:
        exit 0 once the readers have everything) or aborted (exit 1), and why."""
        self.create_subscription(DiagnosticArray, PLANT_STATUS, self._on_plant_end, STATE_QOS)

    def interrupted(self, signum: int) -> None:
        """A stop signal ended the node's spin before it finished (the context may be shut down
        already): keep what must not be lost. Nothing here; the plant writes its run."""

    def simulated(self) -> bool:
        """A simulator is in the graph (a publisher of sim/status): it ends a realtime run by its
        steps, which a loaded machine slows below the wall clock; a driver's run ends on time."""
        return self.count_publishers(PLANT_STATUS) > 0

    def _on_plant_end(self, msg: DiagnosticArray) -> None:
        if self.finished.done():
            return
        st = parse_status(msg)
        outcome = st.get("mode")
        where = f"at step {int(st.get('step', -1))} of {int(st.get('steps', -1))}"
        reason = f": {st['reason']}" if st.get("reason") else ""
        if outcome == "aborted":
            self.get_logger().error(f"the plant aborted the run {where}{reason}; exiting")
            self.finish(1)
            return
        said = "run complete (the plant ended the run" if outcome == "complete" else "the plant ended the run ("
        self.get_logger().info(f"{said}{outcome if outcome != 'complete' else ''} {where}{reason}): exiting")
        self.finish_acked(self.run_publishers())

    def on_set(self, params: list[Parameter]) -> SetParametersResult:
        """A change of writable parameters (rclpy has checked type, range and read-only); a node
        with live settings overrides this."""
        return SetParametersResult(successful=True)

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> SetParametersResult:
        """A change asked for over the parameter services (``ros2 param set`` and ``load``): every
        refusal, rclpy's (type, range, read-only, undeclared) as much as this node's (unsafe,
        ``use_sim_time``), is logged with its reason and counted (:meth:`note_refusal`)."""
        self.refusal_counted = False
        names = [p.name for p in parameter_list]
        try:
            result = super().set_parameters_atomically(parameter_list)
        except ParameterNotDeclaredException:  # its own text names no parameter
            result = SetParametersResult(successful=False, reason=f"not a parameter of "
                                         f"{self.get_fully_qualified_name()}: {', '.join(names)}")
        if not result.successful:
            result.reason = self.refusal_reason(names, result.reason)
            self._refused(names, result.reason)
        return result

    def _refused(self, names: list[str], reason: str) -> None:
        self.get_logger().warning(f"setting refused: {reason}")
        if not self.refusal_counted:
            self.note_refusal(names, reason)

    def refusal_reason(self, names: list[str], reason: str) -> str:
        """rclpy's generic read-only text replaced by the parameter's own description (its why)."""
        if reason.startswith("Trying to set a read-only parameter") and names and self.has_parameter(names[0]):
            return f"{names[0]} is read-only: {self.describe_parameter(names[0]).description}"
        return reason

    def note_refusal(self, names: list[str], reason: str) -> None:
        """Count a refused change (a node with a status of its changes overrides this)."""

    def step_publisher(self, msg_type: Any, topic: str, qos: QoSProfile = PUBLISH_QOS,
                       on_incompatible: Callable[[str, str], None] | None = None) -> Any:
        """A publisher for a topic that carries a message every control step.

        Without rclpy's default QoS-event handlers: each is a waitable that the executor
        adds to every wait, ~8 µs apiece per wake-up, which is most of a lockstep step's
        budget. ``on_incompatible(topic, policy)`` is the one handler a node may ask for:
        a subscriber whose QoS cannot match this publisher's.
        """
        cb = None if on_incompatible is None else _incompatible(self.resolve_topic_name(topic), on_incompatible)
        events = PublisherEventCallbacks(incompatible_qos=cb, use_default_callbacks=False)
        return self.create_publisher(msg_type, topic, qos, event_callbacks=events)

    def step_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any], None],
                          qos: QoSProfile = STATE_QOS,
                          on_incompatible: Callable[[str, str], None] | None = None) -> Any:
        """A subscription to a per-step topic, without the default QoS-event handlers (but
        ``on_incompatible``, as for :meth:`step_publisher`)."""
        cb = None if on_incompatible is None else _incompatible(self.resolve_topic_name(topic), on_incompatible)
        events = SubscriptionEventCallbacks(incompatible_qos=cb, use_default_callbacks=False)
        return self.create_subscription(msg_type, topic, callback, qos, event_callbacks=events)

    def owned_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any, bytes], None],
                           qos: QoSProfile = STATE_QOS) -> Any:
        """A per-step stamped-vector subscription whose callback gets ``(Stamped, publisher GID)``."""
        sub = self.step_subscription(msg_type, topic, callback, qos)
        sub.gid_take = GidTake(sub, stamped_reader(msg_type))
        return sub

    def read_subscription(self, msg_type: Any, topic: str, read: Callable[[bytes], Any],
                          callback: Callable[[Any], None], qos: QoSProfile = STATE_QOS,
                          on_incompatible: Callable[[str, str], None] | None = None) -> Any:
        """:meth:`step_subscription`, whose callback gets each sample as ``read`` reads its bytes
        (:mod:`auv_graph.cdr`: no message object is made)."""
        cb = None if on_incompatible is None else _incompatible(self.resolve_topic_name(topic), on_incompatible)
        events = SubscriptionEventCallbacks(incompatible_qos=cb, use_default_callbacks=False)

        def take(data: bytes) -> None:
            callback(read(data))
        return self.create_subscription(msg_type, topic, take, qos, event_callbacks=events, raw=True)

    def stamped_subscription(self, msg_type: Any, topic: str, callback: Callable[[cdr.Stamped], None],
                             qos: QoSProfile = STATE_QOS,
                             on_incompatible: Callable[[str, str], None] | None = None) -> Any:
        """A per-step Vector3Stamped / PointStamped subscription whose callback gets a
        :class:`~auv_graph.cdr.Stamped`."""
        return self.read_subscription(msg_type, topic, stamped_reader(msg_type), callback, qos, on_incompatible)

    def publishers_of(self, topic: str) -> list[tuple[str, bytes]]:
        return publishers_of(self, topic)

    def missing_subscribers(self, publishers: Sequence[Any]) -> list[str]:
        """Topics of ``publishers`` that some node of ``wait_for_subscriber_nodes`` does not subscribe yet.

        A subscription counts once the graph lists its node and the publisher has matched
        every listed subscription (the graph can know of a reader before the writer has
        matched it, and until then a volatile sample would not reach it).
        """
        wanted = set(self.p["wait_for_subscriber_nodes"])
        missing = []
        for pub in publishers:
            infos = self.get_subscriptions_info_by_topic(pub.topic_name)
            if not wanted <= {i.node_name for i in infos} or pub.get_subscription_count() < len(infos):
                missing.append(pub.topic_name)
        return missing

    def await_subscriber_nodes(self, publishers: Sequence[Any]) -> None:
        """Block until the nodes of ``wait_for_subscriber_nodes`` subscribe to every publisher.

        Blocking is fine here: the node publishes nothing before, and discovery runs on the
        middleware's threads, not the executor. StartTimeoutError after ``start_timeout``.
        """
        wanted = self.p["wait_for_subscriber_nodes"]
        if not wanted:
            return
        deadline = time.monotonic() + self.p["start_timeout"]
        while missing := self.missing_subscribers(publishers):
            if time.monotonic() > deadline:
                raise StartTimeoutError(f"node(s) {', '.join(wanted)} not subscribed after "
                                   f"{self.p['start_timeout']:g} s to: {', '.join(missing)}")
            time.sleep(WAIT_POLL_S)
        self.get_logger().info(f"{', '.join(wanted)} subscribed to all {len(publishers)} topics")

    def await_acks(self, publishers: Sequence[Any], timeout_s: float = 30.0) -> None:
        """With subscriber nodes to wait for (a recorder): let them acknowledge everything sent (a
        recorder a stall left behind catches up on the writers' heartbeats: seconds, not 5). In
        waits of ACK_SLICE_S: rclpy holds the GIL in one, and a longer hold looks stuck
        (``startup.GIL_STUCK_S``)."""
        if self.p["wait_for_subscriber_nodes"]:
            for pub in publishers:
                deadline = time.monotonic() + timeout_s
                while not pub.wait_for_all_acked(Duration(seconds=ACK_SLICE_S)) and time.monotonic() < deadline:
                    pass

    def finish_acked(self, publishers: Sequence[Any], code: int = 0) -> None:
        """End with ``code`` once the readers have what was sent: a recorder everything
        (:meth:`await_acks`), any other reader at least the last samples (1 s at most)."""
        self.await_acks(publishers)
        for pub in publishers:
            pub.wait_for_all_acked(Duration(seconds=1.0))
        self.finish(code)

    def listened(self, pub: Any) -> bool:
        """Someone besides the nodes of ``wait_for_subscriber_nodes`` (a recorder) subscribes."""
        if pub.get_subscription_count() == 0:
            return False
        wanted = set(self.p["wait_for_subscriber_nodes"])
        return not wanted or any(i.node_name not in wanted
                                 for i in self.get_subscriptions_info_by_topic(pub.topic_name))

    def scenario(self, plant_rate: float = 0.0, blame: str = "scenario") -> Scenario:
        """The scenario with this node's overrides, its header, this node's ``sections`` and every
        installed package's checked; a bad one is a ParameterError naming ``blame``."""
        try:
            return graph_scenario(self.p["scenario"], self.p["seed"], self.p["duration"], plant_rate,
                                  {**installed_sections(), **self.sections})
        except ScenarioError as exc:
            raise ParameterError(f"parameter '{blame}' ({self.p[blame]!r}): {exc}") from None

    @property
    def lockstep(self) -> bool:
        return self.p["mode"] == "lockstep"

    def finish(self, code: int) -> None:
        if not self.finished.done():
            self.finished.set_result(code)


class RunnableNode(Protocol):
    """What :func:`run_node` needs of a node: a :class:`GraphNode`, or a node of the graph that has no
    scenario (the ``imu_adapter``) and provides the same three."""

    finished: Future

    def accept_changes(self) -> None: ...

    def interrupted(self, signum: int) -> None: ...


SIGNAL_POLL_S = 0.1
"""The longest one wait of a spinning node lasts, so it sees a stop signal's flag: rclpy's thread
wakes the executor before it shuts the context down, and the main thread may look in between."""


def spin(executor: StepExecutor, node: RunnableNode, stop: Any) -> None:
    """Run the node until it finishes or a stop signal comes, with ``stop`` disarmed: an Interrupted
    raised wherever the main thread is would come out of a C extension's call back into Python as
    that extension's error (in ``take_message``, a message's conversion: pybind11's RuntimeError
    'Unable to convert call argument', a traceback and exit 1 instead of 143). The signal only sets
    ``stop.signum`` here; rclpy's handler wakes the executor and shuts the context down."""
    stop.armed = False
    while not node.finished.done() and not stop.signum and rclpy.ok():
        executor.spin_once_until_future_complete(node.finished, SIGNAL_POLL_S)


EXIT_GRACE_S = 10.0
"""Wall seconds a node's shutdown may take once its exit code is known (rclpy's and Fast DDS's
teardown): past that it exits with the code anyway, after a dump of where every thread was."""


def exit_watchdog(code: int) -> None:
    """Make sure the process ends with ``code`` within EXIT_GRACE_S, whatever its teardown does:
    a daemon thread ends it with ``code``, and faulthandler (a C thread, for a teardown that
    hangs holding the GIL) dumps the stacks and ends it with 1 a second later."""
    import faulthandler
    import os
    import threading

    faulthandler.dump_traceback_later(EXIT_GRACE_S + 1.0, exit=True)

    def force() -> None:
        rclpy.logging.get_logger("shutdown").error(f"teardown took over {EXIT_GRACE_S:g} s: where every "
                                                   f"thread was, then exit {code}")
        faulthandler.dump_traceback(all_threads=True)
        os._exit(code)

    timer = threading.Timer(EXIT_GRACE_S, force)
    timer.daemon = True
    timer.start()


def run_node(make: Callable[[], RunnableNode], name: str, args: list[str] | None = None) -> int:
    """main() of a graph node: spin until it finishes. 2 for a bad command line, parameter or
    scenario (one error line), 1 for a start timeout, 0 on SIGINT, 143 on SIGTERM; the exit
    never takes more than EXIT_GRACE_S (:func:`exit_watchdog`)."""
    from rclpy._rclpy_pybind11 import RCLError

    from auv_graph.startup import StopSignals

    stop, code = StopSignals(), 1
    try:
        code = _run_node(make, name, args, stop)
        return code
    finally:
        stop.armed = False  # an attribute store: no signal handler can run before it
        stop.exiting()
        exit_watchdog(code)
        try:
            rclpy.try_shutdown()
        except RCLError:
            pass  # rclpy's signal thread shut the context down first
        stop.restore()


def _keep(node: RunnableNode | None, stop: Any) -> None:
    """A node a stop signal ended mid-run keeps what it must (:meth:`GraphNode.interrupted`)."""
    if node is not None and stop.signum and not node.finished.done():
        node.interrupted(stop.signum)


def _run_node(make: Callable[[], RunnableNode], name: str, args: list[str] | None, stop: Any) -> int:
    import sys

    from rclpy._rclpy_pybind11 import RCLError

    from auv_graph.startup import Interrupted, argument_error, rcl_error_text

    log = rclpy.logging.get_logger(name)
    node = None
    try:
        try:
            stop.arm()
            error = argument_error(sys.argv if args is None else args)
            if error:
                raise ParameterError(error)
            try:
                rclpy.init(args=args)
            except RCLError as exc:
                raise ParameterError(rcl_error_text(exc)) from None
            stop.watch()
            executor = StepExecutor()  # before the node's long start: rclpy's Executor cannot be half made
            node = make()
            node.accept_changes()
            freeze_heap()
            executor.add_node(node)
            spin(executor, node, stop)
            if node.finished.done():
                return int(node.finished.result())
            _keep(node, stop)
            return stop.settle()
        except ParameterError as exc:
            log.error(f"cannot start: {exc}")
            return 2
        except ConfigError as exc:  # a ScenarioError, or a value a core checks as it reads the scenario
            log.error(f"cannot start: parameter 'scenario': {exc}")
            return 2
        except StartTimeoutError as exc:
            log.error(f"start timeout (fault): {exc}")
            return 1
        except ExternalShutdownException:
            _keep(node, stop)
            return stop.settle()
        except RCLError:
            if rclpy.ok():
                raise
            _keep(node, stop)
            return stop.settle()  # rclpy's signal thread shut the context down under a call
    except Interrupted:
        return stop.exit_code
