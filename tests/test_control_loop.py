"""The controller core's guards, step by step with a scripted controller (auv_rnf_controller.control_loop):
what a non-finite measurement, a non-finite controller output, a missing reference window and silent
measurements each do to the command, the counters, the status and the log, and when."""

from __future__ import annotations

import math

import pytest

from auv_experiments.scenario import scenario_from_dict
from auv_graph.contract import NEUTRAL, Measurements, step_ns
from auv_graph.plausibility import Bound
from auv_graph.scenario import ScenarioError
from auv_rnf_controller.base import ControlOutput
from auv_rnf_controller.control_loop import (
    ControlLoop,
    MeasurementAssembler,
    VehicleLoop,
    make_fin_estimate,
    make_governor,
    make_loop,
    make_scenario_controller,
    to_measurements,
)
from auv_rnf_controller.governor import Governor

DT = 0.05
DT_NS = step_ns(DT)


class Scripted:
    """A controller whose outputs are given in advance; it records what it was shown and its resets."""

    def __init__(self, outputs):
        self.outputs, self.seen, self.resets = list(outputs), [], 0

    def reset(self):
        self.resets += 1

    def step(self, obs):
        self.seen.append(obs)
        return ControlOutput(self.outputs.pop(0), {"core": 1.0})


def _loop(outputs, strict=True, timeout=0.5, preview=0, **kw):
    ctrl = Scripted(outputs)
    loop = ControlLoop(ctrl, "pitch", DT, DT_NS, preview, strict=strict, parts=("attitude", "fins"), timeout=timeout,
                       **kw)
    return loop, ctrl


def _set(loop, k, pitch, now):
    """Step k's measurement set: every part the loop waits for, the pitch in the attitude."""
    out = []
    for part in loop.parts:
        values = {"attitude": (0.0, pitch, 0.0), "depth": (0.0, 0.0, 1.0), "fins": (0.0, 0.0, 0.0)}[part]
        out += loop.add_part(k * DT_NS, part, values, now)
    return out


def test_the_controller_sees_the_measurement_and_the_window_and_commands_the_stern():
    loop, ctrl = _loop([0.1, 0.2], preview=2)
    for k in range(5):
        loop.add_reference(k, 0.01 * k)
    (a,) = _set(loop, 0, 0.03, 0.0)
    assert ctrl.seen[0].k == 0 and ctrl.seen[0].ref == 0.0 and ctrl.seen[0].ref_preview == (0.01, 0.02)
    assert ctrl.seen[0].meas.pitch == 0.03 and a.fins == (0.0, 0.1) and a.stamp_ns == 0
    assert a.status["u"] == 0.1 and a.status["ref"] == 0.0 and a.status["core"] == 1.0
    assert a.status["mode"] == "running" and a.status["state"] == "running" and a.status["answered"] == 1.0


def test_a_non_finite_measurement_gets_the_last_valid_command_and_degrades_for_a_second():
    loop, ctrl = _loop([0.1, 0.2, 0.3])
    for k in range(10):
        loop.add_reference(k, 0.0)
    assert _set(loop, 0, 0.0, 0.0)[0].fins == (0.0, 0.1)
    (bad,) = _set(loop, 1, math.nan, 0.05)
    assert bad.fins == (0.0, 0.1) and len(ctrl.seen) == 1  # the controller was not stepped
    assert loop.counts["rejected_measurements"] == 1 and bad.stamp_ns == DT_NS
    reason = "measurement at 0.050 s: a value is not finite"
    assert bad.status["state"] == "degraded" and bad.status["reason"] == f"rejected input: {reason}"
    assert loop.take_events() == [f"rejected input: {reason}"]
    (bad2,) = _set(loop, 2, math.inf, 0.5)  # within the hold: not said again
    assert loop.take_events() == [] and loop.counts["rejected_measurements"] == 2
    assert bad2.status["reason"] == "rejected input: measurement at 0.100 s: a value is not finite"
    ok = _set(loop, 3, 0.0, 1.5)[0]  # 1.0 s after the last rejection: still degraded
    assert ok.fins == (0.0, 0.2) and ok.status["state"] == "degraded"
    ok = _set(loop, 4, 0.0, 1.51)[0]
    assert ok.status["state"] == "running" and ok.status["reason"] == ""
    _set(loop, 5, math.nan, 2.6)  # more than 1 s after the last: said again
    assert loop.take_events() == ["rejected input: measurement at 0.250 s: a value is not finite"]


