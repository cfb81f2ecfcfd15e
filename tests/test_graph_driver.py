"""The example driver, written from docs/interfaces.md, flies its stand-in model against the
real reference and controller nodes (``auv launch --no-sim``, realtime, over DDS)."""

from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest
from graph_util import VENV, Procs, params_file, ros_env, ros_node, scenario, spin_until

pytestmark = [pytest.mark.ros]


def _fly(tmp_path, domain: int, driver_args: list[str], launch_args: tuple[str, ...] = ()) -> dict:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Vector3Stamped

    from auv_graph.ros_io import STATE_QOS, parse_status, reference_qos

    scn = scenario(tmp_path, f"driver{domain}", reference={"kind": "sine", "amplitude": 0.1, "period": 20.0},
                   disturbance={}, duration=6.0)
    env = ros_env(domain)
    with Procs(tmp_path, env) as procs, ros_node(domain) as (node, ex):
        yaw, ref, status = [], {}, []
        node.create_subscription(Vector3Stamped, "state/attitude",
                                 lambda m: yaw.append((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                                                       m.vector.z)), STATE_QOS)
        node.create_subscription(PointStamped, "reference/yaw", lambda m: ref.__setitem__(
            m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.point.x), reference_qos(150))
        node.create_subscription(DiagnosticArray, "controller/status", lambda m: status.append(parse_status(m)),
                                 STATE_QOS)
        procs.start("driver", [sys.executable, "-m", "auv_bringup.example_driver", "--ros-args", "-r",
                               "__ns:=/auv", *driver_args])
        launch = procs.start("launch", [str(VENV / "bin" / "auv"), "launch", str(scn), "--mode", "realtime",
                                        "--no-sim", "--domain-id", str(domain), *launch_args])
        deadline = time.monotonic() + 60.0
        while launch.poll() is None and time.monotonic() < deadline:
            spin_until(ex, lambda: False, 0.05)
        assert launch.returncode == 0, procs.log("launch")
        log = procs.log("launch")
    assert "controller finished the scenario" in log and "run complete" in log
    assert "needs reference/yaw, state/attitude" in log and "state/attitude, state/fins" not in log
    running = [s for s in status if s.get("mode") == "running"]
    assert running and all(s["state"] == "running" for s in running[20:]), {s.get("reason") for s in running}
    # The reference's grid and the driver's stamps differ: pair each measurement with the
    # latest reference sample at or before it.
    keys = np.array(sorted(ref))
    err = []
    for ns, psi in yaw[-60:]:  # the last 3 s of 6
        i = np.searchsorted(keys, ns, side="right") - 1
        if i >= 0:
            err.append(psi - ref[keys[i]])
    return {"rms": math.sqrt(float(np.mean(np.square(err)))), "samples": len(err), "status": running[-1]}


@pytest.mark.timeout(150)
def test_the_example_driver_closes_the_loop_and_its_sign_map_undoes_a_flipped_rudder(tmp_path):
    """A vehicle whose rudder sign is the contract's opposite, with the sign map that says so, and
    no fin feedback: the driver publishes no state/fins and the controller (``fin_feedback:=false``)
    estimates the fin from its commands. (Measured by hand: the same vehicle without
    ``sign_rudder:=-1`` saturates the rudder and leaves 0.57 rad RMS.)"""
    params = params_file(tmp_path, {"/**/controller": {"ros__parameters": {"fin_feedback": False}}}, "nofins")
    run = _fly(tmp_path, 29, ["-p", "model_K:=-0.3", "-p", "sign_rudder:=-1.0", "-p", "publish_fins:=false"],
               ("--params-file", str(params)))
    assert run["samples"] > 40 and run["rms"] < 0.05, run  # a 0.1 rad sine held to half its amplitude
    assert run["status"]["rejected_measurements"] == 0


def test_a_bad_sign_is_refused_with_a_message(tmp_path):
    p = subprocess.run([sys.executable, "-m", "auv_bringup.example_driver", "--ros-args", "-p", "sign_yaw:=2.0"],
                       env=ros_env(29), capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "every sign_* ±1" in p.stdout + p.stderr
