"""The ``controller`` node: any controller kind of the factory, answering each measurement.

A thin shell over :func:`auv_rnf_controller.factory.make_controller` (through
:mod:`auv_experiments.closed_loop`) and the guards of :mod:`auv_rnf_controller.control_loop`.
Subscribes the measurement parts its channel and kind read (``state/attitude`` for yaw
and pitch, ``state/attitude`` and ``state/depth`` for depth, ``state/fins`` for the
rudder and for the RNF's fin-rate guard, ``sim/true_state`` for the MPC oracle and the LQI with ``state: true``) and
``reference/<channel>`` (vehicle mode: both channels' references and the union of their
parts); publishes ``cmd/fins``, stamped like the
measurement it answers, and ``controller/status`` (diagnostic_msgs/DiagnosticArray) with
each command (to matched readers). With no valid measurement for ``measurement_timeout`` wall seconds it holds
the fins neutral, says so on the status and in the log, and recovers when measurements
return. It publishes ``controller/status`` at the control rate from its start (state waiting,
running, degraded or fault, with the reason), warns once of a measurement rate off the
control rate or a QoS mismatch on any of its topics, and in realtime ends the run
``duration`` after its first command, plus the time the measurements stopped for (a stalled
plant runs that much later; fins neutral, exit 0); in lockstep it exits 0 once it has answered
the run's last step (after a recorder has acknowledged everything). Every input passes the
plausibility gates of the loop (stamps against this node's clock in realtime, frame ids);
another publisher on ``cmd/fins`` is reported (degraded); measurements gone for
``peer_timeout`` once they came end the node (fins neutral, exit 1); no valid measurement set
within ``start_timeout`` of its start ends it too, naming what it still waits for (exit 1). A
driver's ``vehicle/status`` declares its fin limit: the commands are clamped to it, and a limit
other than the scenario's is a warning. With ``reference_datum:=start`` (``auv launch --no-sim``)
a deviation reference is taken around the heading or depth measured at the first step.

The controller's settings are parameters too (:mod:`auv_rnf_controller.live_settings`: ``yaw.kp``,
``depth.outer.ki``, ``yaw.rnf.u_nn_max``, …): the live ones change in flight with ``ros2 param
set``, checked on the design model, from the next control step; the others are read-only.

It needs no clock (the step comes from the stamps, the watchdog runs on wall time), so
it does not follow /clock: a neutral hold sent in lockstep carries a wall-clock stamp,
which a lockstep plant never takes for the answer to one of its steps.
"""

from __future__ import annotations

import math
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from auv_graph import cdr
from auv_graph.contract import (
    COMMAND,
    FRAME_BODY,
    MAX_FIN_ANGLE,
    PART_TOPICS,
    STATUS,
    TRUE_STATE,
    VEHICLE_STATUS,
    grid_index,
    reference_depth,
    reference_topic,
    step_ns,
)
from auv_graph.measured_record import MeasuredRecord
from auv_graph.ros_io import (
    LEVELS,
    VEHICLE_STATUS_QOS,
    GraphNode,
    Param,
    ParameterError,
    check_given,
    parse_status,
    reference_qos,
    run_node,
    stamp_ns,
    stamped_reader,
    vector3,
)
from auv_graph.scenario import ScenarioError
from auv_rnf_controller.control_loop import Answer, make_loop
from auv_rnf_controller.live_settings import Setting, for_loop
from auv_rnf_controller.settings import SECTIONS