def test_a_non_finite_controller_output_is_never_sent_and_resets_the_controller():
    loop, ctrl = _loop([0.1, math.nan, -0.2])
    for k in range(10):
        loop.add_reference(k, 0.0)
    resets = ctrl.resets
    _set(loop, 0, 0.0, 0.0)
    (bad,) = _set(loop, 1, 0.0, 0.05)
    assert bad.fins == (0.0, 0.1) and ctrl.resets == resets + 1
    assert loop.counts["rejected_commands"] == 1 and loop.counts["controller_resets"] == 1
    why = "controller output nan at 0.05 s: controller reset to its start"
    assert bad.status["reason"] == f"rejected input: {why}" and loop.take_events() == [f"rejected input: {why}"]
    assert _set(loop, 2, 0.0, 0.1)[0].fins == (0.0, -0.2)


def test_silent_measurements_hold_the_fins_neutral_after_the_timeout_and_control_resumes():
    loop, ctrl = _loop([0.1, 0.2])
    for k in range(100):
        loop.add_reference(k, 0.0)
    assert loop.poll(10.0) == []  # waiting for the first set: no timeout yet
    _set(loop, 0, 0.0, 1.0)
    assert loop.poll(1.5) == []  # exactly the timeout
    held = loop.poll(1.51)
    assert [(a.stamp_ns, a.fins) for a in held] == [(None, NEUTRAL)] and loop.last_cmd == NEUTRAL
    assert held[0].status["mode"] == "measurement-timeout" and held[0].status["state"] == "fault"
    assert held[0].status["reason"] == "no valid measurement for 0.5 s: fins neutral"
    assert loop.take_events() == ["no valid measurement for 0.5 s: holding fins neutral"]
    assert [a.fins for a in loop.poll(2.0)] == [NEUTRAL] and loop.counts["measurement_timeouts"] == 1
    assert loop.counts["answered"] == 1  # a hold answers no measurement
    (back,) = _set(loop, 40, 0.0, 3.0)
    assert back.fins == (0.0, 0.2) and back.status["mode"] == "running"
    assert loop.take_events() == ["measurements back after 2.00 s; control resumed"]
    assert loop.gap_s == pytest.approx(3.0 - 1.0 - DT)
    assert loop.poll(3.2) == []


def test_a_measurement_waits_for_its_window_in_lockstep_and_is_answered_with_the_last_command_after_the_timeout():
    loop, ctrl = _loop([0.1, 0.2])
    assert _set(loop, 0, 0.0, 1.0) == [] and loop.state == "running"
    assert loop.poll(1.5) == []
    (late,) = loop.poll(1.51)[:1]
    assert late.stamp_ns == 0 and late.fins == NEUTRAL and loop.counts["missing_reference"] == 1
    assert loop.take_events()[0] == "no reference window for the measurement at 0.000 s within 0.5 s; last command held"
    assert ctrl.seen == []
    loop.add_reference(1, 0.0)
    (a,) = _set(loop, 1, 0.0, 1.6)
    assert a.fins == (0.0, 0.1)


def test_a_waiting_measurement_is_answered_when_its_window_comes():
    loop, ctrl = _loop([0.1], preview=1)
    assert _set(loop, 0, 0.0, 0.0) == []
    assert loop.add_reference(0, 0.5) == []  # the window needs r(t_1) too
    (a,) = loop.add_reference(1, 0.6)
    assert a.stamp_ns == 0 and a.fins == (0.0, 0.1) and ctrl.seen[0].ref_preview == (0.6,)


def test_realtime_without_a_window_answers_with_the_last_command_and_counts_it():
    loop, ctrl = _loop([0.1], strict=False)
    (a,) = _set(loop, 0, 0.0, 0.0)
    assert a.fins == NEUTRAL and loop.counts["missing_reference"] == 1 and ctrl.seen == []


def test_references_too_far_ahead_or_not_finite_are_dropped_and_a_wrong_channel_is_an_error():
    loop, _ = _loop([0.1], preview=3)
    lead = loop.ref_lead
    assert loop.add_reference(lead, 0.0) == [] and loop.counts["rejected_references"] == 0
    loop.add_reference(lead + 1, 0.0)
    assert loop.counts["rejected_references"] == 1
    assert loop.take_events() == [f"rejected input: reference/pitch: sample {lead + 1} steps ahead (at most {lead})"]
    loop.add_reference(0, math.nan)
    assert loop.counts["rejected_references"] == 2
    with pytest.raises(ValueError, match="a yaw reference for the pitch loop"):
        loop.add_reference(0, 0.0, channel="yaw")


