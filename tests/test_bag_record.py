"""A bag that lacks samples is an incomplete record, never a diverged run (offline).

The bags are written with the project's writer from an offline run's series, as the graph's
nodes publish them, then samples are left out: the report must say
``incomplete record (N samples missing)`` and compute no metrics from the rest, while a
complete bag gives the offline metrics and one that ends early, closed by a recorder that
lost nothing, is the diverged run it is.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from test_report_figures import assert_drawn

from auv_bag import losses
from auv_bag.writer import BagWriter
from auv_experiments import report, summary, tables
from auv_experiments.bag_series import metrics_from_bag, read_run
from auv_experiments.closed_loop import run
from auv_experiments.recorded_runs import load_run
from auv_experiments.suite import scenario_for
from auv_graph.contract import FRAME_BODY, FRAME_NED, TRUE_STATE_NAMES, step_ns
from auv_graph.ros_io import point, to_time, vector3

pytestmark = pytest.mark.timeout(120)
METRICS = ("rmse", "iae", "max_abs_error", "control_effort", "fin_rate_rms", "saturation_fraction")
TOPICS = {"ref": "/auv/reference/yaw", "attitude": "/auv/state/attitude", "fins": "/auv/state/fins",
          "depth": "/auv/state/depth", "cmd": "/auv/cmd/fins", "true": "/auv/sim/true_state"}
TYPES = {"ref": "geometry_msgs/msg/PointStamped", "attitude": "geometry_msgs/msg/Vector3Stamped",
         "fins": "geometry_msgs/msg/Vector3Stamped", "depth": "geometry_msgs/msg/PointStamped",
         "cmd": "geometry_msgs/msg/Vector3Stamped", "true": "sensor_msgs/msg/JointState"}


@pytest.fixture(scope="module")
def offline():
    scn = scenario_for("yaw", "sine", {"kind": "pid-tuned"}, 1, duration=20.0)
    return scn, run(scn)


def step_messages(s: dict, k: int, ns: int) -> dict[str, object]:
    """Step k's messages as the plant, the controller and the reference publish them."""
    truth = [0.0] * len(TRUE_STATE_NAMES)
    truth[TRUE_STATE_NAMES.index("psi")] = float(s["y_true"][k])
    truth[TRUE_STATE_NAMES.index("rudder")] = float(s["fin"][k])
    true_state = JointState(name=list(TRUE_STATE_NAMES), position=truth)
    true_state.header.stamp = to_time(ns)
    return {"ref": point(ns, FRAME_NED, s["ref"][k]), "attitude": vector3(ns, FRAME_NED, 0.0, 0.0, s["y"][k]),
            "fins": vector3(ns, FRAME_BODY, s["fin"][k], 0.0), "depth": point(ns, FRAME_NED, 0.0, 0.0, 0.0),
            "cmd": vector3(ns, FRAME_BODY, s["u"][k], 0.0), "true": true_state}


def write_run(tmp: Path, offline, drop: dict[str, set[int]] | None = None, steps: int | None = None,
              counted: bool = True) -> Path:
    """A run directory (scenario.yaml, bag/) of the offline run's first ``steps`` steps, without the
    samples of ``drop`` (part -> steps); ``counted``: the bag carries a recorder's loss counts."""
    scn, res = offline
    out = tmp / "run"
    out.mkdir(parents=True)
    (out / "scenario.yaml").write_text(yaml.safe_dump(scn.to_dict(), sort_keys=False))
    writer = BagWriter(out / "bag")
    ids = {part: writer.add_topic(TOPICS[part], TYPES[part]) for part in TOPICS}
    dt = step_ns(scn.control_dt)
    for k in range(scn.steps if steps is None else steps):
        for part, msg in step_messages(res.series, k, k * dt).items():
            if k not in (drop or {}).get(part, ()):
                writer.write(ids[part], 10**9 + k * dt, serialize_message(msg))
    if counted:
        writer.custom_data.update(losses.custom_data({t: losses.SequenceGaps() for t in TOPICS.values()}))
    writer.close()
    return out


def test_a_complete_bag_gives_the_offline_metrics(tmp_path, offline):
    scn, res = offline
    out = write_run(tmp_path, offline)
    series, record = read_run(out / "bag", scn)
    assert series["t"].size == scn.steps and not record.incomplete and not record.stopped_early
    metrics = metrics_from_bag(out / "bag", scn)
    assert metrics["record"] == "complete" and metrics["diverged"] is False
    for key in METRICS:
        assert metrics[key] == pytest.approx(res.metrics[key], rel=1e-9, abs=1e-12), key


def test_a_bag_without_some_samples_is_an_incomplete_record_not_a_diverged_run(tmp_path, offline):
    scn, res = offline
    out = write_run(tmp_path, offline, drop={"ref": {5, 50, 51}, "cmd": {7}, "true": {7, 300}})
    _series, record = read_run(out / "bag", scn)
    assert record.missing == {"ref": 3, "u": 1, "fin": 2, "truth": 2}
    assert record.incomplete == "incomplete record (8 samples missing)"
    (loaded,) = load_run(out)
    m = loaded["metrics"]
    assert m["record"] == "incomplete record (8 samples missing)" and m["missing_samples"] == 8
    assert m["diverged"] is False and m["stable"] is None and m["rmse"] is None
    files = report.write_report(tmp_path / "report", [loaded])
    row = json.loads(files["metrics"].read_text())[0]
    assert row["record"] == m["record"] and row["diverged"] is False
    text = files["markdown"].read_text()
    table = [line for line in text.splitlines() if line.startswith("| graph")]
    assert table and all("incomplete record (8 samples missing)" in line and "diverged" not in line
                         for line in table), table
    assert "| 0/0 | 0/0 |" in table[0]
    assert_drawn(tmp_path / "report" / "figures" / "yaw-sine.png")


def test_an_early_end_is_diverged_only_when_the_recorder_vouches_for_the_bag(tmp_path, offline):
    m = load_run(write_run(tmp_path / "a", offline, steps=300))[0]["metrics"]
    assert m["record"] == "complete" and m["diverged"] is True and m["rmse"] == float("inf")
    m = load_run(write_run(tmp_path / "b", offline, steps=300, counted=False))[0]["metrics"]
    assert m["record"] == "incomplete record (the recording ends at step 300 of 400)"
    assert m["diverged"] is False and m["stable"] is None


def test_the_table_counts_complete_runs_and_names_the_incomplete_ones():
    rows = [{"source": "graph", "channel": "yaw", "reference": "sine", "controller": "rnf", "seed": s,
             "record": "complete", "stable": True, "tracking": True, "rmse": 0.01 * s, "rmse_measured": 0.02,
             "fin_rate_rms": 0.1, "saturation_fraction": 0.0, "scored_output": "true"} for s in (1, 2)]
    rows.append({**rows[0], "seed": 3, "record": "incomplete record (21 samples missing)", "missing_samples": 21,
                 "stable": None, "tracking": None, "rmse": None, "rmse_measured": None})
    (cell,) = summary.summarise(rows)
    assert (cell["runs"], cell["stable"], cell["record"]) == (2, 2, "incomplete record (21 samples missing)")
    assert cell["rmse_mean"] == pytest.approx(0.015) and cell["rmse_worst"] == pytest.approx(0.02)
    (line,) = tables.table_cells([cell])
    assert line[4:7] == ["incomplete record (21 samples missing)", "2/2", "2/2"]
