"""The reference governor and the vehicle capacity it takes its limits from.

Checked against closed forms (the trapezoidal rate profile's arrival time) and against
python-control (the steady turn and pitch per unit fin as the models' DC gains), not
against the code's own formulas.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_rnf_controller.base import wrap_angle as wrap
from auv_rnf_controller.governor import Governor
from auv_vehicles.capacity import FIN_SHARE, PITCH_MAX, capacity
from auv_vehicles.models import dive_model, steering_model
from auv_vehicles.params import load_params

DT = 0.05


def shaped(gov: Governor, target: float, steps: int, preview: int = 0) -> np.ndarray:
    return np.array([gov.window(k, [target] * (preview + 1))[0] for k in range(steps)])


def test_a_step_follows_the_trapezoid_and_arrives_without_overshoot():
    rate, accel, size = 0.1, 0.02, 1.0
    gov = Governor(rate, accel, DT, angular=False)
    gov.start(0, 0.0)
    s = shaped(gov, size, 2000)
    v = np.diff(np.concatenate([[0.0], s])) / DT
    assert np.max(np.abs(v)) <= rate + 1e-12
    assert np.max(np.abs(np.diff(v))) <= accel * DT + 1e-12
    assert s.max() <= size + accel * DT**2 and abs(s[-1] - size) < 1e-9
    arrival = DT * (np.argmax(np.abs(s - size) < 1e-6) + 1)
    closed_form = size / rate + rate / accel  # accelerate, cruise at the rate limit, brake
    assert arrival == pytest.approx(closed_form, abs=0.3)


def test_a_short_step_is_a_triangle_that_never_reaches_the_rate_limit():
    rate, accel, size = 1.0, 0.1, 0.4  # size < rate²/accel: no cruise
    gov = Governor(rate, accel, DT, angular=False)
    gov.start(0, 0.0)
    s = shaped(gov, size, 1000)
    v = np.diff(np.concatenate([[0.0], s])) / DT
    assert v.max() == pytest.approx(math.sqrt(accel * size), rel=0.05)
    arrival = DT * (np.argmax(np.abs(s - size) < 1e-6) + 1)
    assert arrival == pytest.approx(2 * math.sqrt(size / accel), abs=0.3)


def test_headings_take_the_short_way_round_and_stay_continuous():
    gov = Governor(0.2, 0.1, DT, angular=True)
    gov.start(0, math.radians(170.0))
    s = shaped(gov, math.radians(-170.0), 400)
    assert np.all(np.diff(s) >= -0.1 * DT**2)  # turning to starboard, through 180°
    assert s[-1] == pytest.approx(math.radians(190.0), abs=1e-9)
    assert wrap(s[-1]) == pytest.approx(math.radians(-170.0), abs=1e-9)


def test_a_window_is_the_same_whenever_it_is_asked_for():
    a, b = Governor(0.1, 0.05, DT, angular=False), Governor(0.1, 0.05, DT, angular=False)
    a.start(0, 2.0)
    b.start(0, 2.0)
    cmds = [5.0] * 40 + [1.0] * 80
    full = [a.window(k, cmds[k:k + 11])[0] for k in range(100)]
    late = b.window(0, cmds[0:11])
    for k in range(1, 100):
        late = b.window(k, cmds[k:k + 11])
        assert late[0] == full[k]
    assert late == [a.window(99, cmds[99:110])[i] for i in range(11)]


@settings(max_examples=40, deadline=None)
@given(start=st.floats(-50, 50), target=st.floats(-50, 50), rate=st.floats(0.01, 2.0), accel=st.floats(0.005, 1.0))
def test_the_shaped_reference_never_leaves_the_segment_between_start_and_target(start, target, rate, accel):
    gov = Governor(rate, accel, DT, angular=False)
    gov.start(0, start)
    s = shaped(gov, target, 300)
    lo, hi = min(start, target), max(start, target)
    slack = accel * DT * DT + 1e-9
    assert np.all(s >= lo - slack) and np.all(s <= hi + slack)


@pytest.mark.parametrize("bad", [(0.0, 1.0, DT), (1.0, -1.0, DT), (1.0, 1.0, 0.0), (math.inf, 1.0, DT)])
def test_bad_limits_are_refused(bad):
    with pytest.raises(ValueError, match="governor limits"):
        Governor(*bad, angular=False)


def test_a_window_before_start_is_an_error():
    with pytest.raises(RuntimeError, match=r"^the governor has not started: call start\(k, y0\) first$"):
        Governor(0.1, 0.1, DT, angular=False).window(0, [1.0])


@pytest.mark.parametrize("name", ["paper", "remus100"])
def test_capacity_is_the_steady_turn_and_pitch_on_half_the_fins(name):
    p = load_params(name)
    cap = capacity(p)
    steer = steering_model(p)
    sway_yaw = control.ss(steer.A[:2, :2], steer.B[:2].reshape(2, 1), [[0.0, 1.0]], [[0.0]])
    turn_per_rad = abs(float(control.dcgain(sway_yaw)))
    assert cap.turn_rate == pytest.approx(turn_per_rad * FIN_SHARE * p.fins.max_angle, rel=1e-9)
    dive = dive_model(p)
    pitch_plane = control.ss(dive.A[:2, :2], dive.B[:2].reshape(2, 1), [[0.0, 1.0]], [[0.0]])
    pitch = min(abs(float(control.dcgain(pitch_plane))) * FIN_SHARE * p.fins.max_angle, PITCH_MAX)
    assert cap.depth_rate == pytest.approx(p["u0"] * pitch, rel=1e-9)
    slowest = 1.0 / min(abs(pole.real) for pole in control.poles(sway_yaw))
    assert cap.turn_accel == pytest.approx(cap.turn_rate / (2 * slowest), rel=1e-9)
    assert cap.limits("yaw") == (cap.turn_rate, cap.turn_accel)
    with pytest.raises(ValueError, match="only yaw and depth"):
        cap.limits("pitch")


def test_capacity_numbers_for_the_paper_vehicle_are_what_docs_say():
    cap = capacity(load_params("paper"))
    assert math.degrees(cap.turn_rate) == pytest.approx(4.07, abs=0.01)
    assert cap.depth_rate == pytest.approx(0.451, abs=0.001)


# A hand-worked profile (accel 1, dt 2: one step changes the speed by s = accel·dt = 2). From
# speed v, braking by s a step stops within v·dt + (v − s)·dt + … = v(v + s)/(2·accel); so from
# rest to 24: speed 2 (x 4), 4 (x 12), hold 4, since from 6 the brakes need 24 more (x 20),
# 2 (x 24), stop. Distance 4 + 8 + 8 + 4 = 24, and from 4 at x 12 braking needs 4·6/2 = 12.
HAND_PATH = [4.0, 12.0, 20.0, 24.0, 24.0, 24.0]


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_hand_worked_profile_from_rest(sign):
    gov = Governor(10.0, 1.0, 2.0, angular=False)
    gov.start(0, 0.0)
    s = [gov.window(k, [sign * 24.0])[0] for k in range(6)]
    assert s == [sign * x for x in HAND_PATH]
    assert gov.v == 0.0


def test_the_hand_worked_profile_down_and_with_a_preview():
    gov = Governor(10.0, 1.0, 2.0, angular=False)
    gov.start(3, 24.0)
    assert gov.window(3, [0.0, 0.0, 0.0]) == [24.0 - x for x in HAND_PATH[:3]]
    assert gov.window(4, [0.0, 0.0, 0.0]) == [24.0 - x for x in HAND_PATH[1:4]]
    assert sorted(gov.values) == [4, 5, 6]  # only the window asked for is kept


def test_the_rate_limit_caps_the_hand_worked_profile():
    gov = Governor(3.0, 1.0, 2.0, angular=False)  # speed 2, then 3 (not 4), ...
    gov.start(0, 0.0)
    assert [gov.window(k, [24.0])[0] for k in range(2)] == [4.0, 10.0]


def test_the_last_sample_of_a_window_is_the_one_commanded_there():
    gov = Governor(10.0, 1.0, 2.0, angular=False)
    gov.start(0, 0.0)
    assert gov.window(0, [0.0, 24.0]) == [0.0, 4.0]


def test_skipped_steps_hold_the_first_command_of_the_next_window():
    a, b = Governor(10.0, 1.0, 2.0, angular=False), Governor(10.0, 1.0, 2.0, angular=False)
    a.start(0, 0.0)
    b.start(0, 0.0)
    assert a.window(0, [0.0]) == [0.0]
    late = a.window(3, [24.0, -24.0])  # steps 1 and 2 were never asked for: they track 24
    assert b.window(0, [0.0]) == [0.0]
    assert [b.window(k, [24.0])[0] for k in (1, 2, 3)] == HAND_PATH[:3]
    assert late == [20.0, 24.0]  # then −24 commanded: from speed 4 the most it can do is slow to 2


def test_a_zero_acceleration_is_refused():
    with pytest.raises(ValueError, match="governor limits"):
        Governor(1.0, 0.0, DT, angular=False)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_lowered_governor_speeds_up_at_its_lowered_acceleration_and_slows_down_at_the_designs(sign):
    # The hand-worked limits above (rate 10, accel 1, dt 2: the speed changes by 2 a step). Lowered
    # to 50 % from rest: speed 1 (x 2), 2 (x 6), 3 (x 12), the lowered acceleration's steps.
    fresh = Governor(10.0, 1.0, 2.0, angular=False)
    assert (fresh.scale, fresh.rate, fresh.accel) == (1.0, 10.0, 1.0)  # the design's until scaled
    fresh.start(0, 0.0)
    fresh.scale_to(0.5)
    assert (fresh.scale, fresh.rate, fresh.accel) == (0.5, 5.0, 0.5)
    assert [fresh.window(k, [sign * 100.0])[0] for k in range(3)] == [sign * x for x in (2.0, 6.0, 12.0)]
    # At the design's limits to a far target: speed 2, 4, 6, 8, 10, 10 (x 4 … 80). Lowered to 20 %
    # (rate 2, speed change 0.4 a step when speeding up) it slows down at the design's 2 a step:
    # speed 8 (x 96), 6 (x 108), 4 (x 116), 2 (x 120), then holds the lowered rate (x 124).
    gov = Governor(10.0, 1.0, 2.0, angular=False)
    gov.start(0, 0.0)
    path = [gov.window(k, [sign * 1000.0])[0] for k in range(6)]
    assert path == [sign * x for x in (4.0, 12.0, 24.0, 40.0, 60.0, 80.0)] and gov.v == sign * 10.0
    gov.scale_to(0.2)
    assert [gov.window(k, [sign * 1000.0])[0] for k in range(6, 11)] == \
        [sign * x for x in (96.0, 108.0, 116.0, 120.0, 124.0)]


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_lowered_governor_slows_down_at_the_designs_acceleration_from_a_speed_below_one(sign):
    """Rate 0.8, accel 0.2, dt 1, worked by hand: from rest to a far target the speed is 0.2, 0.4, 0.6,
    0.8 (x 0.2, 0.6, 1.2, 2.0). Lowered to 25 % (rate 0.2, accel 0.05) it slows at the design's 0.2 a
    step, whatever the speed's size: 0.6 (x 2.6), 0.4 (x 3.0), 0.2 (x 3.2), then holds 0.2 (x 3.4)."""
    gov = Governor(0.8, 0.2, 1.0, angular=False)
    gov.start(0, 0.0)
    path = [gov.window(k, [sign * 1000.0])[0] for k in range(4)]
    assert path == pytest.approx([sign * x for x in (0.2, 0.6, 1.2, 2.0)], abs=1e-12)
    gov.scale_to(0.25)
    assert [gov.window(k, [sign * 1000.0])[0] for k in range(4, 8)] == \
        pytest.approx([sign * x for x in (2.6, 3.0, 3.2, 3.4)], abs=1e-12)


def test_the_scale_is_in_zero_to_one_both_edges_by_hand():
    gov = Governor(10.0, 1.0, 2.0, angular=False)
    gov.scale_to(1.0)
    assert (gov.rate, gov.accel) == (10.0, 1.0)
    for bad in (0.0, -0.5, 1.0000001, 1.5, 2.5):
        with pytest.raises(ValueError, match=r"^governor scale must be in \(0, 1\], got "):
            gov.scale_to(bad)