def test_deadline_settings_and_peer_bookkeeping_by_hand():
    loop, _ = _loop([0.1])
    loop.note_compute(DT)
    assert loop.counts["deadline_overruns"] == 0
    loop.note_compute(DT * 1.01)
    assert loop.counts["deadline_overruns"] == 1
    loop.note_setting(None, ["pitch.kp 1 -> 2", "pitch.ki 0 -> 1"])
    assert loop.counts["setting_changes"] == 2 and loop.status()["setting"] == "pitch.kp 1 -> 2; pitch.ki 0 -> 1"
    loop.note_setting("unstable", [])
    assert loop.counts["rejected_settings"] == 1 and loop.status()["setting"] == "refused: unstable"
    assert not loop.peer_lost(1e9, 1.0)  # no measurement ever: nobody was lost
    for k in range(3):
        loop.add_reference(k, 0.0)
    _set(loop, 0, 0.0, 5.0)
    assert not loop.peer_lost(6.0, 1.0) and loop.peer_lost(6.01, 1.0)


def test_the_status_before_the_first_measurement_says_what_it_waits_for():
    loop, _ = _loop([0.1])
    st = loop.status()
    assert (st["mode"], st["state"]) == ("waiting", "waiting") and st["reason"] == "waiting for reference/pitch"
    loop.add_reference(0, 0.0)
    assert loop.status()["reason"].startswith("waiting for a complete measurement set: ")


ROGUE = ("another publisher on cmd/fins (/auv/rogue, /auv/joystick): only the controller may steer; "
         "the plant rejects its commands")
"""docs/interfaces.md, "Who may steer": the warning for two other publishers on cmd/fins."""


def test_another_publisher_degrades_the_status_by_name_until_it_leaves():
    loop, _ = _loop([0.1] * 5)
    assert loop.status()["foreign_publishers"] == 0.0  # none before the first check
    loop.note_publishers([])  # nobody else, and no warning yet to take back
    assert loop.status()["foreign_publishers"] == 0.0 and loop.status()["reason"] == "waiting for reference/pitch"
    loop.note_publishers(["/auv/rogue", "/auv/joystick"])
    assert loop.status()["foreign_publishers"] == 2.0
    assert loop.status()["reason"] == f"waiting for reference/pitch; {ROGUE}"
    assert loop.take_events() == [f"degraded: {ROGUE}"]
    loop.add_reference(0, 0.0)
    st = _set(loop, 0, 0.0, 0.0)[0].status
    assert (st["state"], st["reason"]) == ("degraded", ROGUE)
    loop.note_publishers(["/auv/rogue"])  # still another: said once, counted as it is now
    assert loop.take_events() == [] and loop.status()["foreign_publishers"] == 1.0
    loop.note_publishers([])
    st = loop.status()
    assert (st["state"], st["reason"], st["foreign_publishers"]) == ("running", "", 0.0)


def test_a_rejection_comes_first_in_a_degraded_reason_and_reasons_are_joined_by_semicolons():
    loop, _ = _loop([0.1] * 5, timeout=100.0)
    for k in range(5):
        loop.add_reference(k, 0.0)
    _set(loop, 0, 0.0, 0.0)
    loop.note_publishers(["/auv/rogue", "/auv/joystick"])
    _set(loop, 1, math.nan, 0.05)
    reason = "rejected input: measurement at 0.050 s: a value is not finite"
    assert loop.status()["reason"] == f"{reason}; {ROGUE}"


def test_each_guard_counter_adds_up():
    """Twice each: a resent set, a wrong frame, a realtime set without a window, a non-finite output,
    a deadline overrun; and settings, 2 changes then 1."""
    loop, ctrl = _loop([math.nan, math.nan, 0.1], strict=False)
    for k in (1, 2):
        (a,) = _set(loop, k, 0.0, k * DT)
        assert a.stamp_ns == k * DT_NS and a.fins == NEUTRAL  # answered with its stamp, the last command
    assert loop.counts["missing_reference"] == 2 and ctrl.seen == []
    for _ in range(2):
        assert loop.add_part(2 * DT_NS, "attitude", (0.0, 0.0, 0.0), 0.2) == [loop.last_answer]
    assert loop.counts["repeated"] == 2
    for _ in range(2):
        assert loop.add_part(3 * DT_NS, "attitude", (0.0, 0.0, 0.0), 0.2, frame="map") == []
    assert loop.counts["rejected_frames"] == 2
    assert loop.take_events() == ["rejected input: state/attitude: frame_id 'map', the contract's is 'ned'"]
    for k in range(3, 10):
        loop.add_reference(k, 0.0)
    for k in (3, 4):
        _set(loop, k, 0.0, 5.0 + k)
    assert loop.counts["rejected_commands"] == 2 and loop.counts["controller_resets"] == 2
    for _ in range(2):
        loop.note_compute(2 * DT)
    assert loop.counts["deadline_overruns"] == 2
    loop.note_setting(None, ["pitch.kp 1 -> 2", "pitch.ki 0 -> 1"])
    loop.note_setting(None, ["pitch.kd 0 -> 1"])
    assert loop.counts["setting_changes"] == 3


