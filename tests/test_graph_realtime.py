"""Realtime at 100 Hz over DDS tracks about as well as the offline loop (RMSE within 30 %).

Realtime has a transport delay the offline loop has not: a command computed from the
measurement at t_k reaches the plant ~2 ms later and acts from the next 10 ms tick, so
the loop sees 10 ms more delay. On this run (the open-loop unstable yaw, a 5 s settling
time, so the start transient weighs) that costs 19–25 % of the offline RMSE, measured
on an idle machine; a graph that lost or repeated steps would cost far more.
"""

from __future__ import annotations

import json
import subprocess

import pytest
from graph_util import VENV, ros_env, scenario

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
DOMAIN = 20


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
