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

pytestmark = [pytest.mark.ros, pytest.mark.solo, pytest.mark.timeout(120)]
DOMAIN = 20
BEHIND_DOMAIN = 98
INTERRUPT_DOMAIN = 99
CATCH_UP_DOMAIN = 100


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
    steps: the controller and the reference follow it, never leave on wall time. A plant makes up
    hold-ups up to ``max_catch_up`` (the next test); with 0 (one step per tick) fifteen 0.35 s
    stops of the plant (each under the controller's 0.5 s measurement timeout) put it 5.25 s behind,
    more than the reference's slack at the end: its 2 s end grace, its 10 steps of preview and the
    ~1 s its samples start after the first command. The old controller left 1 s after the duration: the plant
    flew its last steps with the fins neutral (a neutral hold), and in a 600 s run it then aborted
    (exit 1) with the run's end unanswered. The old reference left on time: under ``ros2 launch``
    the plant, 3 minutes behind, was torn down 30 s later and wrote nothing."""
    scn = scenario(tmp_path, "behind", duration=20.0)
    out = tmp_path / "out"
    with Procs(tmp_path, ros_env(BEHIND_DOMAIN)) as procs:
        plant = start_realtime_graph(procs, scn, out, max_catch_up=0.0)
        _hold_up(procs, plant, 15, 0.35)
        assert plant.wait(timeout=60) == 0, procs.log("plant") + procs.log("controller")
        assert procs.procs["controller"].wait(timeout=30) == 0, procs.log("controller")
        assert procs.procs["reference"].wait(timeout=30) == 0, procs.log("reference")
        timing = json.loads((out / "graph.json").read_text())
        assert timing["steps"] == 400 and timing["wall_s"] > 25.0, timing
        assert "run complete (the plant ended the run" in procs.log("reference"), procs.log("reference")
        assert timing["neutral_holds"] == 0 and timing["missed_commands"] == 0, (timing, procs.log("plant"))
        assert "the plant ended the run" in procs.log("controller"), procs.log("controller")


def _hold_up(procs: Procs, plant: subprocess.Popen, times: int, seconds: float) -> None:
    """Once the graph runs, stop the plant's process ``times`` times for ``seconds``, 1 s apart."""
    procs.wait_for_line("plant", "graph ready", 60)
    for _ in range(times):
        time.sleep(1.0)
        plant.send_signal(signal.SIGSTOP)
        time.sleep(seconds)
        plant.send_signal(signal.SIGCONT)


def test_a_held_up_plant_makes_up_the_steps_it_missed_and_keeps_to_the_wall_clock(tmp_path):
    """The same fifteen 0.35 s stops with the default ``max_catch_up`` (1 s): after each the plant
    integrates the steps that fell due at once, so the vehicle's time keeps to the wall clock
    (where one step per tick lost 5.25 s in 20 s, the test above), sends the newest measurement
    only, and the loop flies on: no neutral hold, the run stable and on time."""
    scn = scenario(tmp_path, "caught-up", duration=20.0)
    out = tmp_path / "out"
    with Procs(tmp_path, ros_env(CATCH_UP_DOMAIN)) as procs:
        plant = start_realtime_graph(procs, scn, out)
        _hold_up(procs, plant, 15, 0.35)
        assert plant.wait(timeout=60) == 0, procs.log("plant") + procs.log("controller")
        assert procs.procs["controller"].wait(timeout=30) == 0, procs.log("controller")
        assert procs.procs["reference"].wait(timeout=30) == 0, procs.log("reference")
    timing = json.loads((out / "graph.json").read_text())
    assert timing["steps"] == 400 and timing["behind_s"] == 0.0, timing
    assert timing["realtime_factor"] >= 0.97 and timing["wall_s"] < 21.0, timing
    assert timing["catch_ups"] >= 15 and timing["unsent_measurements"] >= 15 * 5, timing
    assert timing["neutral_holds"] == 0 and timing["missed_commands"] == 0, (timing, procs.log("plant"))
    assert "integrated" in procs.log("plant") and "at once with the command in force" in procs.log("plant")
    assert json.loads((out / "metrics.json").read_text())["stable"]


def test_a_plant_stopped_mid_run_writes_the_steps_it_flew_marked_aborted(tmp_path):
    """Ctrl-C (SIGINT, what a launcher's teardown sends) 2 s into a 30 s realtime run: the plant
    writes the steps flown so far, graph.json says the run was interrupted and where, and the
    metrics are of those steps only. The old plant wrote nothing but its spool, so a launcher that
    tore a slowed graph down lost the whole run."""
    scn = scenario(tmp_path, "interrupted", duration=30.0)
    out = tmp_path / "out"
    with Procs(tmp_path, ros_env(INTERRUPT_DOMAIN)) as procs:
        plant = start_realtime_graph(procs, scn, out)
        procs.wait_for_line("plant", "graph ready", 60)
        time.sleep(2.0)
        plant.send_signal(signal.SIGINT)
        assert plant.wait(timeout=30) == 0, procs.log("plant")
    timing = json.loads((out / "graph.json").read_text())
    steps = timing["steps"]
    assert 20 <= steps <= 80, timing
    assert timing["aborted"] == f"interrupted by SIGINT at step {steps} of 600", timing
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["samples"] <= steps and metrics["steps"] == steps, metrics
    assert "writing the steps flown so far" in procs.log("plant")