def test_two_outages_both_count_and_their_gaps_add():
    """Sets at 0 s, 1 s and 3 s with a 0.5 s timeout: two outages, gaps 1 − 0.05 and 2 − 0.05 s."""
    loop, _ = _loop([0.1] * 5)
    for k in range(10):
        loop.add_reference(k, 0.0)
    _set(loop, 0, 0.0, 0.0)
    loop.poll(0.6)
    _set(loop, 1, 0.0, 1.0)
    loop.poll(1.6)
    _set(loop, 2, 0.0, 3.0)
    assert loop.counts["measurement_timeouts"] == 2
    assert loop.gap_s == pytest.approx(0.95 + 1.95)


def test_each_measurement_left_waiting_is_answered_named_by_its_stamp():
    loop, _ = _loop([0.1])
    _set(loop, 3, 0.0, 0.0)
    _set(loop, 4, 0.0, 0.0)
    held = loop.poll(0.51)
    assert [a.stamp_ns for a in held] == [3 * DT_NS, 4 * DT_NS, None]  # then the measurement timeout's hold
    assert loop.counts["missing_reference"] == 2
    assert loop.take_events()[:2] == [
        "no reference window for the measurement at 0.150 s within 0.5 s; last command held",
        "no reference window for the measurement at 0.200 s within 0.5 s; last command held"]


def test_a_rejection_is_said_once_per_second_at_most_and_the_hold_runs_on_the_wall_clock():
    """Rejected sets at 10, 10.5, 11.5 (exactly 1 s after the last) and 12.75 s: said at 10 and 12.75.
    The degraded hold then ends 1 s after the last rejection, measured by poll's clock."""
    loop, _ = _loop([0.1] * 5, timeout=100.0)
    for k in range(10):
        loop.add_reference(k, 0.0)
    _set(loop, 0, 0.0, 9.9)
    said = []
    for k, now in enumerate((10.0, 10.5, 11.5, 12.75), start=1):
        _set(loop, k, math.nan, now)
        said.append(len(loop.take_events()))
    assert said == [1, 0, 0, 1]
    loop.poll(13.75)
    assert loop.status()["state"] == "degraded"
    loop.poll(13.76)
    assert loop.status()["state"] == "running"


def test_a_rejection_before_any_measurement_is_timed_from_zero():
    """A reference rejected before the first part (the loop's wall clock still 0 s) no longer
    degrades a set at 1.01 s."""
    loop, _ = _loop([0.1] * 5)
    loop.add_reference(0, math.nan)
    assert loop.status()["reason"] == "waiting for reference/pitch"
    loop.add_reference(0, 0.0)
    assert _set(loop, 0, 0.0, 1.01)[0].status["state"] == "running"


def test_a_reference_on_its_range_bounds_is_taken_and_one_beyond_is_dropped_with_both_named():
    loop, _ = _loop([0.1] * 5, limits={"pitch": Bound(-0.5, 0.5), "stern": Bound(-1.0, 1.0)})
    assert loop.add_reference(0, 0.5) == [] and loop.add_reference(1, -0.5) == []
    assert loop.counts["rejected_references"] == 0
    loop.add_reference(2, 0.625)
    assert loop.counts["rejected_references"] == 1
    assert loop.take_events() == ["rejected input: reference/pitch: 0.625 outside the pitch range [-0.5, 0.5]"]
    loop.add_reference(3, math.nan)
    st = _set(loop, 0, 0.0, 0.0)[0].status
    assert (st["state"], st["reason"]) == ("degraded", "rejected input: reference/pitch: not finite")


def test_a_realtime_reference_is_judged_ahead_of_the_receivers_clock():
    loop, _ = _loop([0.1], strict=False, preview=3)
    lead = loop.ref_lead
    assert loop.add_reference(lead + 5, 0.0, clock_k=5) == [] and loop.counts["rejected_references"] == 0
    loop.add_reference(lead + 9, 0.0, clock_k=3)
    assert loop.take_events() == [f"rejected input: reference/pitch: sample {lead + 6} steps ahead (at most {lead})"]


def test_a_first_stamp_exactly_at_the_lockstep_lead_is_taken_and_one_more_is_not():
    """Before any answer the newest stamp is the start (newest_ns −1: none yet); the lead is 100 steps."""
    loop, _ = _loop([0.1])
    assert loop.newest_ns == -1
    loop.add_part(100 * DT_NS, "attitude", (0.0, 0.0, 0.0), 0.0)
    assert loop.counts["rejected_stamps"] == 0
    late, _ = _loop([0.1])
    late.add_part(101 * DT_NS, "attitude", (0.0, 0.0, 0.0), 0.0)
    assert late.counts["rejected_stamps"] == 1
    assert late.take_events() == [
        "rejected input: state/attitude: stamp 101 steps beyond the newest answered (at most 100)"]


