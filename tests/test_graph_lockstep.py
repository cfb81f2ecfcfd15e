"""Lockstep over DDS gives the offline loop's numbers, for the same scenario and seed.

The graph runs through ``auv launch`` (so its happy path, exit 0 at the end of the
scenario, is tested too), each case on its own ROS_DOMAIN_ID.
"""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest
from graph_util import DISTURBANCE, VENV, params_file, ros_env, scenario

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.lockstep, pytest.mark.timeout(180)]

CASES = {
    "pid-tuned": (10, {}),
    "pid-tuned-ff": (11, {"controller": {"kind": "pid-tuned-ff", "gains": {"yaw": {
        "kp": 3.0, "ki": 0.3, "kd": 3.0, "preview_steps": 6, "kff_rate": 1.0}}}, "preview_steps": 8}),
    "lqi": (12, {"channel": "pitch", "reference": {"kind": "sine", "amplitude": 0.1745, "period": 20.0},
                 "controller": {"kind": "lqi"}}),
    "rnf": (13, {"controller": {"kind": "rnf"}}),
    "mpc": (16, {"channel": "depth", "reference": {"kind": "sine", "amplitude": 1.0, "period": 60.0},
                 "controller": {"kind": "mpc"}}),
    "mpc-gyro": (17, {"controller": {"kind": "mpc", "rates": True},
                      "disturbance": {**DISTURBANCE, "noise_gyro": 0.001, "gyro_bias": 0.001}}),
    "vehicle": (14, {"channel": ["yaw", "depth"],
                     "reference": {"yaw": {"kind": "mission", "legs": [[10.0, 0.0], [20.0, 0.5]]},
                                   "depth": {"kind": "mission", "legs": [[15.0, 3.0], [15.0, 6.0]]}},
                     "controller": {"yaw": {"kind": "rnf"}, "depth": {"kind": "lqi"}},
                     "initial": {"psi": 0.1, "z": 1.0}}),
    "remus100": (15, {"channel": ["yaw", "depth"], "vehicle": {"set": "remus100"},
                      "reference": {"yaw": {"kind": "mission", "legs": [[10.0, 0.0], [20.0, 0.5]]},
                                    "depth": {"kind": "mission", "legs": [[15.0, 3.0], [15.0, 6.0]]}},
                      "controller": {"yaw": {"kind": "rnf"}, "depth": {"kind": "pid-tuned-ff"}},
                      "initial": {"psi": 0.1, "z": 1.0}}),
}
"""Each case's ROS_DOMAIN_ID and scenario; ``vehicle`` flies a heading and depth mission (shaped
by the controller's governor from where the vehicle starts) with the RNF on yaw and the LQI on
depth, together; ``remus100`` the same on another vehicle, each node reading its designs from
the vehicle's folder; ``mpc`` the deployable MPC on its Kalman estimate (no ``sim/true_state`` in
the graph); ``mpc-gyro`` the same on yaw with the gyro's rates in its filter (``state/rates``, which
the plant publishes because the kind reads it)."""


def assert_metrics_equal(graph: dict, offline: dict) -> None:
    """Bit for bit: the graph runs the offline loop's very cores, over DDS."""
    assert graph.keys() == offline.keys()
    for key, want in offline.items():
        assert graph[key] == want or (isinstance(want, float) and math.isnan(want) and math.isnan(graph[key])), key


@pytest.mark.parametrize("kind", list(CASES))
def test_lockstep_metrics_equal_offline(kind, tmp_path):
    domain, doc = CASES[kind]
    scn_path = scenario(tmp_path, f"lockstep-{kind}", **doc)
    out = tmp_path / "out"
    cmd = [str(VENV / "bin" / "auv"), "launch", str(scn_path), "--mode", "lockstep", "--out", str(out),
           "--domain-id", str(domain), "--params-file", str(params_file(tmp_path))]
    proc = subprocess.run(cmd, env=ros_env(domain), capture_output=True, text=True, timeout=150)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "plant_sim finished the scenario" in proc.stdout

    offline = run(load_scenario(scn_path))
    assert_metrics_equal(json.loads((out / "metrics.json").read_text()), offline.metrics)
    series = np.load(out / "series.npz")
    for key, want in offline.series.items():
        np.testing.assert_array_equal(series[key], want, err_msg=key)
    graph = json.loads((out / "graph.json").read_text())
    assert graph["missed_commands"] == 0 and graph["steps"] == offline.series["t"].size