PARAMS = (
    Param("measurement_timeout", 0.5, "wall seconds without a valid measurement before the fins are held "
          "neutral (also the longest a measurement waits for its reference window)", lo=0.01, hi=60.0),
    Param("fin_feedback", True, "false: the driver publishes no state/fins; kinds that read the fin angle "
          "estimate it from their own commands through the design model's servo"),
    Param("reference_datum", "origin", "what a deviation reference (the paper's) is around: origin (the "
          "measurements are already deviations from the start: the simulator) or start (a driver's heading and "
          "depth, taken from the first measurement set; auv launch --no-sim sets it)", choices=("origin", "start")),
    Param("output_dir", "", "against a driver (no simulator, which writes its own): the run's record at its "
          "end, series.npz/.csv, metrics.json scored on the measured output and scenario.yaml ('' none)"),
)
EXIT_GRACE_S = 1.0
"""Realtime against a driver (no sim/status): wall seconds past the scenario's duration (from the
loop's first command) before the controller sends fins neutral and exits 0, so the driver's last
measurements are answered. With a simulator the plant's end of the run ends it."""
TOPICS = {"attitude": Vector3Stamped, "depth": PointStamped, "fins": Vector3Stamped, "rates": Vector3Stamped,
          "true_state": JointState}
"""Message type of each measurement part (topics: contract.PART_TOPICS). The stamped ones are read
from their bytes (:mod:`auv_graph.cdr`), the true state as a message."""


def truth_of(msg: JointState) -> cdr.Stamped:
    """sim/true_state as the stamped values a measurement part is (its positions)."""
    return cdr.Stamped(stamp_ns(msg), msg.header.frame_id, tuple(msg.position))


def setting_descriptor(s: Setting) -> ParameterDescriptor:
    """A controller setting's descriptor, as every node parameter's: its text, range, and read-only
    when fixed in flight."""
    return Param(s.name, s.value, s.text(), lo=s.lo, hi=s.hi, read_only=bool(s.fixed)).descriptor()


