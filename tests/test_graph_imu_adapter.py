"""The imu_adapter node over DDS, fed what a MAVROS driver publishes: sensor_msgs/Imu on
/mavros/imu/data (frame base_link, the FLU body in ENU, best effort as MAVROS's SensorDataQoS) and
sensor_msgs/FluidPressure on /mavros/imu/static_pressure [Pa], or a PointStamped position (ENU,
z up). The contract's topics must carry the NED/FRD angles and the depth of the hydrostatic closed
form, with the input's stamps, one set per control period; garbage is refused and counted on
imu_adapter/status. Each test on its own ROS_DOMAIN_ID (65, 69, 89), discovery on localhost."""

from __future__ import annotations

import math
import signal
import time

import numpy as np
import pytest
from graph_util import Procs, ros_env, ros_node, spin_until
from scipy.spatial.transform import Rotation

pytestmark = [pytest.mark.ros]
ADAPTER = ("imu_adapter", "auv_graph.imu_adapter")
NED_ENU_Q = Rotation.from_euler("ZYX", [math.pi / 2, 0.0, math.pi])
AIRCRAFT_BASELINK_Q = Rotation.from_euler("ZYX", [0.0, 0.0, math.pi])
"""MAVROS's ftf rotations (tests/test_imu_frames.py): what it does to the autopilot's attitude."""
RHO, G, P_ATM = 1025.0, 9.80665, 101_325.0
T0_NS = 1_000 * 10**9 + 10_000_000
"""The first stamp (1000.010 s): off every half step of the 0.05 s grid."""
IMU_DT_NS = 25_000_000
"""The driver's Imu at 40 Hz, twice the control rate: the adapter keeps one per 0.05 s."""
MAVROS_COV = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]


def _ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def _stamp(msg, ns: int, frame: str = "base_link"):
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
    msg.header.frame_id = frame
    return msg


def _imu(ns: int, q, cov=MAVROS_COV, frame: str = "base_link"):
    from sensor_msgs.msg import Imu

    msg = _stamp(Imu(), ns, frame)
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(v) for v in q)
    msg.orientation_covariance = [float(v) for v in cov]
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = 0.01, -0.02, 0.03
    return msg


def _pressure(ns: int, pa: float):
    from sensor_msgs.msg import FluidPressure

    msg = _stamp(FluidPressure(), ns)
    msg.fluid_pressure = float(pa)
    return msg


def _mavros_q(roll: float, pitch: float, yaw: float) -> np.ndarray:
    return (NED_ENU_Q * Rotation.from_euler("ZYX", [yaw, pitch, roll]) * AIRCRAFT_BASELINK_Q).as_quat()


def _attitudes(n: int) -> list[tuple[float, float, float]]:
    """NED roll, pitch, yaw [rad] the autopilot reports: a slow turn through north, nose up, heeled."""
    return [(0.05 * math.sin(0.3 * k), 0.1 + 0.01 * k, math.remainder(-0.5 + 0.08 * k, 2 * math.pi))
            for k in range(n)]


