"""A minimal vehicle driver: the skeleton of what replaces ``plant_sim`` on a real AUV.

It shows the whole contract of docs/interfaces.md in code: every control period it
publishes attitude, depth and measured fin angles with one shared stamp; it applies each
finite ``cmd/fins`` it gets; and with no valid command for ``COMMAND_TIMEOUT`` it puts the
fins amidships itself. Replace :class:`FakeHardware` with your vehicle's I/O.

    python -m auv_bringup.example_driver --ros-args -r __ns:=/auv

then start the reference and controller nodes (realtime) on the same scenario.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import rclpy
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

CONTROL_DT = 0.05  # s: must be the scenario's sample_times.control
COMMAND_TIMEOUT = 0.5  # s
NEUTRAL = (0.0, 0.0)  # rad: rudder, stern planes amidships
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)


@dataclass
class Reading:
    """One sensor sample, in the contract's units and frames (rad, m; NED, FRD)."""

    roll: float
    pitch: float  # nose up +
    yaw: float  # heading, clockwise from north seen from above +
    north: float
    east: float
    depth: float  # down +
    rudder: float  # measured fin angles, signs as in auv_vehicles.models
    stern: float


class FakeHardware:
    """Stands in for the vehicle: the fins go where they are told, nothing else moves."""

    def __init__(self) -> None:
        self.fins = NEUTRAL

    def read(self) -> Reading:
        return Reading(0.0, 0.0, 0.0, 0.0, 0.0, 5.0, *self.fins)

    def set_fins(self, rudder: float, stern: float) -> None:
        self.fins = (rudder, stern)


class ExampleDriver(Node):
    def __init__(self, hardware: FakeHardware) -> None:
        super().__init__("vehicle_driver")
        self.hw = hardware
        self.pub_attitude = self.create_publisher(Vector3Stamped, "state/attitude", QOS)
        self.pub_depth = self.create_publisher(PointStamped, "state/depth", QOS)
        self.pub_fins = self.create_publisher(Vector3Stamped, "state/fins", QOS)
        self.create_subscription(Vector3Stamped, "cmd/fins", self.on_command, QOS)
        self.last_command = -math.inf
        self.neutral = True
        self.create_timer(CONTROL_DT, self.sample)

    def sample(self) -> None:
        """Publish one measurement set; all three messages carry the same stamp."""
        if not self.neutral and time.monotonic() - self.last_command > COMMAND_TIMEOUT:
            self.get_logger().warning(f"no command for {COMMAND_TIMEOUT} s: fins neutral")
            self.hw.set_fins(*NEUTRAL)
            self.neutral = True
        r = self.hw.read()
        stamp = self.get_clock().now().to_msg()
        att = Vector3Stamped()
        att.header.stamp, att.header.frame_id = stamp, "ned"
        att.vector.x, att.vector.y, att.vector.z = r.roll, r.pitch, r.yaw
        pos = PointStamped()
        pos.header.stamp, pos.header.frame_id = stamp, "ned"
        pos.point.x, pos.point.y, pos.point.z = r.north, r.east, r.depth
        fins = Vector3Stamped()
        fins.header.stamp, fins.header.frame_id = stamp, "base_link_frd"
        fins.vector.x, fins.vector.y = r.rudder, r.stern
        self.pub_attitude.publish(att)
        self.pub_depth.publish(pos)
        self.pub_fins.publish(fins)

    def on_command(self, msg: Vector3Stamped) -> None:
        """Apply a command (header.stamp = the measurement it answers); never a non-finite one."""
        rudder, stern = msg.vector.x, msg.vector.y
        if not (math.isfinite(rudder) and math.isfinite(stern)):
            self.get_logger().error("non-finite fin command ignored")
            return
        self.hw.set_fins(rudder, stern)
        self.last_command, self.neutral = time.monotonic(), False


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    try:
        rclpy.spin(ExampleDriver(FakeHardware()))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
