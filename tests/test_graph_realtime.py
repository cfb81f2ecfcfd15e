"""Realtime at 100 Hz over DDS tracks about as well as the offline loop (RMSE within 30 %).

Realtime has a transport delay the offline loop has not: a command computed from the
measurement at t_k reaches the plant ~2 ms later and acts from the next 10 ms tick, so
the loop sees 10 ms more delay. On this run (the open-loop unstable yaw, a 5 s settling
time, so the start transient weighs) that costs 19–25 % of the offline RMSE, measured
on an idle machine; a graph that lost or repeated steps would cost far more.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

import pytest
from graph_util import VENV, Procs, ros_env, scenario, start_realtime_graph

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
DOMAIN = 20
BEHIND_DOMAIN = 102


def test_realtime_tracks_like_offline(tmp_path):
    scn_path = scenario(tmp_path, "realtime", duration=30.0)
    out = tmp_path / "out"
    cmd = [str(VENV / "bin" / "auv"), "launch", str(scn_path), "--mode", "realtime", "--out", str(out),
           "--domain-id", str(DOMAIN)]
    proc = subprocess.run(cmd, env=ros_env(DOMAIN), capture_output=True, text=True, timeout=100)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    offline = run(load_scenario(scn_path)).metrics
    graph = json.loads((out / "metrics.json").read_text())
    timing = json.loads((out / "graph.json").read_text())
    assert graph["stable"] and timing["steps"] == 600, (graph, timing, proc.stdout)
    assert abs(graph["rmse"] - offline["rmse"]) <= 0.3 * offline["rmse"], (graph["rmse"], offline["rmse"])
    assert timing["latency_samples"] >= 590


def test_a_plant_that_falls_behind_wall_time_ends_the_run_itself(tmp_path):
    """A plant a loaded machine slows (12,000 steps in 606 s were seen) ends a realtime run by its
    steps: the controller follows it, never leaves on wall time. Five 0.35 s stops of the plant
    (each under the controller's 0.5 s measurement timeout) put it 1.75 s behind; the old controller
    left 1 s after the duration: the plant flew its last steps with the fins neutral (a neutral
    hold), and in a 600 s run it then aborted (exit 1) with the run's end unanswered."""
    scn = scenario(tmp_path, "behind", duration=10.0)
    out = tmp_path / "out"
    with Procs(tmp_path, ros_env(BEHIND_DOMAIN)) as procs:
        plant = start_realtime_graph(procs, scn, out)
        procs.wait_for_line("plant", "graph ready", 60)
        for _ in range(5):
            time.sleep(1.0)
            plant.send_signal(signal.SIGSTOP)
            time.sleep(0.35)
            plant.send_signal(signal.SIGCONT)
        assert plant.wait(timeout=60) == 0, procs.log("plant") + procs.log("controller")
        assert procs.procs["controller"].wait(timeout=30) == 0, procs.log("controller")
        timing = json.loads((out / "graph.json").read_text())
        assert timing["steps"] == 200 and timing["wall_s"] > 11.0, timing
        assert timing["neutral_holds"] == 0 and timing["missed_commands"] == 0, (timing, procs.log("plant"))
        assert "the plant ended the run" in procs.log("controller"), procs.log("controller")
