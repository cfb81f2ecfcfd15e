"""The plant core's rules, step by step and by hand (auv_plant_sim.plant_loop): which commands it
takes, when it resends, times out and goes neutral, what it counts and logs, and its run log's
spool. The closed loop it makes with the controller core is test_graph_core.py's."""

from __future__ import annotations

import errno
import json
import math
import os
import struct

import numpy as np
import pytest

from auv_experiments.scenario import load_scenario, scenario_from_dict
from auv_graph.contract import NEUTRAL, step_ns
from auv_graph.run_record import SERIES
from auv_plant_sim.plant_loop import (
    LAG_STEPS,
    LATE_KEPT,
    LATE_SAID,
    RECENT_STAMPS,
    RESEND_S,
    LockstepPlant,
    RealtimePlant,
    RowSpool,
    Sample,
    _number,
    make_log,
    make_vehicle,
)

DOC = {"name": "plant-core", "channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.3, "period": 60.0},
       "controller": {"kind": "pid-tuned"}, "duration": 0.5, "seed": 2}
DT_NS = step_ns(0.05)
BODY = "base_link_frd"


def _scn():
    return scenario_from_dict(DOC)


def _lockstep(timeout: float = 1.0, **kw) -> LockstepPlant:
    scn = _scn()
    return LockstepPlant(scn, make_vehicle(scn), DT_NS, command_timeout=timeout, **kw)


def _realtime(timeout: float = 0.25, **kw) -> RealtimePlant:
    scn = _scn()
    return RealtimePlant(scn, make_vehicle(scn), DT_NS, command_timeout=timeout, **kw)


def test_the_scenario_is_ten_steps_of_five_plant_steps():
    scn = _scn()
    assert (scn.steps, scn.substeps, scn.control_dt) == (10, 5, 0.05)


def test_a_command_is_taken_only_finite_within_twice_the_limit_in_the_body_frame():
    plant = _lockstep()
    limit = plant.vehicle.params.fins.max_angle
    assert plant.command_problem((2 * limit, -2 * limit), BODY, 0, None) is None
    assert plant.command_problem((0.0, 0.0), BODY, 10**18, None) is None  # lockstep: no clock to judge by
    assert plant.command_problem((2.01 * limit, 0.0), BODY, 0, None).startswith("rudder command")
    assert plant.command_problem((0.0, -2.01 * limit), BODY, 0, None).startswith("stern command")
    assert plant.command_problem((math.nan, 0.0), BODY, 0, None) == "rudder command nan is not finite"
    assert plant.command_problem((0.0, 0.0), "base_link", 0, None) == \
        "frame_id 'base_link', the contract's is 'base_link_frd'"
    assert plant.counts["implausible_commands"] == 4
    assert plant.take_events() == [
        f"rejected a command: {why} (fins: the last valid command, then neutral)" for why in (
            f"rudder command {2.01 * limit:.6g} rad beyond 2 x the fin limit "
            f"({2 * limit:.4g} rad)",
            f"stern command {-2.01 * limit:.6g} rad beyond 2 x the fin limit ({2 * limit:.4g} rad)",
            "rudder command nan is not finite",
            "frame_id 'base_link', the contract's is 'base_link_frd'")]


def test_a_rejection_of_the_same_kind_is_said_once():
    plant = _lockstep()
    for _ in range(3):
        assert plant.command_problem((math.inf, 0.0), BODY, 0, None)
    assert plant.command_problem((0.0, 0.0), "enu", 0, None)
    assert plant.command_problem((math.inf, 0.0), BODY, 0, None)
    assert plant.counts["implausible_commands"] == 5
    assert [e.split(":")[1].split()[0] for e in plant.take_events()] == ["rudder", "frame_id", "rudder"]


def test_a_realtime_command_is_judged_by_its_stamp_against_the_plant_clock():
    plant = _realtime(timeout=0.5)
    now = 10**12
    assert plant.command_problem((0.0, 0.0), BODY, now - 400_000_000, now) is None
    assert plant.command_problem((0.0, 0.0), BODY, now - 600_000_000, now) == "stamp 0.600 s old (more than 0.5 s)"
    assert plant.command_problem((0.0, 0.0), BODY, now + 3600 * 10**9, now) == "stamp 3600.000 s in the future"
    assert plant.counts["implausible_commands"] == 2


def test_a_latency_over_the_control_period_is_a_late_command_and_the_summary_by_hand():
    plant = _lockstep()
    assert math.isnan(plant.summary(5.0)["wall_s"]) and math.isnan(plant.summary(5.0)["steps_per_s"])
    plant.next_sample(1.0)
    for ms in (10, 20, 40, 60):
        plant.note_latency(0, ms * 1_000_000)
    assert plant.command(0, (0.01, 0.0), 1.5)
    s = plant.summary(3.0)
    assert s["late_commands"] == 1  # 60 ms > 50 ms
    assert (s["steps"], s["wall_s"], s["steps_per_s"]) == (1, 2.0, 0.5)
    # percentiles of 10, 20, 40, 60 ms, interpolated linearly between order statistics
    assert s["latency_ms_p50"] == pytest.approx(30.0)
    assert s["latency_ms_p90"] == pytest.approx(40.0 + 0.7 * 20.0)
    assert s["latency_ms_p99"] == pytest.approx(40.0 + 0.97 * 20.0)
    assert (s["latency_ms_max"], s["latency_samples"]) == (pytest.approx(60.0), 4)
    assert s["rejected_commands"] == 0 and s["missed_commands"] == 0 and s["late_status"] == 0
    assert "latency_ms_p50" not in _lockstep().summary(1.0)


