"""The imu_adapter flies the lockstep graph to the native topics' numbers, within the noise its
conversion adds (the issue's acceptance).

The plant's attitude and depth go to ``sim/attitude`` and ``sim/depth`` (remapped); the test's
node plays a MAVROS driver: it republishes each as MAVROS would, a sensor_msgs/Imu in ENU/FLU
(MAVROS's own ``NED_ENU_Q · q · AIRCRAFT_BASELINK_Q``, rebuilt with scipy) and a
sensor_msgs/FluidPressure [Pa] with the same stamp; the adapter turns them back into
``state/attitude`` and ``state/depth`` for the controller (``state/fins`` comes from the plant as
always). A depth run with the tuned PID cascade (its inner loop reads the pitch) must give the
offline loop's metrics (to 1e-9, relative) and series (to 1e-11): the round trip through a
quaternion and a pressure costs ~1e-15 per sample, and a stable loop does not grow it (seen: at
most 8e-15 m in depth, 3e-15 rad in pitch, 7e-14 rad in the command). Not bit for bit, as the
native topics are: that is the noise the conversion adds. Domain 18 (the file of
test_graph_imu_adapter.py runs in another stage)."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from graph_util import SLOW_TIMEOUTS, Procs, node_args, params_file, ros_env, ros_node, scenario, spin_until
from scipy.spatial.transform import Rotation

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.lockstep, pytest.mark.timeout(240)]
DOMAIN = 18
NED_ENU_Q = Rotation.from_euler("ZYX", [math.pi / 2, 0.0, math.pi])
AIRCRAFT_BASELINK_Q = Rotation.from_euler("ZYX", [0.0, 0.0, math.pi])
RHO, G, P_ATM = 1025.0, 9.80665, 101_325.0


class MavrosShim:
    """The plant's NED/FRD measurements republished as a MAVROS driver publishes them."""

    def __init__(self, node) -> None:
        from geometry_msgs.msg import PointStamped, Vector3Stamped
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import FluidPressure, Imu

        from auv_graph.ros_io import LOG_QOS

        self.Imu, self.FluidPressure = Imu, FluidPressure
        self.imu = node.create_publisher(Imu, "/mavros/imu/data", qos_profile_sensor_data)
        self.pressure = node.create_publisher(FluidPressure, "/mavros/imu/static_pressure", qos_profile_sensor_data)
        node.create_subscription(Vector3Stamped, "sim/attitude", self.on_attitude, LOG_QOS)
        node.create_subscription(PointStamped, "sim/depth", self.on_depth, LOG_QOS)
        self.count = 0

    def on_attitude(self, msg) -> None:
        roll, pitch, yaw = msg.vector.x, msg.vector.y, msg.vector.z
        q = (NED_ENU_Q * Rotation.from_euler("ZYX", [yaw, pitch, roll]) * AIRCRAFT_BASELINK_Q).as_quat()
        out = self.Imu()
        out.header.stamp, out.header.frame_id = msg.header.stamp, "base_link"
        out.orientation.x, out.orientation.y, out.orientation.z, out.orientation.w = (float(v) for v in q)
        out.orientation_covariance = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        self.imu.publish(out)
        self.count += 1

    def on_depth(self, msg) -> None:
        out = self.FluidPressure()
        out.header.stamp, out.header.frame_id = msg.header.stamp, "base_link"
        out.fluid_pressure = P_ATM + RHO * G * msg.point.z
        self.pressure.publish(out)


def test_the_adapter_flies_a_lockstep_depth_run_to_the_offline_numbers(tmp_path):
    scn = scenario(tmp_path, "imu-lockstep", channel="depth", controller={"kind": "pid-tuned"},
                   reference={"kind": "sine", "amplitude": 0.5, "period": 30.0}, duration=20.0)
    slow = params_file(tmp_path, SLOW_TIMEOUTS)
    out = tmp_path / "out"
    clock = ["-r", "/clock:=/auv/clock", "--params-file", str(slow)]
    with Procs(tmp_path, ros_env(DOMAIN)) as procs, ros_node(DOMAIN) as (node, ex):
        shim = MavrosShim(node)
        procs.node("adapter", "imu_adapter", "--params-file", str(slow), "-p", "imu_topic:=/mavros/imu/data",
                   "-p", "depth_topic:=/mavros/imu/static_pressure", "-p", f"water_density:={RHO!r}",
                   "-p", "depth_stamp:=own", module="auv_graph.imu_adapter")
        procs.node("reference", "reference", *clock, *node_args(scn, "lockstep", use_sim_time="true"))
        procs.node("controller", "controller", *clock, *node_args(scn, "lockstep"))
        plant = procs.node("plant", "plant_sim", *clock, "-r", "state/attitude:=sim/attitude",
                           "-r", "state/depth:=sim/depth", *node_args(scn, "lockstep", output_dir=out))
        deadline = time.monotonic() + 180.0
        while plant.poll() is None and time.monotonic() < deadline:
            spin_until(ex, lambda: False, 0.05)
        assert plant.returncode == 0, procs.log("plant") + procs.log("adapter") + procs.log("controller")
    offline = run(load_scenario(scn))
    graph = json.loads((out / "metrics.json").read_text())
    assert graph.keys() == offline.metrics.keys()
    for key, want in offline.metrics.items():
        if isinstance(want, float) and math.isfinite(want):
            assert graph[key] == pytest.approx(want, rel=1e-9, abs=1e-12), key
        else:
            assert graph[key] == want or (want != want and graph[key] != graph[key]), key
    series = np.load(out / "series.npz")
    for key, want in offline.series.items():
        np.testing.assert_allclose(series[key], want, rtol=0, atol=1e-11, err_msg=key)  # seen: 7e-14 (u)
    run_log = json.loads((out / "graph.json").read_text())
    assert run_log["missed_commands"] == 0 and run_log["steps"] == offline.series["t"].size
    assert shim.count >= run_log["steps"]
    assert "refused" not in procs.log("adapter")
