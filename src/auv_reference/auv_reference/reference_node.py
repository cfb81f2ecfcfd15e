"""The ``reference`` node: publishes the scenario's reference ahead of time.

A thin shell over :func:`auv_reference.signals.make_signal` (through
:mod:`auv_reference.schedule`, so the samples are the offline loop's floats). Each sample
r(t_j) goes out on ``reference/<channel>`` (geometry_msgs/PointStamped, point.x = value,
header.stamp = t_j) up to ``preview_steps + lead_steps`` control steps before t_j, and
always more than ``preview_steps`` before, so the controller holds r(t_k) … r(t_k+P) when
measurement k arrives. Samples go out in batches of about ``lead_steps``. The topic is
transient-local: a late subscriber gets the samples ahead of now.

Realtime: r(0) is held until the loop is ready (the controller's first ``cmd/fins``), so
the reference's t = 0 is the loop's, whatever the order and gaps of the nodes' starts; the
node exits 0 once the run's time has passed. Lockstep: it exits 0 when /clock reaches the
run's last step; once /clock has stopped for ``peer_timeout`` before that, it exits 1 (the
plant is gone). Either way a recorder has acknowledged every sample first. Its peer (the
controller's ``cmd/fins`` in realtime, the plant's /clock in lockstep) not there within
``start_timeout``, or there but silent for ``start_timeout`` + START_GRACE_S, ends it with exit 1.
"""

from __future__ import annotations

import math
import sys
import time

from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg

from auv_graph import cdr
from auv_graph.contract import (
    CLOCK,
    COMMAND,
    FRAME_NED,
    MAX_LEAD,
    grid_index,
    reference_depth,
    reference_topic,
    step_ns,
)
from auv_graph.ros_io import (
    CLOCK_QOS,
    GraphNode,
    Param,
    read_clock,
    reference_publish_qos,
    run_node,
    stamp_ns,
    use_sim_time,
)
from auv_reference.schedule import ReferenceSchedule, make_reference, reference_window
from auv_reference.spec import SECTIONS

PARAMS = (
    Param("lead_steps", 10, "samples published beyond the preview horizon, in batches of about this many, "
          "so the controller never waits for its window", lo=0, hi=MAX_LEAD),
)


END_GRACE_S = 2.0
"""Realtime: wall seconds past the last sample's time before the node exits 0 (the
controller ends the run a second after its duration; this outlives it)."""
START_GRACE_S = 2.0
"""Wall seconds the reference waits beyond ``start_timeout`` once its peer is there: the peer's own
start timeout, which names what it is missing, comes first."""