def test_a_late_command_is_logged_with_the_step_it_answers_and_later_ones_only_counted():
    """Each of the first LATE_SAID late commands names the step it arrived at and the step whose
    measurement it answers (a burst of old answers at the start reads differently from a stall)."""
    plant = _realtime()
    t0 = 10**12
    stamps = [plant.tick(t0 + i * 10_000_000, i * 0.01) for i in range(3 * 5 + 1)]
    measured = [s.stamp_ns for s in stamps if s is not None]
    assert len(measured) == 4 and plant.k == 3
    plant.note_latency(measured[1], measured[3] + 20_000_000)  # step 1's answer, 120 ms old
    plant.note_latency(measured[3] + 1, measured[3] + 60_000_000)  # a stamp no measurement had
    for _ in range(LATE_SAID):
        plant.note_latency(measured[2], measured[3] + 90_000_000)
    events = plant.take_events()
    assert events[0] == ("late command at step 3: the answer to step 1's measurement, 120 ms after it, "
                         "over the 50 ms control period")
    assert events[1].startswith("late command at step 3: an answer, 60 ms after it")
    assert len(events) == LATE_SAID and events[-1].endswith("(further late commands are only counted)")
    assert plant.counts["late_commands"] == LATE_SAID + 2
    # graph.json keeps every late command's clock time, the ones only counted too; none: no key
    want = [(measured[3] + 20_000_000) * 1e-9, (measured[3] + 60_000_000) * 1e-9] + \
        [(measured[3] + 90_000_000) * 1e-9] * LATE_SAID
    assert plant.summary(1.0)["late_command_times_s"] == want
    assert "late_command_times_s" not in _realtime().summary(1.0)


def test_graph_json_keeps_the_times_of_the_first_late_kept_late_commands():
    plant = _realtime()
    for i in range(LATE_KEPT + 3):
        plant.note_latency(0, (i + 1) * 10**9)
    times = plant.summary(1.0)["late_command_times_s"]
    assert plant.counts["late_commands"] == LATE_KEPT + 3 and times == [(i + 1) * 10**9 * 1e-9 for i in range(LATE_KEPT)]


def test_the_realtime_factor_is_vehicle_time_over_wall_time():
    """Three control steps (15 ticks of 0.01 s) that took 0.3 s of wall time: the vehicle ran at
    0.15 s / 0.3 s = half of real time; a lockstep run has no such figure."""
    plant = _realtime(max_catch_up=0.0)  # one plant step per tick: the ticks' pace is the vehicle's
    for i in range(16):
        plant.tick(10**12 + i * 20_000_000, 100.0 + i * 0.02)
    assert plant.k == 3
    assert plant.summary(100.3)["realtime_factor"] == pytest.approx(0.5)
    assert plant.summary(100.15)["realtime_factor"] == pytest.approx(1.0)
    assert plant.summary(100.3)["behind_s"] == pytest.approx(0.15)  # 15 ticks of 10 ms not made up
    assert "realtime_factor" not in _lockstep().summary(1.0)


def _long_realtime(duration: float, **kw) -> RealtimePlant:
    scn = scenario_from_dict({**DOC, "duration": duration})
    return RealtimePlant(scn, make_vehicle(scn), DT_NS, command_timeout=0.5, **kw)


def test_a_held_up_plant_makes_up_the_ticks_it_missed_and_sends_only_the_newest_measurement():
    """Ticks 10 ms apart, then none for 0.35 s: the next tick integrates the 35 plant steps that
    fell due (the vehicle's time keeps to the clock), logs the 7 control steps they close, and
    sends one measurement, stamped on the grid at the newest of them; the six others are counted."""
    plant = _long_realtime(2.0)
    t0 = 10**12
    for i in range(11):
        plant.tick(t0 + i * 10_000_000, i * 0.01)
    plant.command((0.03, -0.02), 0.105)
    assert plant.k == 2 and plant.ticks == 11
    sample = plant.tick(t0 + 460_000_000, 0.46)  # tick 46 is due: 36 ticks at once
    assert plant.ticks == 47 and plant.k == 9
    assert sample.stamp_ns == t0 + 9 * DT_NS  # control step 9: tick 45, the newest that fell due
    assert plant.counts["catch_ups"] == 1 and plant.counts["unsent_measurements"] == 6
    assert plant.take_events() == ["held up 350 ms before step 9: integrated 36 plant steps at once with the "
                                   "command in force, 6 measurement(s) not sent"]
    assert plant.log.result(plant.vehicle).series["u"].tolist()[2:9] == [0.03] * 7
    assert plant.summary(0.46)["realtime_factor"] == pytest.approx(0.45 / 0.46)
    assert plant.summary(0.46)["behind_s"] == 0.0