def test_the_waiting_texts_name_every_part():
    loop, _ = _loop([0.1])
    loop.add_reference(0, 0.0)
    loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)
    loop.add_part(DT_NS, "fins", (0.0, 0.0, 0.0), 0.0)
    assert loop.waiting_for() == "a complete measurement set (state/attitude, state/fins never with one stamp)"
    assert loop.status()["reason"] == "waiting for a complete measurement set: state/attitude, state/fins"


def test_the_assembler_keeps_64_incomplete_sets_and_drops_the_oldest_beyond():
    asm = MeasurementAssembler(("attitude", "fins"))
    for s in range(64):
        asm.add(s, "attitude", (0.0, 0.0, 0.0))
    assert len(asm.pending) == 64
    asm.add(64, "attitude", (0.0, 0.0, 0.0))
    assert len(asm.pending) == 64 and min(asm.pending) == 1


def test_each_part_fills_its_own_measurements():
    parts = {"attitude": (0.1, 0.2, 0.3), "depth": (7.0, 8.0, 9.0), "fins": (0.4, 0.5, 0.6)}
    assert to_measurements(parts) == Measurements(0.1, 0.2, 0.3, 9.0, 0.4, 0.5)


def test_the_controller_sees_step_k_at_k_times_the_period():
    loop, ctrl = _loop([0.1])
    for k in range(5):
        loop.add_reference(k, 0.0)
    _set(loop, 3, 0.0, 0.0)
    assert ctrl.seen[0].k == 3 and ctrl.seen[0].t == pytest.approx(0.15)


@pytest.mark.parametrize("channel, part, values, plane", [
    ("depth", "depth", (0.0, 0.0, 9.75), "dive"), ("yaw", "attitude", (0.0, 0.0, 9.75), "steer")])
def test_the_true_state_reaches_the_controller_around_the_measured_start(channel, part, values, plane):
    """A set that waited for its window: the controller sees its true state, the output's position
    (ψ of steer, z of dive) less the datum 9.75, the other plane as measured."""
    ctrl = Scripted([0.1])
    loop = ControlLoop(ctrl, channel, DT, DT_NS, 0, strict=True, parts=(part, "true_state"), timeout=0.5,
                       start_datum=True)
    truth = (0.0, 0.0, 10.0, 0.0, 0.0, 10.0, 0.01, 0.02)
    assert loop.add_part(0, part, values, 0.0) + loop.add_part(0, "true_state", truth, 0.0) == []
    loop.add_reference(0, 0.0)
    ts = ctrl.seen[0].true_state
    other = "steer" if plane == "dive" else "dive"
    assert list(ts[plane]) == [0.0, 0.0, 0.25] and list(ts[other]) == [0.0, 0.0, 10.0]
    assert list(ts["fins"]) == [0.01, 0.02]
    assert ctrl.seen[0].meas.output(channel) == 0.0


def test_a_deviation_reference_reports_the_window_start_plus_the_datum():
    ctrl = Scripted([0.1])
    loop = ControlLoop(ctrl, "depth", DT, DT_NS, 1, strict=True, parts=("depth",), timeout=0.5, start_datum=True)
    loop.add_reference(0, 0.25)
    loop.add_reference(1, 0.5)
    (a,) = loop.add_part(0, "depth", (0.0, 0.0, 10.0), 0.0)
    assert a.status["ref"] == 10.25 and a.status["datum"] == 10.0


def test_a_shaped_loop_reports_the_commanded_sample_of_its_step():
    ctrl = Scripted([0.1])
    loop = ControlLoop(ctrl, "yaw", DT, DT_NS, 1, strict=True, parts=("attitude",), timeout=0.5,
                       governor=Governor(0.1, 0.1, DT, angular=True))
    loop.add_reference(0, 0.3)
    loop.add_reference(1, 0.6)
    (a,) = loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)
    assert a.status["ref_cmd"] == 0.3


def _vehicle(strict=False, yaw_parts=("attitude",), depth_parts=("depth",), timeout=0.5):
    """A vehicle loop of two scripted channels: yaw commands 0.1 rad of rudder, depth 0.2 of stern."""
    return VehicleLoop({
        "yaw": ControlLoop(Scripted([0.1] * 50), "yaw", DT, DT_NS, 0, strict=strict, parts=yaw_parts, timeout=timeout),
        "depth": ControlLoop(Scripted([0.2] * 50), "depth", DT, DT_NS, 0, strict=strict, parts=depth_parts,
                             timeout=timeout)})


