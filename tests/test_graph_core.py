"""The node graph's pure cores: time grid, reference batches, guards, lockstep stepping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.scenario import ScenarioError, graph_scenario, scenario_from_dict
from auv_graph.contract import NEUTRAL, grid_index, measurement_parts, publish_order, step_ns
from auv_graph.reference_buffer import ReferenceBuffer
from auv_plant_sim.plant_loop import LockstepPlant, RealtimePlant, make_vehicle
from auv_reference.schedule import ReferenceSchedule, make_reference, reference_window
from auv_rnf_controller.control_loop import ControlLoop, MeasurementAssembler, make_scenario_controller

DOC = {"name": "core", "channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.3, "period": 60.0},
       "controller": {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0}}},
       "duration": 5.0, "seed": 2}


def test_grid_index_rounds_integer_stamps():
    dt = step_ns(0.05)
    assert dt == 50_000_000
    assert [grid_index(k * dt + off, dt) for k, off in ((0, 0), (7, 1), (7, -1), (12345, 24_999_999))] == \
        [0, 7, 7, 12345]


def test_reference_schedule_publishes_in_batches_and_always_ahead():
    sched = ReferenceSchedule(np.arange(100.0), ahead=20, keep=11)
    out = {k: v for now in range(100) for k, v in sched.due(now)}
    assert sorted(out) == list(range(100)) and all(out[k] == k for k in out)
    sched = ReferenceSchedule(np.arange(100.0), ahead=20, keep=11)
    published, wakeups = -1, 0
    for now in range(70):
        batch = sched.due(now)
        wakeups += bool(batch)
        published = max([published] + [k for k, _ in batch])
        assert published >= now + 11
    assert wakeups <= 8


def test_reference_buffer_strict_and_hold():
    buf = ReferenceBuffer()
    assert not buf.add(3, math.nan)
    for k in (2, 3, 5):
        buf.add(k, float(k))
    assert buf.window(2, 3) is None and buf.window(2, 1) == [2.0, 3.0]
    assert buf.window_hold(1, 6) == [2.0, 2.0, 3.0, 3.0, 5.0, 5.0, 5.0]


def test_assembler_pairs_parts_by_stamp_only():
    asm = MeasurementAssembler(("a", "b"))
    assert asm.add(10, "a", (1.0,)) is None and asm.add(20, "b", (2.0,)) is None
    assert asm.add(10, "b", (3.0,)) == {"a": (1.0,), "b": (3.0,)}
    assert asm.add(10, "a", (9.0,)) is None  # a stamp answered once


def _loop(strict: bool) -> ControlLoop:
    scn = scenario_from_dict(DOC)
    return ControlLoop(make_scenario_controller(scn), "yaw", 0.05, step_ns(0.05), scn.preview_steps,
                       strict=strict, parts=scn.measurement_parts(), timeout=0.5)


def _set(loop: ControlLoop, k: int, yaw: float, now: float) -> list:
    ns = k * step_ns(0.05)
    out = loop.add_part(ns, "attitude", (0.0, 0.0, yaw), now)
    out += loop.add_part(ns, "depth", (0.0, 0.0, 1.0), now)
    return out + loop.add_part(ns, "fins", (0.0, 0.0, 0.0), now)


def test_control_loop_waits_for_the_window_in_lockstep_and_rejects_non_finite():
    loop = _loop(strict=True)
    assert _set(loop, 0, 0.0, 0.0) == []  # no reference yet: waits
    answers = [a for k in range(12) for a in loop.add_reference(k, 0.1)]
    assert len(answers) == 1 and answers[0].stamp_ns == 0 and math.isfinite(answers[0].fins[0])
    bad = _set(loop, 1, math.nan, 0.05)
    assert bad[0].fins == answers[0].fins and loop.counts["rejected_measurements"] == 1
    assert loop.add_reference(30, math.inf) == [] and loop.counts["rejected_references"] == 1


def test_a_resent_set_gets_the_same_answer_without_stepping_the_controller():
    loop = _loop(strict=True)
    for k in range(20):
        loop.add_reference(k, 0.1)
    first = _set(loop, 0, 0.01, 0.0)
    again = _set(loop, 0, 0.01, 0.3)
    assert len(again) == 1 and again[0] is first[0] and loop.counts["repeated"] == 1
    assert loop.counts["answered"] == 1


PART_VALUES = {"attitude": (0.0, 0.01, 0.02), "depth": (0.0, 0.0, 1.0), "fins": (0.01, -0.01, 0.0)}


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_the_answer_comes_once_the_parts_the_channel_reads_are_in(channel: str):
    scn = scenario_from_dict({**DOC, "channel": channel, "controller": {"kind": "pid-tuned"}})
    loop = ControlLoop(make_scenario_controller(scn), channel, 0.05, step_ns(0.05), scn.preview_steps,
                       strict=True, parts=scn.measurement_parts(), timeout=0.5)
    for k in range(20):
        loop.add_reference(k, 0.1)
    needed = scn.measurement_parts()
    order = publish_order(needed)
    assert order[:len(needed)] == needed and sorted(order) == ["attitude", "depth", "fins"]
    answered_after = []
    for part in order:
        values = PART_VALUES[part] if part in needed else (math.nan,) * 3
        if loop.add_part(0, part, values, 0.0):
            answered_after.append(part)
    # One answer, on the channel's last part; NaN on the parts it never reads changes nothing.
    assert answered_after == [needed[-1]] and loop.counts["rejected_measurements"] == 0
    assert math.isfinite(loop.last_cmd[0]) and math.isfinite(loop.last_cmd[1])
    bad = {needed[-1]: (math.nan,) * 3}
    for part in needed:
        loop.add_part(step_ns(0.05), part, bad.get(part, PART_VALUES[part]), 0.05)
    assert loop.counts["rejected_measurements"] == 1


def test_a_kind_adds_the_parts_it_reads_and_they_go_out_first():
    def parts(channel: str, kind: str, **settings) -> tuple[str, ...]:
        return scenario_from_dict({**DOC, "channel": channel, "controller": {"kind": kind, **settings}}
                                  ).measurement_parts()

    assert parts("yaw", "rnf") == ("attitude", "fins")  # the fin-rate guard
    assert publish_order(parts("yaw", "rnf")) == ("attitude", "fins", "depth")
    assert parts("rudder", "rnf") == ("fins",)
    assert parts("pitch", "lqi") == ("attitude", "fins")  # its Kalman filter reads the measured fin
    assert publish_order(parts("pitch", "lqi")) == ("attitude", "fins", "depth")
    assert parts("pitch", "lqi", state="true") == ("attitude", "true_state")  # a kind's parts may follow its section
    assert publish_order(parts("pitch", "lqi", state="true")) == ("attitude", "depth", "fins")
    assert measurement_parts("pitch", ("fins", "attitude")) == ("attitude", "fins")


def test_lockstep_plant_resends_an_unanswered_set():
    scn = scenario_from_dict(DOC)
    plant = LockstepPlant(scn, make_vehicle(scn), step_ns(0.05), command_timeout=2.0)
    sent = plant.next_sample(0.0)
    assert plant.resend_due(0.1) is None and plant.resend_due(0.3) is sent
    assert plant.resend_due(0.4) is None and plant.counts["resent"] == 1


def test_control_loop_holds_neutral_after_silence_and_recovers():
    loop = _loop(strict=False)
    for k in range(20):
        loop.add_reference(k, 0.2)
    assert _set(loop, 0, 0.0, 0.0)[0].fins != NEUTRAL
    held = loop.poll(1.0)
    assert held[-1].fins == NEUTRAL and held[-1].status["mode"] == "measurement-timeout"
    assert "holding fins neutral" in loop.take_events()[0]
    assert _set(loop, 30, 0.0, 1.1)[0].status["mode"] == "running"
    assert "control resumed" in loop.take_events()[0]


def test_lockstep_plant_core_with_the_controller_core_is_the_offline_loop():
    scn = scenario_from_dict(DOC)
    plant = LockstepPlant(scn, make_vehicle(scn), step_ns(0.05), command_timeout=1.0)
    loop = _loop(strict=True)
    offline = run(scn)
    refs = reference_window(make_reference(scn), 0, scn.steps + scn.preview_steps, scn.control_dt)
    for k, r in enumerate(refs):
        loop.add_reference(k, float(r))
        plant.log.refs.add(k, float(r))
    while not plant.done:
        s = plant.next_sample(0.0)
        m = s.meas
        answers = loop.add_part(s.stamp_ns, "attitude", (m["roll"], m["pitch"], m["yaw"]), 0.0)
        answers += loop.add_part(s.stamp_ns, "depth", (m["north"], m["east"], m["depth"]), 0.0)
        answers += loop.add_part(s.stamp_ns, "fins", (m["rudder"], m["stern"], 0.0), 0.0)
        assert plant.command(answers[0].stamp_ns, answers[0].fins)
    res = plant.log.result(plant.vehicle)
    np.testing.assert_array_equal(res.series["y"], offline.series["y"])
    assert res.metrics == offline.metrics


def test_lockstep_plant_core_goes_neutral_on_timeout_not_hold_last():
    scn = scenario_from_dict(DOC)
    plant = LockstepPlant(scn, make_vehicle(scn), step_ns(0.05), command_timeout=0.1)
    plant.next_sample(0.0)
    assert plant.command(0, (0.02, 0.0))
    plant.next_sample(1.0)
    assert not plant.command(5 * step_ns(0.05), (0.5, 0.0)) and plant.counts["stale_commands"] == 1
    assert not plant.check_timeout(1.05) and plant.check_timeout(1.2)
    assert plant.counts["missed_commands"] == 1
    assert plant.log.result(plant.vehicle).series["u"].tolist() == [0.02, 0.0]
    assert "fins neutral" in plant.take_events()[0]


def test_realtime_plant_core_goes_neutral_without_commands():
    scn = scenario_from_dict(DOC)
    plant = RealtimePlant(scn, make_vehicle(scn), step_ns(0.05), command_timeout=0.2)
    plant.tick(0, 0.0)
    plant.command((0.1, 0.0), 0.0)
    assert plant.in_force(0.1) == (0.1, 0.0) and plant.in_force(0.5) == NEUTRAL
    assert plant.counts["neutral_holds"] == 1 and "fins neutral" in plant.take_events()[0]


def test_graph_scenario_overrides_and_blames():
    with pytest.raises(ScenarioError, match="whole multiple"):
        graph_scenario("rudder-sine-pid-table3", plant_rate=30.0)
    scn = graph_scenario("rudder-sine-pid-table3", seed=9, duration=12.0, plant_rate=200.0)
    assert (scn.seed, scn.duration, scn.plant_dt, scn.substeps) == (9, 12.0, 0.005, 10)


def test_realtime_reference_holds_r0_until_the_loop_runs_then_starts_after_the_held_steps():
    sched = ReferenceSchedule(np.arange(1.0, 101.0), ahead=20, keep=11)
    first = sched.hold(1000)
    assert first == [(j, 1.0) for j in range(1000, 1021)]
    assert sched.hold(1001) == [(1021, 1.0)] and sched.hold(1001) == []  # each step once
    assert sched.start() == 1022
    due = sched.due(1022)
    assert due[0] == (1022, 1.0) and due[1] == (1023, 2.0)  # r(0) again at t = 0: no jump
    assert ReferenceSchedule(np.arange(3.0), ahead=1, keep=1).start() == 0