def test_a_made_up_stretch_flies_the_vehicle_as_the_same_steps_one_by_one():
    """The same fins over the same 40 plant steps, taken 1 by 1 or 31 at once after a hold-up,
    leave the vehicle in the same state to the bit (the seeded disturbance stream included)."""
    def fly(stall: bool) -> np.ndarray:
        plant = _long_realtime(2.0)
        ticks = [0, 1, 2, 3, 4, 5, 6, 7, 8, 39] if stall else list(range(40))
        for i in ticks:
            if i == 1:
                plant.command((0.05, 0.01), i * 0.01)
            plant.tick(i * 10_000_000, i * 0.01)
        assert plant.ticks == 40
        ts = plant.vehicle.true_state()
        return np.concatenate([ts["steer"], ts["dive"], ts["fins"]])

    np.testing.assert_array_equal(fly(True), fly(False))


def test_a_hold_up_longer_than_max_catch_up_is_made_up_only_to_it_and_the_rest_is_said():
    plant = _long_realtime(10.0, max_catch_up=1.0)
    plant.tick(0, 0.0)
    plant.tick(2_500_000_000, 2.5)  # tick 250 due: 100 ticks made up (1 s), 149 lost
    assert plant.ticks == 102 and plant.summary(2.5)["behind_s"] == pytest.approx(1.49)
    events = plant.take_events()
    assert events[0] == ("held up 2.49 s at step 0, longer than max_catch_up: the vehicle's time fell 1.49 s "
                         "behind the wall clock")
    assert events[1] == "no valid command for 0.5 s: fins neutral (0.0, 0.0)"  # the made-up ticks' own times
    assert events[2].startswith("held up 1000 ms before step 20: integrated 101 plant steps at once")
    assert plant.tick(2_510_000_000, 2.51) is None and plant.ticks == 103  # the grid moved on by 1.49 s
    assert plant.tick(2_540_000_000, 2.54).stamp_ns == 1_490_000_000 + 105 * 10_000_000  # tick 105: step 21
    assert plant.ticks == 106 and plant.k == 21


