"""state/rates over DDS: a lockstep plant with ``publish_rates`` sends the gyro's (p, q, r) with
each measurement set (the plant waits for the test's node to subscribe, so it gets every one),
under its stamp, in the body frame, with the scenario's gyro noise and bias
about the true rates; and the run's numbers are the offline run's, to the bit (the gyro has its
own random stream). Its own ROS_DOMAIN_ID, discovery on localhost."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from graph_util import DISTURBANCE, SLOW_TIMEOUTS, Procs, node_args, params_file, ros_env, ros_node, scenario, spin_until

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario
from auv_plant_sim.disturbance import DisturbanceConfig, Disturbances

pytestmark = [pytest.mark.ros, pytest.mark.lockstep, pytest.mark.timeout(240)]
DOMAIN = 88
GYRO = {"noise_gyro": 0.002, "gyro_bias": 0.01}


def _ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def test_a_lockstep_plant_publishes_the_gyro_with_each_measurement_set(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from auv_graph.contract import TRUE_STATE_NAMES
    from auv_graph.ros_io import LOG_QOS

    scn = scenario(tmp_path, "rates", duration=20.0, disturbance={**DISTURBANCE, **GYRO})
    out = tmp_path / "out"
    clock = ["-r", "/clock:=/auv/clock", "--params-file", str(params_file(tmp_path, SLOW_TIMEOUTS))]
    rates, attitude, truth = {}, set(), {}
    with Procs(tmp_path, ros_env(DOMAIN)) as procs, ros_node(DOMAIN) as (node, ex):
        node.create_subscription(Vector3Stamped, "state/rates", lambda m: rates.__setitem__(
            _ns(m), (m.header.frame_id, m.vector.x, m.vector.y, m.vector.z)), LOG_QOS)
        node.create_subscription(Vector3Stamped, "state/attitude", lambda m: attitude.add(_ns(m)), LOG_QOS)
        node.create_subscription(JointState, "sim/true_state", lambda m: truth.__setitem__(
            _ns(m), dict(zip(TRUE_STATE_NAMES, m.position, strict=True))), LOG_QOS)
        for msg_type, topic in ((PointStamped, "state/depth"), (Vector3Stamped, "state/fins"),
                                (DiagnosticArray, "sim/status"), (Clock, "clock")):
            node.create_subscription(msg_type, topic, lambda m: None, LOG_QOS)  # the plant waits for them all
        procs.node("reference", "reference", *clock, *node_args(scn, "lockstep", use_sim_time="true"))
        procs.node("controller", "controller", *clock, *node_args(scn, "lockstep"))
        plant = procs.node("plant", "plant_sim", *clock,
                           *node_args(scn, "lockstep", output_dir=out, publish_rates="true",
                                      wait_for_subscriber_nodes="[graph_test]"))
        deadline = time.monotonic() + 180.0
        while plant.poll() is None and time.monotonic() < deadline:
            spin_until(ex, lambda: False, 0.05)
        spin_until(ex, lambda: len(rates) >= 400 and len(truth) >= 400, 5.0)
        assert plant.returncode == 0, procs.log("plant") + procs.log("controller")
    steps = json.loads((out / "graph.json").read_text())["steps"]
    assert steps == 400 and len(rates) == steps and set(rates) == attitude == set(truth)
    assert {frame for frame, *_ in rates.values()} == {"base_link_frd"}
    stamps = sorted(rates)
    err = np.array([[rates[s][1], rates[s][2] - truth[s]["q"], rates[s][3] - truth[s]["r"]] for s in stamps])
    assert err.std(axis=0) == pytest.approx([GYRO["noise_gyro"]] * 3, rel=0.2)  # white noise about a bias
    seeded = Disturbances(DisturbanceConfig(**{**DISTURBANCE, **GYRO}), 0.01, 3).gyro_bias  # the run's seed 3
    np.testing.assert_allclose(err.mean(axis=0), seeded, atol=4 * GYRO["noise_gyro"] / math.sqrt(steps))
    assert np.abs(seeded).max() > 10 * GYRO["noise_gyro"] / math.sqrt(steps)  # a bias the test can see
    offline = run(load_scenario(scn)).metrics  # the offline loop reads no gyro: the same numbers
    graph = json.loads((out / "metrics.json").read_text())
    assert graph["rmse"] == offline["rmse"] and graph["stable"] == offline["stable"]
