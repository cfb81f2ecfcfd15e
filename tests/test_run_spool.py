"""The plant's run log goes to disk as the run goes (issue 15: memory bounded over long runs):
rows spooled once their reference and status are in, the memory it keeps bounded by the lag,
the series equal to the offline run's bit for bit, and late statuses counted."""

from __future__ import annotations

import json

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.scenario import scenario_from_dict
from auv_graph.contract import step_ns
from auv_graph.reference_buffer import ReferenceBuffer
from auv_graph.run_record import SERIES
from auv_plant_sim.plant_loop import LAG_STEPS, LockstepPlant, make_vehicle
from auv_reference.schedule import make_reference, reference_window
from auv_rnf_controller.control_loop import make_loop

DOC = {"name": "spool", "channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.3, "period": 60.0},
       "controller": {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0}}},
       "duration": 3.2 * LAG_STEPS * 0.05, "seed": 4}


def _drive(plant: LockstepPlant, scn, checks) -> None:
    """The plant and controller cores in lockstep, the reference fed as the graph feeds it (ahead)."""
    loop = make_loop(scn, strict=True, timeout=1.0)
    refs = reference_window(make_reference(scn), 0, scn.steps + scn.preview_steps, scn.control_dt)
    lead = scn.preview_steps + 10
    for k in range(lead + 1):
        loop.add_reference(k, float(refs[k]))
        plant.log.add_reference(scn.channel, k, float(refs[k]))
    while not plant.done:
        s = plant.next_sample(0.0)
        answers = [a for part in loop.parts for a in loop.add_part(s.stamp_ns, part, s.part(part), 0.0)]
        assert plant.command(answers[0].stamp_ns, answers[0].fins)
        plant.log.add_status(plant.k - 1, answers[0].status)
        j = plant.k + lead
        if j < refs.size:
            loop.add_reference(j, float(refs[j]))
            plant.log.add_reference(scn.channel, j, float(refs[j]))
        checks(plant)


def test_a_long_run_is_on_disk_as_it_goes_and_keeps_a_bounded_log(tmp_path):
    scn = scenario_from_dict(DOC)
    spool = tmp_path / "series.spool"
    plant = LockstepPlant(scn, make_vehicle(scn), step_ns(scn.control_dt), command_timeout=1.0, spool=spool)
    cols = json.loads((tmp_path / "series.spool.json").read_text())["columns"]
    assert cols == list(SERIES)
    seen = {"max_waiting": 0, "max_refs": 0, "max_status": 0, "on_disk": 0}

    def checks(p: LockstepPlant) -> None:
        log = p.log
        seen["max_waiting"] = max(seen["max_waiting"], len(log.waiting))
        seen["max_refs"] = max(seen["max_refs"], len(log.refs.values))
        seen["max_status"] = max(seen["max_status"], len(log.status))
        if p.k == 3 * LAG_STEPS:
            log.spool.file.flush()
            seen["on_disk"] = spool.stat().st_size // (8 * len(cols))
            seen["rows"] = np.fromfile(spool).reshape(-1, len(cols))

    _drive(plant, scn, checks)
    assert seen["on_disk"] == 2 * LAG_STEPS  # everything older than the lag was out on disk
    assert seen["max_waiting"] == LAG_STEPS
    assert seen["max_refs"] <= 2 * LAG_STEPS + scn.preview_steps + 12
    assert seen["max_status"] <= 2 * LAG_STEPS + 1
    res = plant.log.result(plant.vehicle)
    offline = run(scn)
    for key in SERIES:
        np.testing.assert_array_equal(res.series[key], offline.series[key], err_msg=key)
    np.testing.assert_array_equal(seen["rows"][:, cols.index("y")], offline.series["y"][:2 * LAG_STEPS])
    assert res.metrics == offline.metrics
    assert not spool.exists() and not (tmp_path / "series.spool.json").exists()  # the run's files replace it
    assert plant.log.late_status == 0


def test_a_status_later_than_the_lag_is_counted_not_silently_lost():
    scn = scenario_from_dict(DOC | {"duration": (LAG_STEPS + 50) * 0.05})
    plant = LockstepPlant(scn, make_vehicle(scn), step_ns(scn.control_dt), command_timeout=1.0)
    _drive(plant, scn, lambda p: None)
    plant.log.add_status(0, {"nn_pred_err": 1.0})
    plant.log.add_status(scn.steps - 1, {"nn_pred_err": 1.0})
    assert plant.log.late_status == 1


def test_dropping_old_reference_samples_keeps_the_newest_for_a_held_window():
    buf = ReferenceBuffer()
    for k, v in ((0, 1.0), (3, 2.0), (8, 3.0), (9, 4.0)):
        buf.add(k, v)
    buf.drop_before(8)
    assert sorted(buf.values) == [3, 8, 9]
    assert buf.window_hold(7, 2) == [2.0, 3.0, 4.0]


def test_a_full_disk_keeps_every_row_in_memory_and_says_so(tmp_path):
    """/dev/full answers every write with ENOSPC: the rows from then on stay in memory, and the
    spool reads back every row, in order."""
    from auv_plant_sim.plant_loop import RowSpool

    spool = RowSpool(("a", "b"), tmp_path / "series.spool")
    rows = [np.array([float(i), -float(i)]) for i in range(5)]
    for r in rows[:3]:
        spool.append(r)
    spool.file.close()
    spool.file = open("/dev/full", "wb", buffering=0)  # noqa: SIM115 - the spool closes it
    for r in rows[3:]:
        spool.append(r)
    assert "No space left on device" in spool.error and "from step 3" in spool.error
    got = spool.read()
    assert got["a"].tolist() == [0.0, 1.0, 2.0, 3.0, 4.0] and got["b"].tolist() == [-0.0, -1.0, -2.0, -3.0, -4.0]


@pytest.mark.ros
def test_a_plant_that_cannot_write_its_run_log_says_so_in_one_line():
    import subprocess
    import sys
    from pathlib import Path

    from graph_util import ros_env

    exe = Path(sys.executable).parent / "plant_sim"
    proc = subprocess.run([str(exe), "--ros-args", "-p", "scenario:=yaw-random-pid-tuned", "-p",
                           "output_dir:=/proc/no-such-dir/run"], env=ros_env(97), capture_output=True, text=True,
                          timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out
    assert "cannot start: parameter 'output_dir' ('/proc/no-such-dir/run'): cannot write the run log there" in out
    assert "Traceback" not in out