def test_a_late_timer_never_puts_the_vehicle_ahead_of_the_clock():
    """Timer ticks up to 9 ms late (rounded to the nearest tick, a 6 ms late one makes up the next
    tick early; the on-time tick after it then integrates nothing), 600 ticks: exactly one plant
    step per 10 ms of clock since the first tick, and every measurement sent, stamped on its grid."""
    plant = _long_realtime(10.0)
    rng = np.random.default_rng(3)
    late = rng.integers(0, 9_000_000, size=600)
    clock = [i * 10_000_000 + int(late[i]) for i in range(600)]
    stamps = [s.stamp_ns for i in range(600) if (s := plant.tick(clock[i], i * 0.01))]
    assert plant.ticks == max((c - clock[0] + 5_000_000) // 10_000_000 for c in clock) + 1
    assert stamps == [clock[0] + k * DT_NS for k in range(len(stamps))] and plant.k == len(stamps) - 1
    assert plant.counts["unsent_measurements"] == 0 and plant.summary(6.0)["behind_s"] == 0.0


def test_a_clock_that_steps_back_re_anchors_the_grid_and_the_plant_keeps_flying():
    plant = _long_realtime(10.0)
    for i in range(20):
        plant.tick(10**12 + i * 10_000_000, i * 0.01)
    assert plant.ticks == 20
    back = 10**12 - 5 * 10**9  # an NTP step of 5 s back
    assert plant.tick(back, 0.2).stamp_ns == back  # tick 20, step 4, on the clock again
    plant.tick(back + 10_000_000, 0.21)
    assert plant.ticks == 22
    assert plant.tick(back + 50_000_000, 0.25).stamp_ns == back + 50_000_000  # ticks 22-25 due: step 5
    assert plant.k == 5 and plant.summary(0.25)["behind_s"] == 0.0


def test_a_latency_of_exactly_the_control_period_is_not_late():
    plant = _lockstep()
    plant.note_latency(0, 40_000_000)
    plant.note_latency(10**9, 10**9 + 50_000_000)
    assert plant.counts["late_commands"] == 0


def test_lockstep_resends_after_the_resend_time_and_not_once_answered():
    plant = _lockstep()
    assert plant.resend_due(10.0) is None  # nothing sent yet
    sent = plant.next_sample(0.0)
    assert plant.resend_due(RESEND_S) is None
    assert plant.resend_due(RESEND_S + 0.01) is sent
    assert plant.resend_due(RESEND_S + 0.02) is None  # sent again just now
    assert plant.command(0, (0.0, 0.0), 0.3)
    assert plant.resend_due(100.0) is None and plant.counts["resent"] == 1


def test_lockstep_takes_only_the_command_of_the_step_it_waits_for():
    plant = _lockstep()
    assert not plant.command(0, (0.1, 0.0), 0.0) and plant.counts["stale_commands"] == 1  # nothing measured yet
    plant.next_sample(0.0)
    assert not plant.command(DT_NS, (0.1, 0.0), 0.0) and plant.counts["stale_commands"] == 2
    assert plant.command(0, (0.1, -0.1), 0.2) and plant.k == 1 and plant.last_command == 0.2
    assert not plant.command(0, (0.1, 0.0), 0.3) and plant.counts["stale_commands"] == 3


def test_lockstep_times_out_after_the_command_timeout_to_neutral():
    plant = _lockstep(timeout=0.5)
    assert not plant.check_timeout(100.0)  # nothing pending
    plant.next_sample(1.0)
    assert not plant.check_timeout(1.5)  # exactly the timeout: still waiting
    assert plant.check_timeout(1.51) and plant.k == 1 and plant.counts["missed_commands"] == 1
    assert plant.take_events() == ["no command for step 0 (t = 0.00 s) within 0.5 s: fault, fins neutral (0.0, 0.0) "
                                   "for the step"]
    assert not plant.check_timeout(2.0)


def test_lockstep_is_done_after_the_scenario_steps():
    plant = _lockstep()
    for k in range(10):
        assert not plant.done
        plant.next_sample(0.0)
        assert plant.command(k * DT_NS, (0.01, 0.0), 0.0)
    assert plant.done and plant.k == 10
    res = plant.log.result(plant.vehicle)
    assert res.series["u"].tolist() == [0.01] * 10
    np.testing.assert_allclose(res.series["t"], 0.05 * np.arange(10), rtol=0, atol=1e-15)


def test_lockstep_peer_lost_from_the_first_measurement_then_from_the_last_command():
    plant = _lockstep(peer_timeout=2.0)
    assert not plant.peer_lost(1e9)  # the run has not started
    plant.next_sample(10.0)
    assert not plant.peer_lost(12.0) and plant.peer_lost(12.01)
    plant.command(0, (0.0, 0.0), 11.0)
    assert not plant.peer_lost(13.0) and plant.peer_lost(13.01)


def test_realtime_measures_every_substeps_ticks_and_logs_the_command_in_force():
    plant = _realtime(timeout=10.0)
    got = []
    for tick in range(11):
        if tick == 2:
            plant.command((0.02, -0.01), 0.0)
        got.append(plant.tick(tick * 10_000_000, 0.0))
    assert [i for i, s in enumerate(got) if s is not None] == [0, 5, 10]
    assert got[5].stamp_ns == 50_000_000 and plant.k == 2
    assert plant.log.result(plant.vehicle).series["u"].tolist() == [0.02, 0.02]  # in force at each step's end
    assert plant.vehicle.fins[0] > 0.0 > plant.vehicle.fins[1]


def test_realtime_goes_neutral_after_the_timeout_once_and_comes_back():
    plant = _realtime(timeout=0.25)
    plant.tick(0, 0.0)  # the run starts: as if a command came now
    assert plant.in_force(0.25) == NEUTRAL and plant.counts["neutral_holds"] == 0  # the default is neutral too
    plant.command((0.1, 0.05), 1.0)
    assert plant.in_force(1.25) == (0.1, 0.05)  # exactly the timeout: still in force
    assert plant.in_force(1.26) == NEUTRAL and plant.in_force(1.3) == NEUTRAL
    assert plant.counts["neutral_holds"] == 1
    assert plant.take_events() == ["no valid command for 0.25 s: fins neutral (0.0, 0.0)"]
    plant.command((math.nan, 0.0), 1.4)  # no sign of life
    assert plant.in_force(1.4) == NEUTRAL and plant.take_events() == [] and plant.last_command == 1.0
    plant.command((0.2, 0.0), 1.5)
    assert plant.take_events() == ["commands back: following them again"] and plant.in_force(1.6) == (0.2, 0.0)
    assert plant.in_force(2.0) == NEUTRAL and plant.counts["neutral_holds"] == 2


def test_a_sample_gives_each_part_as_its_topic_carries_it():
    m = {"roll": 1.0, "pitch": 2.0, "yaw": 3.0, "north": 4.0, "east": 5.0, "depth": 6.0, "rudder": 7.0, "stern": 8.0}
    s = Sample(0, m, [9.0, 10.0])
    assert s.part("attitude") == (1.0, 2.0, 3.0) and s.part("depth") == (4.0, 5.0, 6.0)
    assert s.part("fins") == (7.0, 8.0, 0.0) and s.part("true_state") == (9.0, 10.0)


def test_the_measurement_holds_the_true_state_in_its_contract_order():
    plant = _lockstep()
    plant.vehicle.x[:] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    plant.vehicle.fins[:] = [0.1, 0.2]
    s = plant.next_sample(0.0)
    assert s.true_state == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.1, 0.2] and s.stamp_ns == 0


def test_a_spool_in_memory_and_on_disk_reads_its_rows_back_by_column(tmp_path):
    for path in (None, tmp_path / "s" / "series.spool"):
        spool = RowSpool(("a", "b"), path)
        for r in ([1.0, 2.0], [3.0, 4.0], [5.0, 6.0]):
            spool.append(np.array(r))
        assert spool.rows == 3 and spool.on_disk == (0 if path is None else 3)
        out = spool.read()
        assert out["a"].tolist() == [1.0, 3.0, 5.0] and out["b"].tolist() == [2.0, 4.0, 6.0]
        assert spool.error == ""
    assert list(tmp_path.joinpath("s").iterdir()) == []  # the spool and its column file removed