class Seen:
    """What the test's node took from the contract's topics and the adapter's status."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PointStamped, Vector3Stamped

        from auv_graph.ros_io import LOG_QOS

        self.attitude: list[tuple[int, str, tuple[float, float, float]]] = []
        self.depth: list[tuple[int, str, tuple[float, float, float]]] = []
        self.rates: list[tuple[int, str, tuple[float, float, float]]] = []
        self.status: dict[str, str] = {}
        self.warnings: list[str] = []
        node.create_subscription(Vector3Stamped, "state/attitude", lambda m: self.attitude.append(
            (_ns(m), m.header.frame_id, (m.vector.x, m.vector.y, m.vector.z))), LOG_QOS)
        node.create_subscription(PointStamped, "state/depth", lambda m: self.depth.append(
            (_ns(m), m.header.frame_id, (m.point.x, m.point.y, m.point.z))), LOG_QOS)
        node.create_subscription(Vector3Stamped, "state/rates", lambda m: self.rates.append(
            (_ns(m), m.header.frame_id, (m.vector.x, m.vector.y, m.vector.z))), LOG_QOS)
        node.create_subscription(DiagnosticArray, "imu_adapter/status", self.on_status, LOG_QOS)

    def on_status(self, msg) -> None:
        self.status = {kv.key: kv.value for kv in msg.status[0].values}
        self.status["message"] = msg.status[0].message
        if msg.status[0].level == msg.status[0].WARN:
            self.warnings.append(msg.status[0].message)


def _matched(node, ex, pubs, seen_topics: tuple[str, ...], timeout: float = 30.0) -> None:
    """The adapter subscribes to the test's publishers and publishes to the test's subscriptions."""
    ok = spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs)
                    and all(node.count_publishers(t) > 0 for t in seen_topics), timeout)
    assert ok, "the adapter did not match the test's topics"
    spin_until(ex, lambda: False, 0.5)  # the reverse matches settle


def _send(ex, pub, msg) -> None:
    pub.publish(msg)
    spin_until(ex, lambda: False, 0.01)


def _stop(procs: Procs, name: str) -> int:
    proc = procs.procs[name]
    proc.send_signal(signal.SIGINT)
    return proc.wait(timeout=20)


@pytest.mark.timeout(120)
def test_mavros_imu_and_pressure_become_the_contracts_attitude_and_depth(tmp_path):
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import FluidPressure, Imu

    domain = 65
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain) as (node, ex):
        seen = Seen(node)
        imu_pub = node.create_publisher(Imu, "/mavros/imu/data", qos_profile_sensor_data)
        press_pub = node.create_publisher(FluidPressure, "/mavros/imu/static_pressure", qos_profile_sensor_data)
        procs.node("adapter", *ADAPTER[:1], "-p", "imu_topic:=/mavros/imu/data",
                   "-p", "depth_topic:=/mavros/imu/static_pressure", "-p", f"water_density:={RHO!r}",
                   module=ADAPTER[1])
        _matched(node, ex, (imu_pub, press_pub), ("state/attitude", "state/depth", "imu_adapter/status"))
        truth = _attitudes(40)
        depth_at: dict[int, float] = {}
        depth = None
        for k, rpy in enumerate(truth):
            ns = T0_NS + k * IMU_DT_NS
            if k % 4 == 0:  # the pressure at 10 Hz, stamped apart (3 ms before this Imu sample)
                depth = 5.0 + 0.1 * k
                _send(ex, press_pub, _pressure(ns - 3_000_000, P_ATM + RHO * G * depth))
            depth_at[ns] = depth
            _send(ex, imu_pub, _imu(ns, _mavros_q(*rpy)))
        sent = {T0_NS + k * IMU_DT_NS: rpy for k, rpy in enumerate(truth)}
        periods = len({(ns + 25_000_000) // 50_000_000 for ns in sent})  # the 0.05 s steps the stamps fall on
        assert spin_until(ex, lambda: len(seen.attitude) >= periods and len(seen.depth) >= periods, 10.0), \
            procs.log("adapter")
        stamps = [ns for ns, _, _ in seen.attitude]
        steps = [(ns + 25_000_000) // 50_000_000 for ns in stamps]
        assert set(stamps) <= set(sent) and steps == list(range(steps[0], steps[0] + len(steps)))  # one per period
        assert len(stamps) == periods == 21, stamps
        for ns, frame, (roll, pitch, yaw) in seen.attitude:
            r, p, y = sent[ns]
            assert frame == "ned"
            assert roll == pytest.approx(r, abs=1e-9) and pitch == pytest.approx(p, abs=1e-9)
            assert abs(math.remainder(yaw - y, 2 * math.pi)) < 1e-9
        assert [ns for ns, _, _ in seen.depth] == stamps  # each set: the attitude's stamp
        assert spin_until(ex, lambda: len(seen.rates) >= periods, 5.0)
        assert [ns for ns, _, _ in seen.rates] == stamps  # the gyro under its attitude's stamp
        for _, frame, pqr in seen.rates:  # FLU (0.01, -0.02, 0.03) rad/s is FRD (0.01, 0.02, -0.03)
            assert frame == "base_link_frd" and pqr == pytest.approx((0.01, 0.02, -0.03), abs=1e-12)
        for ns, frame, (north, east, down) in seen.depth:
            assert frame == "ned" and north == east == 0.0 and down == pytest.approx(depth_at[ns], abs=1e-9)

        garbage_ns = T0_NS + 100 * IMU_DT_NS
        q = _mavros_q(0.0, 0.0, 0.0)
        at = [garbage_ns + 2 * i * IMU_DT_NS for i in range(4)]
        for msg in [_imu(at[0], (math.nan, 0.0, 0.0, 1.0)), _imu(at[1], 1.2 * q),  # NaN, |q| = 1.2
                    _imu(at[2], q, cov=[-1.0] + [0.0] * 8),  # MAVROS's imu/data_raw: no orientation
                    _imu(at[3], q, frame="base_link_frd")]:  # an FRD body: not REP-103
            _send(ex, imu_pub, msg)
        _send(ex, press_pub, _pressure(garbage_ns, 1013.25))  # hPa, not Pa
        _send(ex, press_pub, _pressure(garbage_ns, math.nan))
        expect = {"refused_not_finite": "2", "refused_not_unit": "1", "refused_no_orientation": "1",
                  "refused_frame": "1", "refused_pressure_range": "1"}
        assert spin_until(ex, lambda: all(seen.status.get(k) == v for k, v in expect.items()), 5.0), \
            (seen.status, seen.attitude[-2:], procs.log("adapter"))
        assert seen.status["refused"] == "6" and seen.status["published_attitude"] == "21"
        assert seen.status["published_rates"] == "21"
        assert seen.status["unpaired"] == "0"
        # WARN within a second of a refusal, with the newest reason (the last two were the pressures)
        assert spin_until(ex, lambda: any("pressure" in w for w in seen.warnings), 3.0), seen.warnings
        assert len(seen.attitude) == 21  # nothing of the garbage went out
        assert _stop(procs, "adapter") == 0
        log = procs.log("adapter")
        assert "refused (no_orientation, 1 so far): orientation_covariance[0] = -1" in log
        assert "refused (pressure_range, 1 so far): pressure 1013.25 Pa gives depth" in log


@pytest.mark.timeout(90)
def test_a_point_depth_in_enu_keeps_its_own_stamps(tmp_path):
    from geometry_msgs.msg import PointStamped
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu

    domain = 69
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain) as (node, ex):
        seen = Seen(node)
        imu_pub = node.create_publisher(Imu, "/mavros/imu/data", qos_profile_sensor_data)
        pos_pub = node.create_publisher(PointStamped, "/mavros/position", qos_profile_sensor_data)
        procs.node("adapter", *ADAPTER[:1], "-p", "imu_topic:=/mavros/imu/data", "-p", "depth_source:=point",
                   "-p", "depth_topic:=/mavros/position", "-p", "depth_stamp:=own", "-p", "control_period:=0.0",
                   module=ADAPTER[1])
        _matched(node, ex, (imu_pub, pos_pub), ("state/attitude", "state/depth"))
        for k in range(10):
            ns = T0_NS + k * 50_000_000
            pos = _stamp(PointStamped(), ns + 7_000_000, "map")
            pos.point.x, pos.point.y, pos.point.z = 2.0 + k, 30.0, -(8.0 + 0.5 * k)  # east, north, up
            _send(ex, pos_pub, pos)
            _send(ex, imu_pub, _imu(ns, _mavros_q(0.0, 0.0, 0.1 * k)))
        assert spin_until(ex, lambda: len(seen.attitude) == 10 and len(seen.depth) == 10, 10.0), procs.log("adapter")
        assert [ns for ns, _, _ in seen.attitude] == [T0_NS + k * 50_000_000 for k in range(10)]
        assert [ns for ns, _, _ in seen.depth] == [T0_NS + k * 50_000_000 + 7_000_000 for k in range(10)]
        for k, (_, frame, (north, east, down)) in enumerate(seen.depth):
            assert frame == "ned" and (north, east, down) == (30.0, 2.0 + k, 8.0 + 0.5 * k)
        for k, (_, _, (roll, pitch, yaw)) in enumerate(seen.attitude):
            assert abs(roll) < 1e-9 and abs(pitch) < 1e-9 and yaw == pytest.approx(0.1 * k, abs=1e-9)
        assert _stop(procs, "adapter") == 0


@pytest.mark.timeout(30)
def test_a_bad_parameter_is_one_line_and_exit_code_2(tmp_path):
    with Procs(tmp_path, ros_env(89)) as procs:
        proc = procs.node("adapter", *ADAPTER[:1], "-p", "depth_source:=sonar", module=ADAPTER[1])
        assert proc.wait(timeout=20) == 2
        deadline = time.monotonic() + 5.0
        while "cannot start" not in procs.log("adapter") and time.monotonic() < deadline:
            time.sleep(0.05)
        assert "cannot start: parameter 'depth_source': must be one of pressure, point, none, got 'sonar'" \
            in procs.log("adapter")


@pytest.mark.timeout(90)
def test_without_a_depth_source_only_the_attitude_goes_out(tmp_path):
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu

    domain = 89
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain) as (node, ex):
        seen = Seen(node)
        imu_pub = node.create_publisher(Imu, "imu/data", qos_profile_sensor_data)  # the default, in /auv
        procs.node("adapter", *ADAPTER[:1], "-p", "depth_source:=none", module=ADAPTER[1])
        _matched(node, ex, (imu_pub,), ("state/attitude",))
        for k in range(5):
            _send(ex, imu_pub, _imu(T0_NS + k * 50_000_000, _mavros_q(0.0, 0.0, 0.0)))
        assert spin_until(ex, lambda: len(seen.attitude) == 5, 10.0), procs.log("adapter")
        assert node.count_publishers("state/depth") == 0 and not seen.depth  # a depth controller says: no publisher
        assert spin_until(ex, lambda: seen.status.get("published_attitude") == "5", 3.0), seen.status
        assert seen.status["unpaired"] == "0" and seen.status["refused"] == "0"
        assert _stop(procs, "adapter") == 0