class ControllerNode(GraphNode):
    time_sources = dict.fromkeys(("realtime", "lockstep"), "the controller keeps no clock: its steps come "
                                 "from the measurement stamps, its watchdog runs on wall time")

    def __init__(self) -> None:
        super().__init__("controller", PARAMS, SECTIONS)
        scn = self.scenario()
        self.scn = scn
        self.kind = "+".join(dict.fromkeys(scn.kinds().values()))
        self.dt_ns = step_ns(scn.control_dt)
        try:
            self.loop = make_loop(scn, strict=self.lockstep, timeout=self.p["measurement_timeout"],
                                  fin_feedback=self.p["fin_feedback"],
                                  start_datum=self.p["reference_datum"] == "start")
        except ScenarioError as exc:
            raise ParameterError(f"parameter 'fin_feedback': {exc}") from None
        self.live = for_loop(self.loop, scn)
        self.record = MeasuredRecord(scn) if self.p["output_dir"] else None
        self.record_written = False
        self._declare_settings()
        self.pub_cmd = self.step_publisher(Vector3Stamped, COMMAND, on_incompatible=self.on_incompatible)
        self.pub_status = self.step_publisher(DiagnosticArray, STATUS, on_incompatible=self.on_incompatible)
        self.status_writer = cdr.StatusWriter(self.get_fully_qualified_name(), self.kind, LEVELS)
        # Measurements only once a recorder (if asked for) takes every command and status.
        self.await_subscriber_nodes(self.run_publishers())
        self.follow_plant()
        self.channel = scn.channel
        self.measuring = False
        self.status_sent = False
        self.run_started = math.nan
        read_point = stamped_reader(PointStamped)
        for ch in scn.channels:
            self.create_subscription(PointStamped, reference_topic(ch), self._on_reference(ch, read_point),
                                     reference_qos(reference_depth(scn.preview_steps)), raw=True)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_subscription(DiagnosticArray, VEHICLE_STATUS, self.on_vehicle, VEHICLE_STATUS_QOS)
        self.start_deadline = time.monotonic() + self.p["start_timeout"]
        self.create_timer(min(self.p["measurement_timeout"] / 2, 0.1), self.watchdog, clock=steady)
        self.create_timer(scn.control_dt, self.heartbeat, clock=steady)
        needs = [reference_topic(ch) for ch in scn.channels] + [PART_TOPICS[p] for p in self.loop.parts]
        self.get_logger().info(f"{self.kind} on {scn.channel} at {scn.control_dt:g} s, preview "
                               f"{scn.preview_steps} steps, {self.p['mode']}; needs {', '.join(needs)}")

    def run_publishers(self) -> list:
        return [self.pub_cmd, self.pub_status]

    def _declare_settings(self) -> None:
        """Each controller setting as a parameter (live ones writable); values given at start (a
        params file, e.g. one ``ros2 param dump`` wrote) are checked and applied like a change."""
        given = {}
        for s in self.live.settings.values():
            try:
                value = self.declare_parameter(s.name, s.value, setting_descriptor(s)).value
            except (InvalidParameterValueException, InvalidParameterTypeException) as exc:
                raise ParameterError(f"parameter '{s.name}': {exc}") from None
            if value != s.value:
                given[s.name] = value
        check_given(self, settings_known=False)
        why, changed = self.live.change(given)
        if why:
            raise ParameterError(f"parameter '{next(iter(given))}': {why}")
        if changed:
            self.get_logger().info(f"settings from the parameters: {'; '.join(changed)}")

    def on_set(self, params: list[Parameter]) -> SetParametersResult:
        """A live setting changed (``ros2 param set``): checked, then in effect from the next step."""
        why, changed = self.live.change({p.name: p.value for p in params if p.name in self.live.settings})
        if why:
            self.refusal_counted = True  # counted by the change itself
            return SetParametersResult(successful=False, reason=why)
        if changed:
            self.get_logger().info(f"setting changed: {'; '.join(changed)} (from the next control step)")
        return SetParametersResult(successful=True)

    def note_refusal(self, names: list[str], reason: str) -> None:
        """A refusal before the settings' own check (rclpy's type, range and read-only checks,
        ``use_sim_time``): counted in ``rejected_settings`` like theirs."""
        self.live.refuse(names, reason)

    def _subscribe_measurements(self) -> None:
        """Listen to the measurements once a reference sample is in: a plant starts when the
        controller listens, so the loop never runs with a controller that has no reference."""
        for part in self.loop.parts:
            msg_type = TOPICS[part]
            if msg_type is JointState:
                self.step_subscription(msg_type, PART_TOPICS[part], self._truth(self._part(part)),
                                       on_incompatible=self.on_incompatible)
            else:
                self.stamped_subscription(msg_type, PART_TOPICS[part], self._part(part),
                                          on_incompatible=self.on_incompatible)
        self.measuring = True
        self.get_logger().info("reference in: listening to the measurements")

    def _clock_ns(self) -> int | None:
        """This node's clock for the stamp gates (realtime; lockstep stamps are sim time: None)."""
        return None if self.lockstep else self.get_clock().now().nanoseconds

    def _part(self, name: str) -> Callable[[cdr.Stamped], None]:
        def callback(msg: cdr.Stamped) -> None:
            start = time.monotonic()
            if self.record is not None:
                self.record.measured(msg.stamp_ns, name, msg.values)
            answers = self.loop.add_part(msg.stamp_ns, name, msg.values, start, self._clock_ns(), msg.frame_id)
            self.publish(answers)
            if answers:
                self.loop.note_compute(time.monotonic() - start)
        return callback

    @staticmethod
    def _truth(callback: Callable[[cdr.Stamped], None]) -> Callable[[JointState], None]:
        def truth(msg: JointState) -> None:
            callback(truth_of(msg))
        return truth

    def _on_reference(self, channel: str, read: Callable[[bytes], cdr.Stamped]) -> Callable[[bytes], None]:
        def callback(data: bytes) -> None:
            msg = read(data)
            clock = self._clock_ns()
            clock_k = None if clock is None else grid_index(clock, self.dt_ns)
            self.publish(self.loop.add_reference(grid_index(msg.stamp_ns, self.dt_ns), msg.values[0], channel,
                                                 clock_k))
            if not self.measuring and self.loop.has_reference:
                self._subscribe_measurements()
        return callback

    def on_incompatible(self, topic: str, policy: str) -> None:
        """A peer whose QoS cannot match ours (docs/interfaces.md gives the contract's): a warning, once."""
        self.loop.warn(f"qos {topic}", f"QoS mismatch on {topic}: a peer's {policy} policy is incompatible "
                       "with the contract's (docs/interfaces.md, QoS)")
        self.log_events()

    def on_vehicle(self, msg: DiagnosticArray) -> None:
        """A driver's declaration (``vehicle/status``): its fin limit, which the commands keep to."""
        st = parse_status(msg)
        declared = st.get(MAX_FIN_ANGLE)
        if not isinstance(declared, float) or not 0.0 < declared <= math.pi / 2:
            self.get_logger().error(f"vehicle/status: max_fin_angle {declared!r} is not an angle in (0, π/2] rad; "
                                    "ignored")
            return
        source = msg.status[0].name or "the driver"
        self.loop.declare_fins(declared, self.scn.vehicle_params().fins.max_angle,
                               self.scn.design_params().fins.max_angle, source)
        self.get_logger().info(f"{source} declares fins of ±{math.degrees(declared):.4g}°")
        self.log_events()

    def start_timed_out(self, now: float) -> bool:
        """Nothing to control within ``start_timeout``: an error naming what is missing, exit 1."""
        missing = self.loop.waiting_for()
        if missing is None or now <= self.start_deadline:
            return False
        hints = [f"{t}: no publisher" + (" (only plant_sim publishes it)" if t == TRUE_STATE else "")
                 for t in [*PART_TOPICS.values(), *map(reference_topic, self.scn.channels)]
                 if t in missing and self.count_publishers(t) == 0]
        self.get_logger().error(f"start timeout (fault): no valid measurement set after "
                                f"{self.p['start_timeout']:g} s; waiting for {missing}"
                                + (f" ({'; '.join(hints)})" if hints else "") + "; exiting")
        self.finish(1)
        return True

    def watchdog(self) -> None:
        now = time.monotonic()
        if self.start_timed_out(now):
            return
        me = self.get_fully_qualified_name()
        self.loop.note_publishers([node for node, _ in self.publishers_of(COMMAND) if node != me])
        self.publish(self.loop.poll(now))
        if self.loop.peer_lost(now, self.p["peer_timeout"]):
            self.measurements_gone()
            return
        if self.driver_run_over(now):
            self.pub_cmd.publish(vector3(self.get_clock().now().nanoseconds, FRAME_BODY, 0.0, 0.0))
            self.get_logger().info(f"run complete ({self.scn.duration:g} s from the first command): fins "
                                   "neutral, exiting")
            self.write_record()
            self.finish_acked([self.pub_cmd, self.pub_status])

    def write_record(self, why: str = "") -> None:
        """Against a driver, with ``output_dir``: the run's record (:mod:`auv_graph.measured_record`);
        ``why`` a run that did not end as planned, said in the record's metrics (``aborted``)."""
        if self.record is None or self.simulated() or self.record_written or self.record.steps == 0:
            return
        self.record_written = True
        out = Path(self.p["output_dir"])
        result = self.record.result(self._fin_limit())
        if why:
            result.metrics["aborted"] = why
        try:
            result.save(out)
        except OSError as exc:
            self.get_logger().error(f"cannot write the run's record to {out} ({exc.strerror or exc})")
            return
        self.get_logger().info(f"run record ({self.record.steps} steps, scored on the measured output) "
                               f"written to {out}")

    def _fin_limit(self) -> float:
        """The fin limit the commands kept to: the driver's declared one, else the scenario's vehicle's."""
        declared = min(lp.fin_limit for lp in getattr(self.loop, "loops", {"": self.loop}).values())
        return declared if math.isfinite(declared) else self.scn.vehicle_params().fins.max_angle

    def interrupted(self, signum: int) -> None:
        """Stopped by a signal against a driver: the record of the steps flown, marked aborted."""
        self.write_record(f"interrupted by {signal.Signals(signum).name}")

    def driver_run_over(self, now: float) -> bool:
        """Realtime against a driver: the scenario's duration has passed since the first command.
        A simulator (a publisher of sim/status) ends the run itself, by its steps: a plant that a
        loaded machine slowed (12,000 steps in 606 s) would otherwise lose its last commands to a
        controller gone on wall time, and abort the run."""
        over = now - self.run_started > self.scn.duration + EXIT_GRACE_S + self.loop.gap_s  # False before the start
        return not self.lockstep and over and not self.simulated()

    def measurements_gone(self) -> None:
        """No measurement for ``peer_timeout``: a lockstep run that reached its last step is
        complete (exit 0); otherwise the driver or plant is gone (fins neutral, exit 1)."""
        self.pub_cmd.publish(vector3(self.get_clock().now().nanoseconds, FRAME_BODY, 0.0, 0.0))
        last = grid_index(self.loop.newest_ns, self.dt_ns)
        if self.lockstep and last >= self.scn.steps - 1:
            self.get_logger().info(f"run complete (step {last} answered, no measurement since): exiting")
            self.finish_acked([self.pub_cmd, self.pub_status])
            return
        self.get_logger().error(f"no valid measurement for {self.p['peer_timeout']:g} s after step {last} "
                                f"of {self.scn.steps}: the vehicle's driver (or plant) is gone; fins neutral, exiting")
        self.write_record(f"no valid measurement for {self.p['peer_timeout']:g} s: the driver is gone")
        self.finish(1)

    def heartbeat(self) -> None:
        """controller/status at the control rate from the start: on each tick of the control-rate
        timer that no command's status went out since the last one."""
        if not self.status_sent:
            self.publish_status(self.get_clock().now().nanoseconds, self.loop.status())
        self.status_sent = False

    def publish_status(self, ns: int, status: dict[str, float | str]) -> None:
        """controller/status, as bytes (:mod:`auv_graph.cdr`), to whoever subscribes: the topic is
        volatile, so a reader that has not matched yet would not get the sample anyway, and one
        that matches gets every status from then on (a recorder the node waits for has matched
        before the first measurement, :meth:`await_subscriber_nodes`). Without one (a lockstep
        run of a kind whose status the plant does not log) the status is neither built nor sent."""
        if self.pub_status.get_subscription_count():
            self.pub_status.publish(self.status_writer.write(ns, status))

    def publish(self, answers: list[Answer]) -> None:
        """Each answer's command, then its status (the command first: it is what the plant waits for)."""
        for a in answers:
            if self.record is not None and a.stamp_ns is not None:
                self.record.answered(a.stamp_ns, a.fins, a.status)
            ns = self.get_clock().now().nanoseconds if a.stamp_ns is None else a.stamp_ns
            self.pub_cmd.publish(cdr.stamped(ns, FRAME_BODY, *a.fins))
            self.publish_status(ns, a.status)
            if a.stamp_ns is not None and math.isnan(self.run_started):
                self.run_started = time.monotonic()
        if answers:
            self.status_sent = True
        self.log_events()
        last = answers[-1].stamp_ns if answers else None
        if self.lockstep and last is not None and grid_index(last, self.dt_ns) >= self.scn.steps - 1:
            self.get_logger().info(f"run complete (the last step, {self.scn.steps - 1}, answered): exiting")
            self.finish_acked([self.pub_cmd, self.pub_status])

    def log_events(self) -> None:
        for event in self.loop.take_events():
            self.get_logger().warning(event)


def main(args: list[str] | None = None) -> int:
    return run_node(ControllerNode, "controller", args)


if __name__ == "__main__":
    sys.exit(main())
