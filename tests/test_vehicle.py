"""Fin servos, disturbances and the vehicle: limits, statistics, determinism, divergence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_plant_sim.disturbance import DisturbanceConfig, GaussMarkov
from auv_plant_sim.servo import FinServos
from auv_plant_sim.vehicle import Vehicle
from auv_vehicles.params import FinLimits, load_params

LIM = FinLimits(max_angle=math.radians(25), max_rate=math.radians(30), time_constant=0.1)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=60),
       st.sampled_from([0.005, 0.01, 0.05, 0.1]))
def test_fins_never_pass_angle_or_rate_limits(commands, h):
    servo = FinServos(LIM, 2)
    prev = servo.angle.copy()
    for c in commands:
        angle = servo.step(np.array(c), h).copy()
        assert np.all(np.abs(angle) <= LIM.max_angle + 1e-15)
        assert np.all(np.abs(angle - prev) <= LIM.max_rate * h + 1e-15)
        prev = angle


def test_servo_first_order_lag_when_unsaturated():
    slow = FinLimits(max_angle=1.0, max_rate=100.0, time_constant=0.1)
    servo = FinServos(slow, 1)
    for _ in range(10):
        servo.step(np.array([0.01]), 0.01)
    assert abs(servo.angle[0] - 0.01 * (1 - math.exp(-1.0))) < 1e-15


def test_gauss_markov_stationary_variance_and_correlation():
    rng = np.random.default_rng(7)
    gm = GaussMarkov(sigma=2.0, tau=1.0, h=0.1, rng=rng)
    x = np.array([gm.next() for _ in range(200_000)])
    assert abs(x.std() - 2.0) / 2.0 < 0.03
    lag = 10  # one tau
    rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert abs(rho - math.exp(-1.0)) < 0.03


def test_vehicle_is_seeded():
    cfg = DisturbanceConfig(yaw_moment_sigma=10, pitch_moment_sigma=10, current_speed=0.3,
                            current_speed_sigma=0.1, current_direction_sigma=0.3, noise_yaw=0.01)

    def trace(seed):
        v = Vehicle(load_params("paper"), cfg, seed=seed)
        out = []
        for k in range(500):
            v.step((0.05 * math.sin(k / 50), -0.02))
            out.append(v.measure()["yaw"])
        return np.array(out)

    np.testing.assert_array_equal(trace(3), trace(3))
    assert not np.array_equal(trace(3), trace(4))


def test_uncontrolled_yaw_diverges_and_dive_plane_settles():
    v = Vehicle(load_params("paper"), DisturbanceConfig(yaw_moment_sigma=10), seed=1)
    for _ in range(20_000):
        v.step((0.0, 0.0))
    assert v.diverged("yaw")
    assert not v.diverged("pitch")


def test_non_finite_commands_never_reach_the_fins():
    v = Vehicle(load_params("paper"), seed=0)
    for _ in range(50):
        v.step((0.1, 0.1))
    before = v.fins.copy()
    v.step((math.nan, math.inf))
    assert v.rejected_commands == 1
    assert np.all(np.isfinite(v.fins))
    assert np.all(np.abs(v.fins - before) <= LIM.max_rate * v.dt + 1e-12)


def test_disturbance_config_errors_name_the_key():
    import pytest

    with pytest.raises(ValueError, match="yaw_moment_sigm"):
        DisturbanceConfig.from_dict({"yaw_moment_sigm": 1})
    with pytest.raises(ValueError, match="yaw_moment_tau"):
        DisturbanceConfig.from_dict({"yaw_moment_tau": 0})


def _moved_vehicle(dist: DisturbanceConfig | None = None) -> Vehicle:
    v = Vehicle(load_params("paper"), dist, seed=4, initial={"v": 0.01, "r": 0.02, "psi": 0.03, "q": 0.004,
                                                              "theta": 0.05, "z": 0.6})
    for _ in range(30):
        v.step((0.05, -0.04))
    return v


def test_each_reading_is_its_own_state_without_noise():
    v = _moved_vehicle()
    m = v.measure()
    x, fins = v.x, v.fins
    assert (m["yaw"], m["pitch"], m["depth"], m["roll"]) == (x[2], x[4], x[5], 0.0)
    assert (m["rudder"], m["stern"]) == (fins[0], fins[1]) and fins[0] > 0 > fins[1]
    assert (m["north"], m["east"]) == (v.north, v.east) and v.north > 0
    assert v.k == 30 and v.t == 30 * v.dt


def test_each_reading_carries_its_own_noise_level():
    levels = {"yaw": 0.001, "pitch": 0.003, "depth": 0.05, "rudder": 0.0004, "stern": 0.0004}
    v = Vehicle(load_params("paper"), DisturbanceConfig(noise_yaw=0.001, noise_pitch=0.003, noise_depth=0.05,
                                                        noise_fins=0.0004), seed=2)
    samples = {k: [] for k in levels}
    for _ in range(4000):
        m = v.measure()
        for k in levels:
            samples[k].append(m[k])
    for k, sigma in levels.items():
        assert np.std(samples[k]) == pytest.approx(sigma, rel=0.08), k
    assert abs(np.corrcoef(samples["rudder"], samples["stern"])[0, 1]) < 0.1


def test_divergence_is_per_plane_and_commands_are_counted():
    v = Vehicle(load_params("paper"), seed=1)
    for _ in range(3000):
        v.step((0.1, 0.0))
    assert v.diverged("yaw") and not v.diverged("pitch") and not v.diverged("depth") and not v.diverged("rudder")
    frozen = v.x[:3].copy()
    v.step((0.1, 0.0))
    np.testing.assert_array_equal(v.x[:3], frozen)
    w = Vehicle(load_params("paper"), seed=1)
    w.step((math.nan, 0.0))
    w.step((0.0, math.inf))
    w.step((0.01,))
    assert w.rejected_commands == 3 and np.all(w.fins == 0.0)
    w.step((0.01, 0.02))
    assert w.rejected_commands == 3 and w.fins[0] > 0 and w.fins[1] > 0
