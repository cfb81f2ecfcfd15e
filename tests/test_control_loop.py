"""The controller core's guards, step by step with a scripted controller (auv_rnf_controller.control_loop):
what a non-finite measurement, a non-finite controller output, a missing reference window and silent
measurements each do to the command, the counters, the status and the log, and when."""

from __future__ import annotations

import math

import pytest

from auv_graph.contract import NEUTRAL, step_ns
from auv_rnf_controller.base import ControlOutput
from auv_rnf_controller.control_loop import ControlLoop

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


def _loop(outputs, strict=True, timeout=0.5, preview=0):
    ctrl = Scripted(outputs)
    loop = ControlLoop(ctrl, "pitch", DT, DT_NS, preview, strict=strict, parts=("attitude", "fins"), timeout=timeout)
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
