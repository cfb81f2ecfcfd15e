"""Fin servo against closed forms: a small step follows the exact first-order lag
c·(1 − e^{−t/τ}); a large one moves at the rate limit; both signs saturate at ±max_angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_plant_sim.servo import FinServos
from auv_vehicles.params import FinLimits

LIM = FinLimits(max_angle=math.radians(25), max_rate=math.radians(30), time_constant=0.1)
H = 0.01


def _run(cmd: tuple[float, float], steps: int) -> np.ndarray:
    servo = FinServos(LIM, 2)
    out = []
    for _ in range(steps):
        out.append(servo.step(np.array(cmd), H).copy())
    return np.asarray(out)


@pytest.mark.parametrize("c", [0.002, -0.003])
def test_a_small_step_is_the_exact_first_order_lag(c):
    """Small enough that the lag's fastest change, c·h/τ, stays under the rate limit."""
    got = _run((c, -c), 50)
    k = np.arange(1, 51)
    want = c * (1.0 - np.exp(-k * H / LIM.time_constant))
    np.testing.assert_allclose(got[:, 0], want, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got[:, 1], -want, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_large_step_moves_at_the_rate_limit_and_stops_at_the_angle_limit(sign):
    got = _run((sign * 10.0, 0.0), 200)[:, 0]
    per_step = LIM.max_rate * H
    np.testing.assert_allclose(got[:20], sign * per_step * np.arange(1, 21), rtol=1e-12)
    assert got[-1] == pytest.approx(sign * LIM.max_angle, abs=1e-6)
    assert np.all(np.abs(got) <= LIM.max_angle) and np.all(np.abs(np.diff(got)) <= per_step * (1 + 1e-12))


def test_the_lag_factor_is_one_minus_e_to_minus_h_over_tau():
    servo = FinServos(LIM, 1)
    servo.step(np.array([0.001]), H)
    assert servo.angle[0] == pytest.approx(0.001 * (1.0 - math.exp(-H / LIM.time_constant)), rel=1e-12)
    servo.reset()
    assert servo.angle[0] == 0.0


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_command_beyond_the_limit_acts_as_the_limit(sign):
    """The command is clipped before the lag: 10 rad and max_angle give the same trajectory."""
    np.testing.assert_array_equal(_run((sign * 10.0, 0.0), 150), _run((sign * LIM.max_angle, 0.0), 150))


def test_the_lag_follows_a_changing_step_length():
    """Steps of 0.01 s and 0.03 s in turn still give c·(1 − e^{−t/τ}) at the summed time t."""
    servo = FinServos(LIM, 1)
    c, t = 0.002, 0.0
    for k in range(40):
        h = 0.01 if k % 2 == 0 else 0.03
        t += h
        servo.step(np.array([c]), h)
        assert servo.angle[0] == pytest.approx(c * (1.0 - math.exp(-t / LIM.time_constant)), rel=1e-12)


def test_two_fins_by_default():
    """The vehicle's rudder and stern planes: two angles, each moving on its own command."""
    servo = FinServos(LIM)
    got = servo.step(np.array([0.001, -0.002]), H)
    assert got.shape == (2,)
    lag = 1.0 - math.exp(-H / LIM.time_constant)
    np.testing.assert_allclose(got, [0.001 * lag, -0.002 * lag], rtol=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_angle_never_passes_the_limit_even_by_rounding(sign):
    """With h/τ = 100 the lag factor 1 − e^{−100} rounds to 1.0 and a huge rate limit never acts, so
    a fin at −(0.5 + 3·2⁻⁵²) commanded to 1.5 lands on a + (1.5 − a), which rounds to
    1.5 + 2⁻⁵² (1.5 − a = 2 + 3·2⁻⁵² rounds up to 2 + 2⁻⁵⁰): the final clip brings it back to 1.5."""
    lim = FinLimits(max_angle=1.5, max_rate=1e6, time_constant=1e-3)
    h = 0.1
    start = -sign * (0.5 + 3 * 2.0**-52)
    assert 1.0 - math.exp(-h / lim.time_constant) == 1.0
    assert start + (sign * 1.5 - start) == sign * (1.5 + 2.0**-52)  # the unclipped landing point
    servo = FinServos(lim, 1)
    servo.step(np.array([start]), h)
    assert servo.angle[0] == start  # a lag factor of 1: the fin reaches its command in one step
    servo.step(np.array([sign * 1.5]), h)
    assert servo.angle[0] == sign * 1.5


def test_the_default_is_the_two_fins_of_the_contract():
    """Rudder and stern planes (the contract's cmd/fins x and y): two fins unless told."""
    servos = FinServos(FinLimits(max_angle=0.4, max_rate=0.5, time_constant=0.1))
    assert servos.angle.shape == (2,) and servos.step((0.1, -0.1), 0.01).shape == (2,)