def test_a_short_write_keeps_the_rest_in_memory(tmp_path):
    spool = RowSpool(("a", "b"), tmp_path / "series.spool")
    spool.append(np.array([1.0, 2.0]))
    real = spool.file

    class Short:
        def write(self, data):
            return real.write(data[:8]) and 8

        def close(self):
            real.close()

    spool.file = Short()
    spool.append(np.array([3.0, 4.0]))
    spool.append(np.array([5.0, 6.0]))
    assert spool.on_disk == 1 and spool.rows == 3
    assert spool.error == f"cannot write {tmp_path / 'series.spool'} (short write (8 of 16 bytes)): rows from step 1 " \
        "on are kept in memory"
    out = spool.read()
    assert out["a"].tolist() == [1.0, 3.0, 5.0] and out["b"].tolist() == [2.0, 4.0, 6.0]


def test_a_status_value_that_is_text_is_nan():
    assert _number(3) == 3.0 and _number(2.5) == 2.5 and math.isnan(_number("running"))


def test_a_status_for_a_step_already_written_is_late():
    plant = _lockstep()
    for k in range(10):
        plant.next_sample(0.0)
        plant.command(k * DT_NS, (0.0, 0.0), 0.0)
    plant.log.add_status(3, {"ref": 0.5})
    res = plant.log.result(plant.vehicle)
    plant.log.add_status(9, {"ref": 0.5})
    assert plant.log.late_status == 1 and plant.summary(1.0)["late_status"] == 1
    assert len(res.series["t"]) == 10


def _vehicle_scn():
    doc = load_scenario("vehicle-lawnmower-rnf").to_dict()
    doc.update(duration=0.5, name="vehicle-core")
    return scenario_from_dict(doc)


def _meas(k: int) -> dict[str, float]:
    return {"roll": 0.0, "pitch": 0.01 * k, "yaw": 0.1 * k, "north": 2.0 * k, "east": -1.0 * k, "depth": 5.0 + k,
            "rudder": 0.0, "stern": 0.0}


def _fill(log, steps: int = 4) -> None:
    """Steps 0..steps-1 (grid = step), references at grid 0 (both) and 2 (depth), a status per step."""
    log.add_reference("yaw", 0, 0.7)
    log.add_reference("depth", 0, 5.0)
    log.add_reference("depth", 2, 6.0)
    for k in range(steps):
        log.record(k, k, _meas(k), [0.0] * 8, (0.01, -0.02), (0.03, -0.04))
        log.add_status(k, {"yaw.ref": 0.1 * k, "yaw.nn_pred_err": 0.5 * k, "depth.ref": 5.0 + k,
                           "depth.fallback": 1.0, "depth.guard": 0.5, "ref": 99.0})