def test_the_vehicle_status_is_the_worst_channels_with_each_channels_keys_prefixed():
    veh = _vehicle()
    for k in range(20):
        veh.add_reference(k, 0.0, "yaw")
        veh.add_reference(k, 0.0, "depth")
    assert veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0) == []
    (a,) = veh.add_part(0, "depth", (0.0, 0.0, 1.0), 0.0)
    assert a.fins == (0.1, 0.2) and (a.status["mode"], a.status["state"], a.status["reason"]) == ("running",
                                                                                                 "running", "")
    assert a.status["yaw.u"] == 0.1 and a.status["depth.u"] == 0.2
    assert not {f"{ch}.{k}" for ch in ("yaw", "depth") for k in ("mode", "state", "reason")} & set(a.status)
    assert veh.poll(0.1) == []  # running: no hold
    veh.note_publishers(["/auv/rogue", "/auv/joystick"])
    st = veh.status()
    assert (st["state"], st["reason"], st["yaw.foreign_publishers"]) == ("degraded", f"yaw: {ROGUE}", 2.0)
    for k in range(1, 12):  # yaw keeps measuring, depth is silent
        veh.add_part(k * DT_NS, "attitude", (0.0, 0.0, 0.0), k * DT)
    (hold,) = veh.poll(0.56)
    assert hold.stamp_ns is None and hold.fins == (0.1, 0.0)  # yaw's rudder, the depth channel's neutral stern
    assert (hold.status["mode"], hold.status["state"]) == ("measurement-timeout", "fault")
    assert hold.status["reason"] == f"yaw: {ROGUE}; depth: no valid measurement for 0.5 s: fins neutral"


def test_a_vehicle_answers_a_resent_set_once():
    veh = _vehicle(depth_parts=("attitude", "depth"))
    for ch in ("yaw", "depth"):
        veh.add_reference(0, 0.0, ch)
    veh.add_part(0, "depth", (0.0, 0.0, 1.0), 0.0)
    assert len(veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)) == 1
    assert len(veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)) == 1  # the resend
    assert veh.loops["yaw"].counts["repeated"] == 1 and veh.loops["depth"].counts["repeated"] == 1


def test_a_vehicle_passes_the_window_clock_frame_and_receiver_clock_to_its_channels():
    veh = _vehicle(strict=True)
    veh.add_reference(0, 0.0, "yaw")
    veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)
    assert veh.add_part(0, "depth", (0.0, 0.0, 1.0), 0.0) == []  # depth waits for its window
    (a,) = veh.add_reference(0, 0.0, "depth")
    assert a.stamp_ns == 0 and a.fins == (0.1, 0.2)
    lead = veh.loops["yaw"].ref_lead
    veh.add_reference(lead + 5, 0.0, "yaw", clock_k=5)
    assert veh.loops["yaw"].counts["rejected_references"] == 0
    veh.add_part(DT_NS, "attitude", (0.0, 0.0, 0.0), 0.0, frame="map")
    assert veh.loops["yaw"].counts["rejected_frames"] == 1
    veh.add_part(2 * 10**9, "attitude", (0.0, 0.0, 0.0), 0.0, clock_ns=0)  # 2 s ahead: 40 steps, a lockstep lead
    assert veh.loops["yaw"].counts["rejected_stamps"] == 1


SCN = {"name": "core", "channel": "yaw", "controller": {"kind": "pid-tuned"}, "duration": 10.0,
       "reference": {"kind": "step", "amplitude": 0.1}}


def test_the_scenarios_controller_is_built_on_the_design_model_and_the_plant_step():
    """The PID's limit is the design model's fins (0.2 rad), not the vehicle's 25°; the oracle
    composes 0.05 / 0.025 = 2 plant steps per control step."""
    pid = make_scenario_controller(scenario_from_dict(
        {**SCN, "vehicle": {"set": "paper", "design_overrides": {"fins": {"max_angle": 0.2}}}}))
    assert pid.u_max == 0.2
    oracle = make_scenario_controller(scenario_from_dict(
        {**SCN, "controller": {"kind": "oracle"}, "sample_times": {"plant": 0.025, "control": 0.05}}))
    assert oracle.substeps == 2


