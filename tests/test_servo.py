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