class ReferenceNode(GraphNode):
    follows_clock = True
    time_sources = {"realtime": "the reference publishes on ROS wall time",
                    "lockstep": "the reference follows the plant's /clock"}

    def __init__(self) -> None:
        super().__init__("reference", PARAMS, SECTIONS)
        if self.lockstep:
            use_sim_time(self)
        scn = self.scenario()
        self.dt_ns = step_ns(scn.control_dt)
        self.done = False
        # Keep r(t_k+P+1) out by the time step k is measured, so step k+1 never waits for it.
        ahead = scn.preview_steps + self.p["lead_steps"]
        # One schedule and topic per channel (two in vehicle mode), stepped together.
        self.schedules, self.pubs = [], []
        for ch in scn.channels:
            sub = scn.sub(ch)
            values = reference_window(make_reference(sub), 0, scn.steps + scn.preview_steps, scn.control_dt)
            self.schedules.append(ReferenceSchedule(values, ahead, keep=scn.preview_steps + 1, epoch=0))
            self.pubs.append(self.create_publisher(PointStamped, reference_topic(ch),
                                                   reference_publish_qos(reference_depth(scn.preview_steps))))
            self.get_logger().info(f"{sub.reference['kind']} reference for {ch}: {values.size} samples, "
                                   f"{ahead} steps ahead on {self.pubs[-1].topic_name}")
        self.schedule = self.schedules[0]
        # Lockstep time starts at 0. Realtime: r(0) is held (published ahead like any sample)
        # until the controller's first command; the signal's t = 0 is the first step not yet
        # held, so whatever the order and gaps of the nodes' starts, it starts from r(0).
        self.started = self.lockstep
        self.end_grace = int(round(END_GRACE_S / scn.control_dt))
        self.await_subscriber_nodes(self.pubs)
        self.follow_plant()
        self.steps, self.clock_k, self.clock_at = scn.steps, -1, math.nan
        self.start_deadline, self.peer_seen = time.monotonic() + self.p["start_timeout"], False
        if self.lockstep:
            self.publish_due(0)
            self.clock_sub = self.read_subscription(ClockMsg, CLOCK, read_clock, self.on_clock, CLOCK_QOS)
            self.create_timer(0.5, self.watch_clock, clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self.publish([sch.hold(self._now_index()) for sch in self.schedules])
            self.start_sub = self.step_subscription(Vector3Stamped, COMMAND, self.on_command)
            self.timer = self.create_timer(scn.control_dt, self.on_timer)
        self.peer_sub = self.clock_sub if self.lockstep else self.start_sub
        self.waiting_said = False

    def run_publishers(self) -> list:
        return self.pubs

    def on_command(self, msg: Vector3Stamped) -> None:
        """Realtime: the loop is ready (a measurement came and the controller answered it); the
        reference moves from the first step not yet held."""
        if self.started:
            return
        self.started = True
        for sch in self.schedules:
            sch.start()
        self.get_logger().info(f"loop running (first command at {stamp_ns(msg) * 1e-9:.2f} s): the "
                               f"reference moves from {self.schedule.epoch * self.dt_ns * 1e-9:.2f} s")
        self.publish_due(self.schedule.epoch)

    def _now_index(self) -> int:
        return grid_index(self.get_clock().now().nanoseconds, self.dt_ns)

    def on_clock(self, ns: int) -> None:
        """Lockstep: each step's /clock [ns] (one wake-up, where a sim-time timer would take two)."""
        self.clock_k, self.clock_at = grid_index(ns, self.dt_ns), time.monotonic()
        self.publish_due(self.clock_k)
        if self.clock_k >= self.steps - 1 and self.done:
            self.get_logger().info(f"run complete (/clock reached the last step, {self.clock_k}): exiting")
            self.finish_acked(self.pubs)

    def start_timed_out(self) -> bool:
        """Before the run: no peer (realtime the controller, lockstep the plant) within ``start_timeout``,
        or a peer that sent nothing for ``start_timeout`` + START_GRACE_S since it came: exit 1."""
        now = time.monotonic()
        if not self.peer_seen and self.peer_sub.get_publisher_count() > 0:
            self.peer_seen = True
            self.start_deadline = now + self.p["start_timeout"] + START_GRACE_S
        if now <= self.start_deadline:
            return False
        topic = self.peer_sub.topic_name
        what = ("its publisher sent nothing (the loop never started)" if self.peer_seen else
                "no publisher (no " + ("plant" if self.lockstep else "controller") + ")")
        self.get_logger().error(f"start timeout (fault): nothing on {topic} after {self.p['start_timeout']:g} s: "
                                f"{what}; exiting")
        self.finish(1)
        return True

    def watch_clock(self) -> None:
        """Lockstep: /clock gone for ``peer_timeout`` ends the node (0 at the run's end, else 1)."""
        if math.isnan(self.clock_at):
            self.start_timed_out()
            return
        if time.monotonic() - self.clock_at <= self.p["peer_timeout"]:
            return
        if self.clock_k >= self.steps - 1:
            self.get_logger().info(f"run complete (/clock reached step {self.clock_k}, then stopped): exiting")
            self.finish_acked(self.pubs)
            return
        self.get_logger().error(f"no /clock for {self.p['peer_timeout']:g} s after step {self.clock_k} of "
                                f"{self.steps}: the plant is gone (it ended no run on sim/status); exiting")
        self.finish(1)

    def on_timer(self) -> None:
        if self.started:
            now = self._now_index()
            self.publish_due(now)
            if now > self.schedule.epoch + self.schedule.values.size + self.end_grace:
                self.end_on_time()
        elif not self.start_timed_out():
            self.publish([sch.hold(self._now_index()) for sch in self.schedules])

    def end_on_time(self) -> None:
        """Realtime, every sample's time passed: against a driver the run is over; a simulator
        ends it by its steps (a loaded machine slows them below the wall clock: a reference gone
        on time left the launchers waiting for the plant, then tearing it down unwritten)."""
        if not self.simulated():
            self.get_logger().info("run complete: every sample published and its time passed; exiting")
            self.finish_acked(self.pubs)
        elif not self.waiting_said:
            self.waiting_said = True
            self.get_logger().info("every sample published and its time passed; the plant ends the run")

    def publish(self, batches: list[list[tuple[int, float]]]) -> None:
        """One batch of (grid index, value) per channel, on that channel's topic (as bytes:
        :mod:`auv_graph.cdr`)."""
        for pub, samples in zip(self.pubs, batches, strict=True):
            for j, value in samples:
                pub.publish(cdr.stamped(j * self.dt_ns, FRAME_NED, value, 0.0))

    def publish_due(self, now_index: int) -> None:
        self.publish([sch.due(now_index) for sch in self.schedules])
        if all(sch.finished for sch in self.schedules) and not self.done:
            self.done = True
            self.get_logger().info(f"all {self.schedule.values.size} samples published")


def main(args: list[str] | None = None) -> int:
    return run_node(ReferenceNode, "reference", args)


if __name__ == "__main__":
    sys.exit(main())