def test_the_governor_wraps_headings_only_and_the_gate_knows_the_sensor_noise():
    mission = {"kind": "mission", "legs": [[10.0, 0.5]]}
    assert make_governor(scenario_from_dict({**SCN, "reference": mission})).angular is True
    depth = {**SCN, "channel": "depth", "reference": {"kind": "mission", "legs": [[10.0, 5.0]]}}
    assert make_governor(scenario_from_dict(depth)).angular is False
    loop = make_loop(scenario_from_dict({**SCN, "disturbance": {"noise_yaw": 0.01}}), strict=False, timeout=0.5)
    assert loop.gate.limits["yaw"].noise == 0.01


def test_what_a_loop_that_cannot_be_built_says():
    rudder = scenario_from_dict({**SCN, "channel": "rudder"})
    msg = "fin_feedback: the rudder channel's output is the measured rudder; it needs state/fins"
    with pytest.raises(ScenarioError, match=f"^{msg}$"):
        make_fin_estimate(rudder, fin_feedback=False)
    vehicle = scenario_from_dict({"name": "veh", "channel": ["yaw", "depth"], "duration": 10.0,
                                  "reference": {"yaw": {"kind": "step", "amplitude": 0.1},
                                                "depth": {"kind": "step", "amplitude": 1.0}},
                                  "controller": {"yaw": {"kind": "pid-tuned"}, "depth": {"kind": "pid-tuned"}}})
    with pytest.raises(ValueError, match="^a vehicle-mode scenario builds its own controllers, one per channel$"):
        make_loop(vehicle, strict=False, timeout=0.5, controller=Scripted([0.1]))


def test_a_declared_fin_limit_passes_a_smaller_command_and_clamps_both_signs():
    loop, _ = _loop([0.1, -0.5, 0.5])
    for k in range(5):
        loop.add_reference(k, 0.0)
    loop.declare_fins(0.2, 0.2, 0.2)
    assert [_set(loop, k, 0.0, k * DT)[0].fins for k in range(3)] == [(0.0, 0.1), (0.0, -0.2), (0.0, 0.2)]


def test_a_vehicle_answers_a_set_once_its_waiting_channel_times_out():
    """Lockstep: depth answered stamp 0, yaw waits for its window; after the timeout yaw answers it with
    its last command (neutral) and the vehicle sends the joined answer, then the neutral hold."""
    veh = _vehicle(strict=True)
    veh.add_reference(0, 0.0, "depth")
    assert veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0) + veh.add_part(0, "depth", (0.0, 0.0, 1.0), 0.0) == []
    out = veh.poll(0.51)
    assert [(a.stamp_ns, a.fins) for a in out] == [(0, (0.0, 0.2)), (None, (0.0, 0.0))]


def test_make_loop_keeps_lockstep():
    loop = make_loop(scenario_from_dict(SCN), strict=True, timeout=0.5)
    assert loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0) + loop.add_part(0, "fins", (0.0, 0.0, 0.0), 0.0) == []
    assert loop.counts["missing_reference"] == 0  # waiting for its window, not answered without one


class _Adaptation:
    """A stand-in for the governor's adapting limits: records each step's inputs, asks for half the rate;
    ``changes``: whether it says so (a log line) on each step, ``governor``: whose velocity it checks."""

    def __init__(self, changes=(), governor=None, scale=0.5):
        self.calls, self.changes, self.governor, self.why = [], list(changes), governor, "fin saturated"
        self.directions, self.scale = [], scale

    def step(self, shaped, y, u, v, model_output):
        self.calls.append((shaped, y, u, model_output))
        self.directions.append((v, None if self.governor is None else self.governor.v))
        return self.scale

    def status(self):
        return {"governor_scale": 0.5}

    def changed(self):
        return self.changes.pop(0) if self.changes else False


def test_a_shaped_loop_adapts_on_its_shaped_reference_and_output_around_the_datum_and_keeps_the_true_state():
    """Depth from 10 m, commanded 12 m: at step 0 the governor starts on the measured 10 m (the datum) and
    takes one step of its 0.1 m/s² from rest, so the adaptation sees the shaped reference a·dt² = 0.00025
    around the datum (the window's next sample would be 0.00075), the output 0.0, the command 0.1 and the
    pitch 0.02;
    at step 1 the output 10.5 m is 0.5 around the datum. The controller sees the true state's z around
    the datum (10.25 → 0.25), the other plane as it is."""
    ctrl, ad = Scripted([0.1, -0.2]), _Adaptation(changes=[False, True])
    loop = ControlLoop(ctrl, "depth", DT, DT_NS, 1, strict=True, parts=("attitude", "depth", "true_state"),
                       timeout=0.5, governor=Governor(0.1, 0.1, DT, angular=False), adaptation=ad)
    for k in range(3):
        loop.add_reference(k, 12.0)
    truth = (0.0, 0.0, 3.0, 0.0, 0.0, 10.25, 0.0, 0.0)
    for k, z in ((0, 10.0), (1, 10.5)):
        loop.add_part(k * DT_NS, "attitude", (0.0, 0.02, 0.0), k * DT)
        loop.add_part(k * DT_NS, "true_state", truth, k * DT)
        (a,) = loop.add_part(k * DT_NS, "depth", (0.0, 0.0, z), k * DT)
    assert ad.calls[0][0] == pytest.approx(0.00025, abs=1e-12) and ad.calls[0][1:] == (0.0, 0.1, 0.02)
    assert ad.calls[1][1:] == (0.5, -0.2, 0.02) and 0.0 < ad.calls[1][0] < 2.0
    assert loop.governor.scale == 0.5 and a.status["governor_scale"] == 0.5
    assert loop.events[-1] == "governor: depth rate 0.05 m/s (50 % of the design's 0.1 m/s): fin saturated"
    ts = ctrl.seen[0].true_state
    assert list(ts["dive"]) == [0.0, 0.0, 0.25] and list(ts["steer"]) == [0.0, 0.0, 3.0]


