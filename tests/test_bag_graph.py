"""A lockstep graph run recorded with ``auv launch --record`` holds every message.

The metrics rebuilt from the bag (:func:`auv_experiments.bag_series.metrics_from_bag`) equal
the plant's metrics.json and the offline loop's, and the bag opens and decodes with the
independent ``rosbags`` library. Each case runs on its own ROS_DOMAIN_ID (61–64).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest
from graph_util import VENV, params_file, ros_env, scenario

from auv_experiments.bag_series import metrics_from_bag, series_from_bag
from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.lockstep, pytest.mark.timeout(150)]
METRICS = ("rmse", "iae", "max_abs_error", "control_effort", "fin_rate_rms", "saturation_fraction")
CASES = {
    "yaw-pid-tuned": (61, {}),
    "pitch-lqi": (62, {"channel": "pitch", "reference": {"kind": "sine", "amplitude": 0.1745, "period": 20.0},
                       "controller": {"kind": "lqi"}}),
    "depth-pid-table3": (63, {"channel": "depth", "reference": {"kind": "sine", "amplitude": 2.0,
                                                                "period": 60.0},
                              "controller": {"kind": "pid-table3"}}),
    "rudder-none": (64, {"channel": "rudder", "reference": {"kind": "sine", "amplitude": 0.1745, "period": 20.0},
                         "controller": {"kind": "none"}}),
}
STEP_TOPICS = ("/auv/state/attitude", "/auv/state/depth", "/auv/state/fins", "/auv/cmd/fins",
               "/auv/controller/status", "/auv/sim/true_state", "/auv/clock")
"""Per-step topics that must be complete (the plant's /clock writer is reliable, so the clock too;
the launcher remaps a lockstep graph's /clock to <namespace>/clock)."""


def launch_recorded(tmp: Path, domain: int, scn_path: Path) -> Path:
    """``auv launch --record``; the run directory (metrics.json, bag/). Kills its process group at the end."""
    out = tmp / "run"
    cmd = [str(VENV / "bin" / "auv"), "launch", str(scn_path), "--mode", "lockstep", "--out", str(out),
           "--record", str(out / "bag"), "--domain-id", str(domain), "--params-file", str(params_file(tmp))]
    proc = subprocess.Popen(cmd, env=ros_env(domain), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        log, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 0, log
    assert "plant_sim finished the scenario" in log, log
    return out


@pytest.fixture(scope="module", params=list(CASES))
def recorded(request, tmp_path_factory):
    domain, doc = CASES[request.param]
    tmp = tmp_path_factory.mktemp(request.param)
    scn_path = scenario(tmp, request.param, **doc)
    return load_scenario(scn_path), launch_recorded(tmp, domain, scn_path)


def test_bag_metrics_equal_run_and_offline(recorded):
    scn, out = recorded
    from_bag = metrics_from_bag(out / "bag", scn)
    plant = json.loads((out / "metrics.json").read_text())
    offline = run(scn).metrics
    for key in METRICS:
        assert from_bag[key] == pytest.approx(plant[key], rel=1e-9, abs=1e-12), key
        assert from_bag[key] == pytest.approx(offline[key], rel=1e-9, abs=1e-12), key
    assert from_bag["stable"] == plant["stable"] == offline["stable"]
    assert series_from_bag(out / "bag", scn.channel)["t"].size == scn.steps


def test_bag_complete_and_decodes_with_rosbags(recorded):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    scn, out = recorded
    counts: dict[str, int] = {}
    with AnyReader([out / "bag"], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
        assert sum(counts.values()) == reader.message_count
    for topic in STEP_TOPICS:
        assert counts.get(topic, 0) >= scn.steps, (topic, counts)
    assert counts[f"/auv/reference/{scn.channel}"] == scn.steps + scn.preview_steps + 1


def test_a_vehicle_mission_bag_gives_each_channels_metrics_and_a_report(tmp_path):
    """Vehicle mode: the report rebuilds both channels from the bag (the shaped references from
    controller/status), equal to the plant's per-channel metrics and the offline run's."""
    from auv_experiments.recorded_runs import load_run
    from auv_experiments.report import write_report

    doc = {"channel": ["yaw", "depth"],
           "reference": {"yaw": {"kind": "mission", "legs": [[10.0, 0.0], [20.0, 0.5]]},
                         "depth": {"kind": "mission", "legs": [[15.0, 3.0], [15.0, 6.0]]}},
           "controller": {"yaw": {"kind": "pid-tuned-ff"}, "depth": {"kind": "lqi"}},
           "initial": {"psi": 0.1, "z": 1.0}}
    scn_path = scenario(tmp_path, "vehicle", **doc)
    out = launch_recorded(tmp_path, 65, scn_path)
    plant = json.loads((out / "metrics.json").read_text())
    offline = run(load_scenario(scn_path)).metrics
    runs = load_run(out)
    assert [r["channel"] for r in runs] == ["yaw", "depth"]
    for r in runs:
        ch = r["channel"]
        assert r["series"]["t"].size == load_scenario(scn_path).steps
        assert r["series"]["ref_cmd"][0] == (0.0 if ch == "yaw" else 3.0) and r["series"]["ref"][0] != r[
            "series"]["ref_cmd"][0]
        for key in METRICS:
            assert r["metrics"][key] == pytest.approx(plant["channels"][ch][key], rel=1e-9, abs=1e-12), (ch, key)
            assert r["metrics"][key] == pytest.approx(offline["channels"][ch][key], rel=1e-9, abs=1e-12), (ch, key)
    track = runs[0]["vehicle"]["series"]
    assert track["t"].size == load_scenario(scn_path).steps and track["north"][-1] > 20.0  # 30 s at 2 m/s
    files = write_report(tmp_path / "report", runs)
    text = files["markdown"].read_text()
    figs = sorted(p.name for p in (tmp_path / "report" / "figures").glob("*.png"))
    assert "yaw" in text and "depth" in text and figs == ["depth-mission.png", "mission-vehicle.png", "yaw-mission.png"]
