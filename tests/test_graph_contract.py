"""The contract a vehicle driver relies on, against the real controller node over DDS.

The test node plays the driver (and the reference where the test needs one): each case on
its own ROS_DOMAIN_ID, discovery on localhost, with deadlines.
"""

from __future__ import annotations

import time

import pytest
from graph_util import Procs, node_args, ros_env, ros_node, scenario, spin_until

pytestmark = [pytest.mark.ros]


@pytest.mark.timeout(120)
def test_status_from_start_rate_and_qos_warnings_and_the_end_of_a_realtime_run(tmp_path):
    """Before any input the controller says what it waits for, at its rate; a best-effort
    measurement publisher and measurement sets at half the control rate are each a warning
    (state degraded, the reason, one log line); the run ends `duration` after the first
    command with fins neutral and exit 0."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from auv_graph.ros_io import STATE_QOS, parse_status, point, reference_qos, vector3

    domain = 28
    scn = scenario(tmp_path, "contract", duration=6.0)
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain) as (node, ex):
        ctrl = procs.node("controller", "controller", *node_args(scn, "realtime"))
        status, cmds = [], []
        node.create_subscription(DiagnosticArray, "controller/status", lambda m: status.append(
            (time.monotonic(), parse_status(m))), STATE_QOS)
        node.create_subscription(Vector3Stamped, "cmd/fins", lambda m: cmds.append(m), STATE_QOS)
        assert spin_until(ex, lambda: len(status) >= 20, 30), "no status heartbeat before any input"
        first = [s for _, s in status[-20:]]
        assert all(s["state"] == "waiting" and "reference/yaw" in s["reason"] for s in first)
        span = status[-1][0] - status[-20][0]
        assert 19 * 0.05 * 0.5 < span < 19 * 0.05 * 2.0, span  # at about the control rate
        assert not cmds, "a command before any measurement"

        ref = node.create_publisher(PointStamped, "reference/yaw", reference_qos(150))
        best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        sloppy = node.create_publisher(Vector3Stamped, "state/attitude", best_effort)
        attitude = node.create_publisher(Vector3Stamped, "state/attitude", STATE_QOS)
        fins = node.create_publisher(Vector3Stamped, "state/fins", STATE_QOS)
        assert spin_until(ex, lambda: ref.get_subscription_count() > 0, 30)
        now = node.get_clock().now().nanoseconds
        for j in range(200):
            ref.publish(point(now + j * 50_000_000, "ned", 0.0))
        assert spin_until(ex, lambda: attitude.get_subscription_count() > 0, 30)
        assert spin_until(ex, lambda: "waiting for a complete measurement set" in status[-1][1]["reason"], 10)
        assert sloppy.get_subscription_count() == 0  # a reliable reader never matches a best-effort writer
        started = time.monotonic()
        while ctrl.poll() is None and time.monotonic() - started < 15.0:
            ns = node.get_clock().now().nanoseconds
            attitude.publish(vector3(ns, "ned", 0.0, 0.0, 0.01))
            fins.publish(vector3(ns, "base_link_frd", 0.0, 0.0))
            spin_until(ex, lambda: False, 0.1)  # 10 Hz against the scenario's 20 Hz
        spin_until(ex, lambda: False, 0.3)
        states = [s for _, s in status if s.get("state") == "degraded"]
        assert states, [s.get("state") for _, s in status[-5:]]
        reason = states[-1]["reason"]
        assert "QoS mismatch on /auv/state/attitude" in reason and "reliability" in reason
        assert "measurement sets are stamped every 0.1" in reason and "the control period is 0.05 s" in reason
        assert ctrl.poll() == 0, "the controller did not end the realtime run"
        elapsed = time.monotonic() - started
        assert 6.0 < elapsed < 10.0, elapsed
        assert (cmds[-1].vector.x, cmds[-1].vector.y) == (0.0, 0.0)
    log = procs.log("controller")
    assert log.count("degraded: QoS mismatch") == 1 and log.count("degraded: measurement sets are stamped") == 1
    assert "needs reference/yaw, state/attitude, state/fins" in log and "run complete" in log
