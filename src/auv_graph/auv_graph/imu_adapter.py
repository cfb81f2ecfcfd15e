"""The ``imu_adapter`` node: standard sensor messages in, the contract's measurements out.

A driver that speaks REP-103/105 (MAVROS, most IMU drivers) publishes ``sensor_msgs/Imu`` (the
orientation of the FLU body in ENU) and a depth source (``sensor_msgs/FluidPressure`` in Pa, or a
``geometry_msgs/PointStamped`` position). This node turns them into the contract's
``state/attitude`` (roll, pitch, yaw of the FRD body in NED) and ``state/depth`` (depth positive
down), frame ``ned``, with the input's stamps, by the one rule of :mod:`auv_graph.imu_frames`
(docs/physics.md, "Frames and signs"). Garbage is refused there, counted by kind, logged at most
once a second per kind, and reported on ``imu_adapter/status``.

The controller pairs a set's parts by identical stamps, and a MAVROS driver stamps its Imu and
its pressure apart: with ``depth_stamp:=imu`` (the default) every attitude goes out with the
newest depth under the attitude's stamp (no older than ``depth_max_age``); with ``own`` each depth
keeps its stamp (a driver that stamps both alike, the lockstep simulator). At most one set per
``control_period`` goes out (the contract's rate); the fins (``state/fins``) are not this node's:
start the controller with ``fin_feedback:=false`` or let the driver publish them.

    python -m auv_graph.imu_adapter --ros-args -r __ns:=/auv \\
        -p imu_topic:=/mavros/imu/data -p depth_topic:=/mavros/imu/static_pressure
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import FluidPressure, Imu

from auv_graph.contract import ATTITUDE, DEPTH, FRAME_BODY, FRAME_NED, RATES, step_ns
from auv_graph.imu_frames import (
    ATMOSPHERIC_PRESSURE,
    GRAVITY,
    POSITION_FRAMES,
    QUATERNION_TOLERANCE,
    WATER_DENSITY,
    Attitude,
    HeldDepth,
    OnePerPeriod,
    Position,
    Refusal,
    Refusals,
    attitude_from_imu,
    depth_from_position,
    depth_from_pressure,
    rates_from_imu,
)
from auv_graph.ros_io import COMMON, NEWEST_QOS, PUBLISH_QOS, Param, declare, point, run_node, stamp_ns, vector3

NAME = "imu_adapter"
STATUS_TOPIC = "imu_adapter/status"
DEPTH_SOURCES = ("pressure", "point", "none")
DEPTH_STAMPS = ("imu", "own")
LOG_EVERY_S = 1.0
"""Each kind of refusal is logged at most this often (with its count and the last reason)."""
STATUS_PERIOD_S = 1.0

PARAMS = (
    Param("imu_topic", "imu/data", "sensor_msgs/Imu to read, REP-103: the orientation of the FLU body "
          "(base_link) in ENU, as MAVROS's /mavros/imu/data"),
    Param("depth_topic", "depth", "the depth source's topic (MAVROS: /mavros/imu/static_pressure for "
          "depth_source pressure)"),
    Param("depth_source", "pressure", "pressure: sensor_msgs/FluidPressure [Pa], depth = (p - "
          "atmospheric_pressure) / (water_density * gravity); point: geometry_msgs/PointStamped in "
          "position_frame; none: no state/depth (a heading-only vehicle)", choices=DEPTH_SOURCES),
    Param("position_frame", "enu", "the world frame of a point depth source: enu (z up, negative under "
          "water: depth = -z, north = y, east = x; MAVROS, ArduSub) or ned (z is the depth)",
          choices=POSITION_FRAMES),
    Param("water_density", WATER_DENSITY, "water density [kg/m^3] (sea 1025, fresh 997)", lo=900.0, hi=1100.0),
    Param("atmospheric_pressure", ATMOSPHERIC_PRESSURE, "the pressure [Pa] at the water's surface, where the "
          "depth is 0 (read it at the surface: the weather moves it by +-5 kPa)", lo=50_000.0, hi=120_000.0),
    Param("gravity", GRAVITY, "gravitational acceleration [m/s^2]", lo=9.7, hi=9.9),
    Param("quaternion_tolerance", QUATERNION_TOLERANCE, "how far the orientation's norm may be off 1: within, "
          "it is normalised; beyond, refused", lo=0.0, hi=0.5),
    Param("control_period", 0.05, "at most one measurement set per this period [s] (the scenario's "
          "sample_times.control; 0: every Imu sample)", lo=0.0, hi=10.0),
    Param("depth_stamp", "imu", "imu: the newest depth goes out with each attitude, under the attitude's "
          "stamp (the controller pairs parts by identical stamps); own: each depth with its own stamp",
          choices=DEPTH_STAMPS),
    Param("depth_max_age", 0.5, "depth_stamp imu: the oldest depth [s] paired with an attitude (older: no "
          "state/depth for that attitude, counted stale_depth)", lo=0.0, hi=60.0),
)


class ImuAdapter(Node):
    """The node. No GraphNode: it reads no scenario and has no mode, so it declares none of the common
    parameters (it lets their names pass, for a shared params file); it is a ``ros_io.RunnableNode``,
    so :func:`~auv_graph.ros_io.run_node` gives it the graph's exit codes and stop signals."""

    def __init__(self) -> None:
        super().__init__(NAME)
        self.finished = Future()
        self.p = declare(self, PARAMS, also_known=[p.name for p in COMMON])
        period_ns = step_ns(self.p["control_period"])
        self.attitude_grid, self.depth_grid = OnePerPeriod(period_ns), OnePerPeriod(period_ns)
        self.held = HeldDepth(step_ns(self.p["depth_max_age"]))
        self.refusals = Refusals()
        self.unpaired = Refusals()
        """Attitudes that went out without a depth (depth_stamp imu: none yet, or too old): not garbage."""
        self.logged: dict[str, float] = {}
        self.refused_at: dict[str, float] = {}
        self.published = {"attitude": 0, "depth": 0, "rates": 0}
        self.pub_attitude = self.create_publisher(Vector3Stamped, ATTITUDE, PUBLISH_QOS)
        self.pub_rates = self.create_publisher(Vector3Stamped, RATES, PUBLISH_QOS)
        self.pub_depth = (None if self.p["depth_source"] == "none" else  # no publisher: a depth controller says so
                          self.create_publisher(PointStamped, DEPTH, PUBLISH_QOS))
        self.pub_status = self.create_publisher(DiagnosticArray, STATUS_TOPIC, PUBLISH_QOS)
        self.create_subscription(Imu, self.p["imu_topic"], self.on_imu, NEWEST_QOS)
        self._subscribe_depth()
        self.create_timer(STATUS_PERIOD_S, self.publish_status)
        self.get_logger().info(self.describe())

    def _subscribe_depth(self) -> None:
        source = self.p["depth_source"]
        if source == "pressure":
            self.create_subscription(FluidPressure, self.p["depth_topic"], self.on_pressure, NEWEST_QOS)
        elif source == "point":
            self.create_subscription(PointStamped, self.p["depth_topic"], self.on_point, NEWEST_QOS)

    def describe(self) -> str:
        p = self.p
        depth = {"pressure": f"{self.resolve_topic_name(p['depth_topic'])} (FluidPressure, surface "
                             f"{p['atmospheric_pressure']:g} Pa, water {p['water_density']:g} kg/m^3)",
                 "point": f"{self.resolve_topic_name(p['depth_topic'])} (PointStamped, {p['position_frame']})",
                 "none": "none"}[p["depth_source"]]
        out = f" -> {self.pub_depth.topic_name} (stamps: {p['depth_stamp']})" if self.pub_depth else ""
        return (f"{self.resolve_topic_name(p['imu_topic'])} (Imu, ENU/FLU) -> {self.pub_attitude.topic_name}; "
                f"depth {depth}{out}; one set per {p['control_period']:g} s")

    def accept_changes(self) -> None:
        """Every parameter is read-only: nothing changes after the start (``run_node`` calls it)."""

    def interrupted(self, signum: int) -> None:
        """Nothing to keep when a signal stops it: the counts are in the log and on the status."""

    def on_imu(self, msg: Imu) -> None:
        o = msg.orientation
        result = attitude_from_imu((o.x, o.y, o.z, o.w), msg.orientation_covariance, msg.header.frame_id,
                                   self.p["quaternion_tolerance"])
        if isinstance(result, Refusal):
            self.refuse(result)
            return
        ns = stamp_ns(msg)
        if self.attitude_grid.keep(ns):
            self.publish_attitude(ns, result)
            self.publish_rates(ns, msg)

    def publish_rates(self, ns: int, msg: Imu) -> None:
        """The Imu's angular velocity as the contract's state/rates, under its attitude's stamp; a
        missing or non-finite one is refused and counted (the attitude still goes out)."""
        w = msg.angular_velocity
        rates = rates_from_imu((w.x, w.y, w.z), msg.angular_velocity_covariance)
        if isinstance(rates, Refusal):
            self.refuse(rates)
            return
        self.pub_rates.publish(vector3(ns, FRAME_BODY, *rates))
        self.published["rates"] += 1

    def publish_attitude(self, ns: int, att: Attitude) -> None:
        self.pub_attitude.publish(vector3(ns, FRAME_NED, att.roll, att.pitch, att.yaw))
        self.published["attitude"] += 1
        if self.pub_depth is not None and self.p["depth_stamp"] == "imu":
            position = self.held.at(ns)
            if isinstance(position, Refusal):
                self.refuse(position, self.unpaired, "attitude without a depth")
            else:
                self.publish_depth(ns, position)

    def on_pressure(self, msg: FluidPressure) -> None:
        self.take_depth(stamp_ns(msg), depth_from_pressure(msg.fluid_pressure, self.p["atmospheric_pressure"],
                                                           self.p["water_density"], self.p["gravity"]))

    def on_point(self, msg: PointStamped) -> None:
        pt = msg.point
        self.take_depth(stamp_ns(msg), depth_from_position(pt.x, pt.y, pt.z, self.p["position_frame"]))

    def take_depth(self, ns: int, result: Position | Refusal) -> None:
        if isinstance(result, Refusal):
            self.refuse(result)
        elif self.p["depth_stamp"] == "imu":
            self.held.hold(ns, result)
        elif self.depth_grid.keep(ns):
            self.publish_depth(ns, result)

    def publish_depth(self, ns: int, pos: Position) -> None:
        self.pub_depth.publish(point(ns, FRAME_NED, pos.north, pos.east, pos.depth))
        self.published["depth"] += 1

    def refuse(self, refusal: Refusal, counts: Refusals | None = None, what: str = "refused") -> None:
        """Count it (in ``counts``, by default the refusals); log its kind at most once per LOG_EVERY_S,
        with the count and the reason."""
        n = (self.refusals if counts is None else counts).add(refusal)
        now = time.monotonic()
        self.refused_at[refusal.kind] = now
        if now - self.logged.get(refusal.kind, -math.inf) >= LOG_EVERY_S:
            self.logged[refusal.kind] = now
            self.get_logger().warning(f"{what} ({refusal.kind}, {n} so far): {refusal.reason}")

    def status_values(self) -> dict[str, Any]:
        values: dict[str, Any] = {f"published_{k}": v for k, v in self.published.items()}
        values["refused"] = self.refusals.total
        values.update({f"refused_{k}": v for k, v in sorted(self.refusals.counts.items())})
        values["unpaired"] = self.unpaired.total
        values.update({f"unpaired_{k}": v for k, v in sorted(self.unpaired.counts.items())})
        return values

    def publish_status(self) -> None:
        """``imu_adapter/status``: the counts (numbers as text, as controller/status), WARN after a
        refusal within the last period, with its reason."""
        now = time.monotonic()
        kind, at = max(self.refused_at.items(), key=lambda item: item[1], default=("", -math.inf))
        recent = now - at < STATUS_PERIOD_S
        level = DiagnosticStatus.WARN if recent else DiagnosticStatus.OK
        message = {**self.unpaired.last, **self.refusals.last}[kind] if recent else "ok"
        values = [KeyValue(key=k, value=str(v)) for k, v in self.status_values().items()]
        msg = DiagnosticArray(status=[DiagnosticStatus(level=level, name=self.get_fully_qualified_name(),
                                                       message=message, hardware_id=NAME, values=values)])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_status.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(ImuAdapter, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
