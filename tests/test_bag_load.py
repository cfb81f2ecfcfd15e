"""The recorder on a loaded machine, over DDS: a lockstep graph recorded beside two CPU hogs
with the recorder stalled (SIGSTOP) loses nothing and the report's row is the plant's own
metrics.json; a publisher whose keep-last history a stall overruns loses samples, and the
recorder counts every one; ``auv play`` stops at a corrupt chunk with one line.

Each test runs on its own ROS_DOMAIN_ID (66–68); the serial DDS stage (marker ``ros``, not
``lockstep``), since the hogs would stretch other tests' deadlines.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from graph_util import params_file, ros_env, scenario
from test_bag_core import float64_cdr
from test_bag_damage import assert_one_line_error, corrupt_middle_chunk
from test_bag_support import TOPICS, finish, log_text, processes, stop, wait_for

from auv_bag import losses, metadata
from auv_bag.writer import BagWriter
from auv_bringup.launcher import Graph, GraphOptions, node_specs, supervise
from auv_experiments.recorded_runs import load_run

pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]
METRICS = ("rmse", "iae", "max_abs_error", "control_effort", "fin_rate_rms", "saturation_fraction")
STALL_S = 0.6
"""Longer than the old reference history (120 samples) lasts at a loaded lockstep's pace."""


def hogs(count: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(count)]


def stall_when_running(graph: Graph, log: Path, done: threading.Event) -> None:
    """Stop the recorder for STALL_S once the plant runs, twice, as a starved process is."""
    while "graph ready: running" not in log.read_text() and not done.wait(0.02):
        pass
    for _ in range(2):
        graph.procs["recorder"].send_signal(signal.SIGSTOP)
        done.wait(STALL_S)
        graph.procs["recorder"].send_signal(signal.SIGCONT)
        if done.wait(0.2):
            return


def run_loaded(tmp: Path, domain: int, scn: Path) -> tuple[Path, int]:
    """A recorded lockstep graph beside two hogs, its recorder stalled; the run directory, exit code."""
    out, log = tmp / "run", tmp / "launch.log"
    opts = GraphOptions(scenario=scn, mode="lockstep", out=out, record=out / "bag", params_files=[params_file(tmp)])
    busy, done = hogs(2), threading.Event()
    with open(log, "w") as sink:
        graph = Graph(node_specs(opts), ros_env(domain), out=sink)
        staller = threading.Thread(target=stall_when_running, args=(graph, log, done))
        try:
            graph.start()
            staller.start()
            return out, supervise(graph, lambda: False, 5.0)
        finally:
            done.set()
            staller.join(timeout=5)
            graph.stop(5.0)
            for hog in busy:
                hog.kill()
                hog.wait()


def test_a_loaded_recorded_graph_loses_nothing_and_its_report_row_is_the_plants(tmp_path):
    out, code = run_loaded(tmp_path, 67, scenario(tmp_path, "loaded", duration=25.0))
    log = (tmp_path / "launch.log").read_text()
    assert code == 0, log
    meta = metadata.read(out / "bag")
    counted = losses.recorded_losses(meta)
    gaps = losses.bag_sequence_gaps(out / "bag")
    step_topics = {t.name for t in meta.topics if t.name.startswith("/auv/")}  # /auv/clock among them
    assert step_topics <= set(counted), counted
    assert all(counted[t] == gaps[t].lost == 0 for t in step_topics), (counted, log)
    assert "no message lost" in log
    plant = json.loads((out / "metrics.json").read_text())
    (row,) = load_run(out)
    assert row["metrics"]["record"] == "complete", row["metrics"]
    assert row["metrics"]["stable"] == plant["stable"] and row["metrics"]["diverged"] == plant["diverged"]
    for key in METRICS:
        assert row["metrics"][key] == pytest.approx(plant[key], rel=1e-9, abs=1e-12), key


@pytest.mark.solo  # a 1 s stall against a 500 rounds/s publisher: beside two other graphs it lost none
def test_the_recorder_counts_every_sample_a_stall_lost(tmp_path):
    """The test publisher keeps 50 samples; a 1 s stall of the recorder at 500 rounds/s overruns
    that, and what the writer overwrote never arrives: counted per topic, logged, in metadata.yaml."""
    bag, count = tmp_path / "stalled", 1500
    with processes(68, tmp_path) as procs:
        recorder = procs.recorder(bag, "--topics", *TOPICS)
        publisher = procs.publisher("--rate", "500", "--count", str(count))
        wait_for(lambda: "subscribed" in log_text(publisher), 30, "the publisher's subscribers")
        time.sleep(0.3)
        recorder.send_signal(signal.SIGSTOP)
        time.sleep(1.0)
        recorder.send_signal(signal.SIGCONT)
        assert finish(publisher, 60) == 0, log_text(publisher)
        assert stop(recorder) == 0, log_text(recorder)
        log = log_text(recorder)
    meta = metadata.read(bag)
    counted = losses.recorded_losses(meta)
    gaps = losses.bag_sequence_gaps(bag)
    recorded = {t.name: t.message_count for t in meta.topics}
    for topic in TOPICS:
        assert counted[topic] == gaps[topic].lost == count - recorded[topic] > 0, (topic, counted, recorded)
        assert f"{topic}: {counted[topic]} lost" in log, log


def test_play_stops_at_a_corrupt_chunk_with_one_line(tmp_path):
    writer = BagWriter(tmp_path / "c", chunk_size=2048)
    topic = writer.add_topic("/bag_test/value", "std_msgs/msg/Float64")
    for i in range(600):
        writer.write(topic, 10**9 + i * 10**6, float64_cdr(i))
    writer.close()
    corrupt_middle_chunk(tmp_path / "c" / "c_0.mcap")
    proc = subprocess.run([sys.executable, "-m", "auv_bringup.cli", "play", str(tmp_path / "c")],
                          env=ros_env(66), capture_output=True, text=True, timeout=60)
    errors = [line for line in proc.stderr.splitlines() if line.startswith("player:")]
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert_one_line_error(subprocess.CompletedProcess(proc.args, 1, "", "\n".join(errors)), "c_0.mcap",
                          "unreadable", "auv bag reindex")