@pytest.mark.parametrize("hold", [True, False])
def test_a_vehicle_log_keeps_each_channels_reference_status_and_the_track(hold):
    """Realtime holds a reference sample until the next (grid 1 has none: 0.7, then depth 6.0 from
    grid 2); lockstep takes a grid's own sample only. Each channel reads its own status keys."""
    scn = _vehicle_scn()
    log = make_log(scn, hold)
    _fill(log)
    res = log.result(make_vehicle(scn))
    yaw, depth = res.channels["yaw"], res.channels["depth"]
    nan = math.nan
    expected_cmd = {"yaw": [0.7, 0.7, 0.7, 0.7], "depth": [5.0, 5.0, 6.0, 6.0]} if hold else \
        {"yaw": [0.7, nan, nan, nan], "depth": [5.0, nan, 6.0, nan]}
    for ch, r in res.channels.items():
        np.testing.assert_array_equal(r.series["ref_cmd"], expected_cmd[ch])
        assert r.scenario.channel == ch
    np.testing.assert_allclose(yaw.series["ref"], [0.0, 0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(yaw.series["nn_pred_err"], [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(depth.series["ref"], [5.0, 6.0, 7.0, 8.0])
    assert np.isnan(depth.series["nn_pred_err"]).all()
    assert depth.status_counts == {"fallback": 4.0, "saturated": 0.0, "guard": 2.0}
    assert yaw.status_counts == {"fallback": 0.0, "saturated": 0.0, "guard": 0.0}
    assert res.track["north"].tolist() == [0.0, 2.0, 4.0, 6.0] and res.track["east"].tolist() == [0.0, -1.0, -2.0, -3.0]
    assert yaw.series["u"].tolist() == [0.01] * 4 and depth.series["u"].tolist() == [-0.02] * 4
    assert yaw.series["fin"].tolist() == [0.03] * 4 and depth.series["fin"].tolist() == [-0.04] * 4
    assert log.steps == 4 and log.late_status == 0


def test_a_vehicle_log_spools_each_channel_and_the_track_beside_the_run_log(tmp_path):
    scn = _vehicle_scn()
    plant = RealtimePlant(scn, make_vehicle(scn), step_ns(scn.control_dt), 0.25, spool=tmp_path / "series.spool")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "series-depth.spool", "series-depth.spool.json", "series-track.spool", "series-track.spool.json",
        "series-yaw.spool", "series-yaw.spool.json"]
    _fill(plant.log)
    assert (tmp_path / "series-track.spool").stat().st_size == 4 * 2 * 8
    res = plant.log.result(plant.vehicle)
    np.testing.assert_array_equal(res.channels["depth"].series["ref_cmd"], [5.0, 5.0, 6.0, 6.0])  # held
    assert list(tmp_path.iterdir()) == []


def test_a_realtime_run_log_holds_its_reference_and_goes_to_its_spool(tmp_path):
    plant = _realtime(spool=tmp_path / "s.spool")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.spool", "s.spool.json"]
    plant.log.add_reference("yaw", 0, 0.3)
    for k in range(3):
        plant.log.record(k, k, _meas(k), [0.0] * 8, (0.0, 0.0), (0.0, 0.0))
    res = plant.log.result(plant.vehicle)
    assert res.series["ref"].tolist() == [0.3, 0.3, 0.3] and res.scenario is plant.scn
    assert res.status_counts == {"fallback": 0.0, "saturated": 0.0, "guard": 0.0}


def test_rejections_of_one_kind_with_other_texts_are_said_once():
    plant = _lockstep()
    assert plant.command_problem((math.inf, 0.0), BODY, 0, None)
    assert plant.command_problem((math.nan, 0.0), BODY, 0, None)
    assert plant.command_problem((1.0, 0.0), BODY, 0, None)
    assert plant.take_events() == ["rejected a command: rudder command inf is not finite "
                                   "(fins: the last valid command, then neutral)"]


def test_a_late_commands_milliseconds_are_rounded_not_scaled():
    plant = _lockstep()
    plant.note_latency(0, 999_000_000)
    assert plant.take_events() == ["late command at step 0: an answer, 999 ms after it, over the 50 ms control period"]


def test_the_rate_of_a_run_without_wall_time_is_nan_and_under_a_second_is_by_hand():
    plant = _lockstep()
    plant.next_sample(1.0)
    assert math.isnan(plant.summary(1.0)["steps_per_s"])
    plant.command(0, (0.0, 0.0), 1.0)
    assert plant.summary(1.5)["steps_per_s"] == 2.0


def test_resends_and_missed_commands_are_counted_each_and_the_timeout_names_the_steps_time():
    plant = _lockstep(timeout=0.5)
    plant.next_sample(0.0)
    assert plant.resend_due(0.3) and plant.resend_due(0.6) and plant.counts["resent"] == 2
    assert plant.check_timeout(0.6)
    plant.next_sample(1.0)
    assert plant.check_timeout(1.6) and plant.counts["missed_commands"] == 2
    assert plant.take_events()[-1] == ("no command for step 1 (t = 0.05 s) within 0.5 s: fault, fins neutral "
                                       "(0.0, 0.0) for the step")


def test_a_run_logs_buffers_stay_within_twice_the_lag_and_each_late_status_counts():
    scn = scenario_from_dict(DOC | {"duration": 3 * LAG_STEPS * 0.05})
    log = make_log(scn, False)
    most_status = most_refs = 0
    for k in range(3 * LAG_STEPS):
        log.add_reference("yaw", k, 0.1)
        log.add_status(k, {"ref": 0.0})
        log.record(k, k, _meas(k), [0.0] * 8, (0.0, 0.0), (0.0, 0.0))
        most_status, most_refs = max(most_status, len(log.status)), max(most_refs, len(log.refs.values))
    assert most_status <= 2 * LAG_STEPS + 1 and most_refs <= 2 * LAG_STEPS + 1
    assert log.spool.rows == 2 * LAG_STEPS  # a row leaves once LAG_STEPS newer ones wait behind it
    log.add_status(0, {})
    log.add_status(1, {})
    assert log.late_status == 2


def test_a_spool_makes_its_folders_and_names_its_columns_and_each_row_is_on_disk_at_once(tmp_path):
    path = tmp_path / "a" / "b" / "series.spool"
    spool = RowSpool(("x", "y"), path)
    assert json.loads(path.with_name("series.spool.json").read_text()) == {"columns": ["x", "y"], "dtype": "float64"}
    spool.append(np.array([1.5, -2.0]))
    assert path.read_bytes() == struct.pack("<2d", 1.5, -2.0)  # unbuffered: there before any flush
    spool.read()


def test_a_relative_references_log_has_the_series_columns_and_the_fin_of_its_channel():
    plant = _lockstep()
    plant.vehicle.fins[:] = [0.03, -0.04]
    plant.next_sample(0.0)
    plant.command(0, (0.01, 0.0), 0.0)
    res = plant.log.result(plant.vehicle)
    assert tuple(res.series) == SERIES
    assert res.series["fin"].tolist() == [0.03] and res.series["u"].tolist() == [0.01]  # the rudder: yaw's fin


def test_a_lockstep_log_takes_a_grids_own_reference_and_goes_to_its_spool(tmp_path):
    plant = _lockstep(spool=tmp_path / "l.spool")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l.spool", "l.spool.json"]
    plant.log.add_reference("yaw", 0, 0.3)
    plant.log.add_reference("yaw", 2, 0.4)
    for k in range(3):
        plant.next_sample(0.0)
        plant.command(k * DT_NS, (0.0, 0.0), 0.0)
    np.testing.assert_array_equal(plant.log.result(plant.vehicle).series["ref"], [0.3, math.nan, 0.4])


def test_the_wall_time_counts_from_the_first_measurement_and_the_summary_has_every_count():
    plant = _lockstep()
    plant.next_sample(1.0)
    plant.command(0, (0.0, 0.0), 1.0)
    plant.next_sample(2.0)
    s = plant.summary(3.0)
    assert s["wall_s"] == 2.0 and s["steps_per_s"] == 0.5
    assert {k: s[k] for k in ("missed_commands", "stale_commands", "neutral_holds", "implausible_commands",
                              "foreign_commands", "late_commands", "resent", "rejected_commands", "late_status")} \
        == dict.fromkeys(("missed_commands", "stale_commands", "neutral_holds", "implausible_commands",
                          "foreign_commands", "late_commands", "resent", "rejected_commands", "late_status"), 0)


class _FullDisk:
    """A spool file on a full disk: every write fails with ENOSPC."""

    def write(self, data: bytes) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def close(self) -> None:
        pass


def test_a_spool_that_cannot_write_is_said_once_in_the_events(tmp_path):
    """docs/interfaces.md: `run log: cannot write … (No space left on device): rows from step N on are
    kept in memory`, once, at the step whose row first failed (the first row leaves after the lag)."""
    scn = scenario_from_dict(DOC | {"duration": (LAG_STEPS + 3) * 0.05})
    path = tmp_path / "e.spool"
    plant = LockstepPlant(scn, make_vehicle(scn), DT_NS, command_timeout=1.0, spool=path)
    plant.log.spool.file.close()
    plant.log.spool.file = _FullDisk()
    said = []
    for k in range(LAG_STEPS + 3):
        plant.next_sample(0.0)
        plant.command(k * DT_NS, (0.0, 0.0), 0.0)
        said += [(k, e) for e in plant.take_events()]
    assert said == [(LAG_STEPS, f"run log: cannot write {path} (No space left on device): rows from step 0 on "
                                "are kept in memory")]
    assert len(plant.log.result(plant.vehicle).series["t"]) == LAG_STEPS + 3


def test_a_diverged_plane_ends_the_run_at_its_step():
    plant = _lockstep()
    plant.next_sample(0.0)
    plant.vehicle.steer_diverged = True
    plant.command(0, (0.0, 0.0), 0.0)
    assert plant.done and plant.k == 1


def test_a_late_command_names_a_step_among_the_last_recent_stamps_measurements():
    scn = scenario_from_dict(DOC | {"duration": (RECENT_STAMPS + 2) * 0.05})
    plant = LockstepPlant(scn, make_vehicle(scn), DT_NS, command_timeout=1.0)
    for k in range(RECENT_STAMPS):
        plant.next_sample(0.0)
        plant.command(k * DT_NS, (0.0, 0.0), 0.0)
    plant.note_latency(0, 10**9)  # step 0: the oldest of the last RECENT_STAMPS
    plant.next_sample(0.0)  # step RECENT_STAMPS: step 0 is forgotten
    plant.note_latency(0, 10**9)
    assert [e.split(": ", 1)[1].split(",")[0] for e in plant.take_events()] == [
        "the answer to step 0's measurement", "an answer"]


def test_a_sample_carries_the_gyros_rates_only_when_the_plant_reads_them():
    """Off by default: no rates in the sample and its rates part is None (not the true state); with
    ``with_rates`` the sample holds the vehicle's gyro reading as it is, and the rates part gives it."""
    plant = _lockstep()
    plant.vehicle.rates = lambda: (0.1, -0.2, 0.3)
    off = plant.next_sample(0.0)
    assert off.rates is None and off.part("rates") is None
    plant.with_rates = True
    on = plant.next_sample(0.0)
    assert on.rates == (0.1, -0.2, 0.3) and on.part("rates") == (0.1, -0.2, 0.3)


def test_a_realtime_summary_at_its_first_measurements_time_has_no_realtime_factor():
    """No wall time yet (the summary at the very instant of the first measurement): NaN, not a division by 0."""
    plant = _realtime()
    plant.tick(10**12, 5.0)
    assert math.isnan(plant.summary(5.0)["realtime_factor"])


def test_a_tick_is_due_from_half_a_tick_after_the_last():
    """Ticks round to the nearest: 4 ms after tick 0 nothing is due yet, 6 ms after it tick 1 is."""
    plant = _realtime()
    plant.tick(0, 0.0)
    assert plant.tick(4_000_000, 0.004) is None and plant.ticks == 1
    plant.tick(6_000_000, 0.006)
    assert plant.ticks == 2


def test_a_clock_exactly_a_control_step_behind_the_ticks_integrates_nothing_and_keeps_the_grid():
    """Ticks 0-9 at 10 ms, then the clock at 50 ms (tick 5, 5 ticks = one control step behind the next):
    a late timer, not a clock stepping back; nothing due, and tick 10 falls due at 100 ms as before."""
    plant = _long_realtime(2.0)
    for i in range(10):
        plant.tick(i * 10_000_000, i * 0.01)
    assert plant.tick(50_000_000, 0.1) is None and plant.ticks == 10
    assert plant.tick(100_000_000, 0.1).stamp_ns == 2 * DT_NS and plant.ticks == 11


def test_a_clock_stepping_back_integrates_one_tick_and_is_no_catch_up():
    plant = _long_realtime(10.0)
    for i in range(20):
        plant.tick(10**12 + i * 10_000_000, i * 0.01)
    plant.take_events()
    back = 10**12 - 5 * 10**9
    assert plant.tick(back, 0.2).stamp_ns == back
    assert plant.ticks == 21 and plant.counts["catch_ups"] == 0 and plant.take_events() == []


def test_a_lost_stretch_under_a_control_step_is_only_counted_and_one_of_a_control_step_is_said():
    """max_catch_up 0: one plant step per tick. A clock 2 ticks on loses one tick (behind 10 ms, not
    said); 5 ticks lost (one control step) is said."""
    plant = _long_realtime(2.0, max_catch_up=0.0)
    plant.tick(0, 0.0)
    plant.tick(20_000_000, 0.02)  # tick 2 due, tick 1 integrated: 1 lost
    assert plant.ticks == 2 and plant.behind_ns == 10_000_000 and plant.take_events() == []
    plant.tick(80_000_000, 0.08)  # tick 7 due (the grid moved on by 10 ms): tick 2 integrated, 3..7 lost
    assert plant.ticks == 3 and plant.behind_ns == 60_000_000
    assert plant.take_events() == ["held up 0.05 s at step 0, longer than max_catch_up: the vehicle's time "
                                   "fell 0.05 s behind the wall clock"]


def test_catch_ups_are_counted_and_said_up_to_late_said_then_only_counted():
    """Six hold-ups of 90 ms (10 ticks at once, two measurements, one of them not sent): each counted,
    the unsent ones summed, the fifth said with the note that the rest are only counted, the sixth not said."""
    plant = _long_realtime(10.0)
    plant.tick(0, 0.0)
    said = []
    for i in range(1, 7):
        plant.command((0.0, 0.0), i * 0.1 - 0.05)
        assert plant.tick(i * 100_000_000, i * 0.1).stamp_ns == i * 100_000_000
        said += [e for e in plant.take_events() if e.startswith("held up")]
    assert plant.counts["catch_ups"] == 6 and plant.counts["unsent_measurements"] == 6
    assert said == [f"held up 90 ms before step {2 * i}: integrated 10 plant steps at once with the command in "
                    "force, 1 measurement(s) not sent" + (" (further catch-ups are only counted)" if i == 5 else "")
                    for i in range(1, 6)]


def test_a_two_tick_catch_up_is_a_catch_up():
    plant = _long_realtime(2.0)
    plant.tick(0, 0.0)
    plant.tick(20_000_000, 0.02)
    assert plant.ticks == 3 and plant.counts["catch_ups"] == 1
    assert plant.take_events() == ["held up 10 ms before step 0: integrated 2 plant steps at once with the "
                                   "command in force, 0 measurement(s) not sent"]


def test_made_up_ticks_take_the_command_in_force_at_their_own_times():
    """A command at 0 s (timeout 0.5 s), then no tick until 0.9 s: the 89 made-up ticks are at 0.01 s ..
    0.89 s and the one due at 0.9 s. Steps 0-8 (closed at ticks 5 .. 45, up to 0.45 s) fly the command;
    steps 10-17 (ticks 55 .. 90, from 0.55 s) fly neutral fins."""
    plant = _long_realtime(2.0)
    plant.tick(0, 0.0)
    plant.command((0.03, -0.02), 0.0)
    plant.tick(900_000_000, 0.9)
    assert plant.ticks == 91 and plant.k == 18 and plant.counts["neutral_holds"] == 1
    u = plant.log.result(plant.vehicle).series["u"].tolist()
    assert u[:9] == [0.03] * 9 and u[10:18] == [0.0] * 8


def test_a_catch_up_that_ends_the_run_still_sends_its_newest_measurement_and_is_counted():
    """A 10-step run (50 ticks) held up to 0.6 s after tick 0: ticks 1-50 are integrated, tick 50
    closes step 9 and ends the run; the newest measurement (step 9, tick 45) is still sent."""
    plant = _realtime()
    plant.tick(0, 0.0)
    sample = plant.tick(600_000_000, 0.6)
    assert plant.done and plant.ticks == 51
    assert sample.stamp_ns == 9 * DT_NS and plant.counts["catch_ups"] == 1


def test_a_hold_up_past_max_catch_up_after_late_said_catch_ups_is_only_counted():
    """max_catch_up 0.02 s (2 extra ticks): five catch-ups of 3 ticks (20 ms each, nothing lost) are said,
    the fifth the last; a 100 ms hold-up after them loses 7 ticks (behind 70 ms), counted but not said."""
    plant = _long_realtime(2.0, max_catch_up=0.02)
    plant.tick(0, 0.0)
    for i in range(1, 6):
        plant.tick(i * 30_000_000, i * 0.03)
    assert plant.ticks == 16 and plant.counts["catch_ups"] == 5 and plant.behind_ns == 0
    assert len(plant.take_events()) == 5
    plant.tick(250_000_000, 0.25)  # tick 25 due: 16..18 integrated, 7 lost
    assert plant.ticks == 19 and plant.behind_ns == 70_000_000 and plant.counts["catch_ups"] == 6
    assert plant.take_events() == []
