"""A minimal vehicle driver: the skeleton of what replaces ``plant_sim`` on a real AUV.

It shows the whole contract of docs/interfaces.md in code: every control period (the
scenario's ``sample_times.control``, parameter ``control_period``) it publishes attitude,
depth and measured fin angles with one shared stamp, on the contract's topics and QoS
(:mod:`auv_graph.contract`, ``auv_graph.ros_io.STATE_QOS``); it applies each finite
``cmd/fins`` it gets from the controller (``controller_node``, by its publisher GID:
:mod:`auv_graph.command_owner`; every other publisher's commands are rejected, counted and
logged) that is plausible (finite, within twice ``max_fin_angle``), saturated at
``max_fin_angle``; with no valid command for ``command_timeout`` it puts the fins amidships itself.
It declares its fin limit once, on ``vehicle/status`` (transient local), and the controller keeps
its commands within it. It starts measuring once the controller publishes ``cmd/fins`` and
listens to a state topic (so the controller's first command is already known as its), and gives
up after ``start_timeout`` with an error and exit code 1. A sign map (parameters ``sign_*``, ±1) turns the vehicle's own
conventions into the contract's (NED, FRD, yaw clockwise from north, pitch nose up,
depth down, fin signs as in ``auv_vehicles.models``) and back for the fins.

Replace :class:`FirstOrderVehicle` with your vehicle's I/O. As shipped it is a trivial
model to close the loop with: a first-order yaw rate (Nomoto, gain ``K`` and time constant
``T``) and a depth that follows the stern planes the same way.

    python -m auv_bringup.example_driver --ros-args -r __ns:=/auv -p control_period:=0.05

then start the reference and controller nodes (realtime) on the same scenario, or
``auv launch SCENARIO --mode realtime --no-sim``.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.task import Future

from auv_graph.command_owner import CommandOwner
from auv_graph.contract import (
    ATTITUDE,
    COMMAND,
    DEPTH,
    FINS,
    FRAME_BODY,
    FRAME_NED,
    MAX_FIN_ANGLE,
    NEUTRAL,
    VEHICLE_STATUS,
)
from auv_graph.plausibility import command_problem
from auv_graph.ros_io import NEWEST_QOS, STATE_QOS, VEHICLE_STATUS_QOS, fq_name, publishers_of, with_gid
from auv_graph.step_executor import StepExecutor

SIGNS = ("roll", "pitch", "yaw", "depth", "rudder", "stern")
"""The quantities the sign map covers: +1 where the vehicle's convention is the contract's."""


@dataclass
class Reading:
    """One sensor sample in the vehicle's own conventions (the sign map makes them the contract's)."""

    roll: float
    pitch: float
    yaw: float
    north: float
    east: float
    depth: float
    rudder: float
    stern: float


class FirstOrderVehicle:
    """A stand-in vehicle: yaw rate r' = (−K·δr − r)/T (a positive rudder turns the bow to
    port, as in the ``paper`` set) and the depth rate w' = (K_z·δs − w)/T (a positive stern
    plane dives); the fins go where they are told."""

    def __init__(self, K: float = 0.3, T: float = 2.0, K_z: float = 0.5, depth: float = 5.0) -> None:
        self.K, self.T, self.K_z = K, T, K_z
        self.yaw = self.r = self.w = 0.0
        self.depth = depth
        self.fins = NEUTRAL

    def advance(self, dt: float) -> None:
        rudder, stern = self.fins
        self.r += dt * (-self.K * rudder - self.r) / self.T
        self.w += dt * (self.K_z * stern - self.w) / self.T
        self.yaw += dt * self.r
        self.depth += dt * self.w

    def read(self) -> Reading:
        return Reading(0.0, 0.0, self.yaw, 0.0, 0.0, self.depth, *self.fins)

    def set_fins(self, rudder: float, stern: float) -> None:
        self.fins = (rudder, stern)


class ExampleDriver(Node):
    """The driver node; without a ``vehicle`` it drives the stand-in model, whose Nomoto gain is
    parameter ``model_K`` (a negative one is a vehicle whose rudder sign is the contract's opposite)."""

    def __init__(self, vehicle: FirstOrderVehicle | None = None) -> None:
        super().__init__("vehicle_driver")
        self.finished = Future()
        self.vehicle = vehicle or FirstOrderVehicle(K=self.declare_parameter("model_K", 0.3).value,
                                                    depth=self.declare_parameter("model_depth", 5.0).value)
        self.dt = self.declare_parameter("control_period", 0.05).value
        self.timeout = self.declare_parameter("command_timeout", 0.5).value
        self.sign = {k: float(self.declare_parameter(f"sign_{k}", 1.0).value) for k in SIGNS}
        self.publish_fins = bool(self.declare_parameter("publish_fins", True).value)
        self.max_fin = float(self.declare_parameter("max_fin_angle", math.radians(25.0)).value)
        self.start_timeout = float(self.declare_parameter("start_timeout", 30.0).value)
        controller = str(self.declare_parameter("controller_node", "controller").value)
        self.owner = CommandOwner(controller if controller.startswith("/") else
                                  fq_name(self.get_namespace(), controller))
        if not (0.0 < self.dt <= 10.0) or any(s not in (-1.0, 1.0) for s in self.sign.values()):
            raise ValueError(f"control_period must be in (0, 10] s and every sign_* ±1, got {self.dt}, {self.sign}")
        if not 0.0 < self.max_fin <= math.pi / 2:
            raise ValueError(f"max_fin_angle must be in (0, π/2] rad, got {self.max_fin}")
        self.pub_attitude = self.create_publisher(Vector3Stamped, ATTITUDE, STATE_QOS)
        self.pub_depth = self.create_publisher(PointStamped, DEPTH, STATE_QOS)
        self.pub_fins = self.create_publisher(Vector3Stamped, FINS, STATE_QOS)
        with_gid(self.create_subscription(Vector3Stamped, COMMAND, self.on_command, NEWEST_QOS))
        self.rejected = 0
        self.last_command = -math.inf
        self.neutral = True
        self.commands = 0
        self.declare_vehicle()
        self.start_deadline = time.monotonic() + self.start_timeout
        self.wait_timer = self.create_timer(0.05, self.wait_for_controller)

    def declare_vehicle(self) -> None:
        """``vehicle/status``, once: the fin limit [rad] the controller keeps its commands to."""
        self.pub_vehicle = self.create_publisher(DiagnosticArray, VEHICLE_STATUS, VEHICLE_STATUS_QOS)
        st = DiagnosticStatus(level=DiagnosticStatus.OK, name=self.get_fully_qualified_name(), message="ready",
                              hardware_id="example_driver", values=[KeyValue(key=MAX_FIN_ANGLE, value=repr(self.max_fin))])
        msg = DiagnosticArray(status=[st])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_vehicle.publish(msg)

    def controller_listens(self) -> bool:
        """The controller subscribes (matched) to one of the state topics."""
        for pub in (self.pub_attitude, self.pub_depth, self.pub_fins):
            infos = self.get_subscriptions_info_by_topic(pub.topic_name)
            if (any(fq_name(i.node_namespace, i.node_name) == self.owner.expected for i in infos)
                    and pub.get_subscription_count() >= len(infos)):
                return True
        return False

    def declaration_delivered(self) -> bool:
        """The controller has the fin limit before the first measurement: its reader matched and
        acknowledged ``vehicle/status`` (transient local would deliver it later, but a loaded
        machine once let the first commands out at the scenario's ±25° before the ±15° came)."""
        infos = self.get_subscriptions_info_by_topic(self.pub_vehicle.topic_name)
        if not any(fq_name(i.node_namespace, i.node_name) == self.owner.expected for i in infos):
            return False
        return self.pub_vehicle.wait_for_all_acked(Duration(seconds=0.0))

    def wait_for_controller(self) -> None:
        """Measure once the controller publishes ``cmd/fins`` (its publisher locked) and listens."""
        self.owner.update(publishers_of(self, COMMAND))
        for event in self.owner.take_events():
            self.get_logger().info(event)
        listens = self.controller_listens() and self.declaration_delivered()
        if self.owner.present and listens:
            self.wait_timer.cancel()
            self.get_logger().info(f"{self.owner.expected} listens: measuring every {self.dt:g} s")
            self.create_timer(self.dt, self.sample)
        elif time.monotonic() > self.start_deadline:
            self.wait_timer.cancel()
            self.get_logger().error(f"start timeout (fault): no controller after {self.start_timeout:g} s: "
                                    f"{self.owner.expected} publishes {COMMAND}: {self.owner.present}, "
                                    f"listens to the state topics: {listens}; exiting")
            self.finished.set_result(1)

    def sample(self) -> None:
        """Publish one measurement set; all three messages carry the same stamp."""
        if not self.neutral and time.monotonic() - self.last_command > self.timeout:
            self.get_logger().warning(f"no command for {self.timeout} s: fins neutral")
            self.vehicle.set_fins(*NEUTRAL)
            self.neutral = True
        self.vehicle.advance(self.dt)
        r, s = self.vehicle.read(), self.sign
        stamp = self.get_clock().now().to_msg()
        att = Vector3Stamped()
        att.header.stamp, att.header.frame_id = stamp, FRAME_NED
        att.vector.x, att.vector.y, att.vector.z = s["roll"] * r.roll, s["pitch"] * r.pitch, s["yaw"] * r.yaw
        pos = PointStamped()
        pos.header.stamp, pos.header.frame_id = stamp, FRAME_NED
        pos.point.x, pos.point.y, pos.point.z = r.north, r.east, s["depth"] * r.depth
        fins = Vector3Stamped()
        fins.header.stamp, fins.header.frame_id = stamp, FRAME_BODY
        fins.vector.x, fins.vector.y = s["rudder"] * r.rudder, s["stern"] * r.stern
        self.pub_attitude.publish(att)
        self.pub_depth.publish(pos)
        if self.publish_fins:  # false: a vehicle without fin feedback (the controller's fin_feedback:=false)
            self.pub_fins.publish(fins)

    def on_command(self, msg: Vector3Stamped, gid: bytes) -> None:
        """Apply a command (header.stamp = the measurement it answers): the controller's, and plausible."""
        if not self.owner.knows(gid):
            self.owner.update(publishers_of(self, COMMAND))
        accepted = self.owner.accepts(gid)
        for event in self.owner.take_events():
            self.get_logger().warning(event)
        rudder, stern = msg.vector.x, msg.vector.y
        why = (command_problem(self.max_fin, (rudder, stern)) if accepted else
               "not the controller's" if self.owner.knows(gid) else "from a publisher the graph has not named yet")
        if why is not None:
            self.rejected += 1
            if self.rejected == 1 or self.rejected % 100 == 0:
                self.get_logger().error(f"fin command rejected ({self.rejected} so far): {why}")
            return
        limit = self.max_fin
        rudder, stern = (min(max(v, -limit), limit) for v in (rudder, stern))  # the servo saturates
        self.vehicle.set_fins(self.sign["rudder"] * rudder, self.sign["stern"] * stern)
        self.last_command, self.neutral = time.monotonic(), False
        self.commands += 1
        if self.commands == 1:
            self.get_logger().info("first command applied")


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    try:
        node = ExampleDriver()
        executor = StepExecutor()
        executor.add_node(node)
        executor.spin_until_future_complete(node.finished)
        if node.finished.done():
            return int(node.finished.result())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        rclpy.logging.get_logger("vehicle_driver").error(f"cannot start: {exc}")
        return 2
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