def test_a_heading_loop_adapts_on_the_heading_and_the_governors_motion_and_logs_the_rate_in_degrees():
    """On yaw the adaptation's model output is the measured heading around the datum (0.3 then 0.4 rad
    measured: 0.0 then 0.1; the pitch 0.02 rad), its direction the governor's velocity when it shapes;
    the rate it lowers is logged in °/s: the design's 0.1 rad/s is 5.73 °/s, 60 % of it 3.44 °/s."""
    ctrl = Scripted([0.1, -0.2])
    gov = Governor(0.1, 0.05, DT, angular=True)
    ad = _Adaptation(changes=[False, True], governor=gov, scale=0.6)
    loop = ControlLoop(ctrl, "yaw", DT, DT_NS, 1, strict=True, parts=("attitude",), timeout=0.5,
                       governor=gov, adaptation=ad)
    for k in range(3):
        loop.add_reference(k, 1.0)
    for k, psi in enumerate((0.3, 0.4)):
        loop.add_part(k * DT_NS, "attitude", (0.0, 0.02, psi), k * DT)
    assert [c[3] for c in ad.calls] == pytest.approx([0.0, 0.1], abs=1e-12)
    assert all(v == now and isinstance(v, float) for v, now in ad.directions) and ad.directions[-1][0] > 0.0
    assert loop.events == ["governor: yaw rate 3.44 °/s (60 % of the design's 5.73 °/s): fin saturated"]


def test_an_adaptation_without_a_governor_is_dropped():
    ctrl, ad = Scripted([0.1]), _Adaptation()
    loop = ControlLoop(ctrl, "depth", DT, DT_NS, 0, strict=True, parts=("depth",), timeout=0.5, adaptation=ad)
    loop.add_reference(0, 1.0)
    (a,) = loop.add_part(0, "depth", (0.0, 0.0, 1.0), 0.0)
    assert loop.adaptation is None and ad.calls == [] and "governor_scale" not in a.status


def test_a_vehicle_loop_waits_for_each_channels_missing_topic_once_and_passes_on_its_peer_and_deadline_checks():
    """The node asks the vehicle loop what it waits for, whether the driver is gone, how long an
    answer took and what degrades it; each goes to (or is gathered from) its channels."""
    veh = _vehicle(yaw_parts=("attitude",), depth_parts=("attitude", "depth"))
    assert veh.waiting_for() == "reference/yaw; reference/depth"
    veh.add_reference(0, 0.0, "yaw")
    veh.add_reference(0, 0.0, "depth")
    assert veh.waiting_for() == "state/attitude; state/attitude, state/depth"
    assert not veh.peer_lost(100.0, 0.5)  # nothing valid came yet: not lost, waiting
    veh.add_part(0, "attitude", (0.0, 0.0, 0.0), 1.0)  # the yaw channel's set is complete at 1.0 s
    assert veh.waiting_for() == "state/depth"
    assert not veh.peer_lost(1.5, 0.5) and veh.peer_lost(1.6, 0.5)
    veh.add_part(0, "depth", (0.0, 0.0, 1.0), 1.0)
    assert veh.waiting_for() is None
    yaw = veh.loops["yaw"]
    veh.note_compute(DT)
    assert yaw.counts["deadline_overruns"] == 0
    veh.note_compute(DT * 1.01)
    assert yaw.counts["deadline_overruns"] == 1 and veh.loops["depth"].counts["deadline_overruns"] == 0
    veh.warn("qos", "a QoS mismatch")
    veh.warn("qos", "said again")
    assert yaw.warnings == {"qos": "a QoS mismatch"} and yaw.take_events().count("degraded: a QoS mismatch") == 1
