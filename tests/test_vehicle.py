"""Fin servos, disturbances and the vehicle: limits, statistics, determinism, divergence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_plant_sim.disturbance import DisturbanceConfig, GaussMarkov
from auv_plant_sim.servo import FinServos
from auv_plant_sim.vehicle import DIVERGENCE_LIMITS, Vehicle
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


STATE_NAMES = ("v", "r", "psi", "q", "theta", "z")


def test_the_initial_state_is_set_by_name_and_restored_by_reset():
    """Each name lands in its own place of x = [v, r, ψ, q, θ, z], and in true_state's planes."""
    start = dict(zip(STATE_NAMES, (0.1, -0.02, 0.3, 0.004, -0.05, 2.0), strict=True))
    v = Vehicle(load_params("paper"), initial=start)
    assert v.x.tolist() == [0.1, -0.02, 0.3, 0.004, -0.05, 2.0]
    assert (v.t, v.k, v.north, v.east) == (0.0, 0, 0.0, 0.0)
    assert v.diverged("yaw") is False and v.diverged("pitch") is False
    ts = v.true_state()
    assert ts["steer"].tolist() == [0.1, -0.02, 0.3] and ts["dive"].tolist() == [0.004, -0.05, 2.0]
    assert ts["fins"].tolist() == [0.0, 0.0] and v.fins.shape == (2,)
    for _ in range(20):
        v.step((0.1, 0.1))
    assert v.t > 0 and v.north > 0
    v.reset()
    assert v.x.tolist() == [0.1, -0.02, 0.3, 0.004, -0.05, 2.0]
    assert (v.t, v.k, v.north, v.east) == (0.0, 0, 0.0, 0.0) and v.fins.tolist() == [0.0, 0.0]


def test_the_default_seed_is_zero_and_a_bad_dt_is_refused():
    cfg = DisturbanceConfig(yaw_moment_sigma=10, noise_yaw=0.01)
    a, b = Vehicle(load_params("paper"), cfg), Vehicle(load_params("paper"), cfg, seed=0)
    for _ in range(50):
        a.step((0.01, 0.0))
        b.step((0.01, 0.0))
    assert a.measure() == b.measure()
    for dt in (0.0, -0.01, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"plant dt must be > 0 s"):
            Vehicle(load_params("paper"), dt=dt)


def test_readings_add_the_noise_draw_to_the_true_values():
    v = _moved_vehicle()
    v.dist.sensor_noise = lambda: np.array([0.01, 0.02, 0.03, 0.004, 0.005])
    m = v.measure()
    x, fins = v.x, v.fins
    assert m["yaw"] == pytest.approx(x[2] + 0.01, abs=1e-15) and m["pitch"] == pytest.approx(x[4] + 0.02, abs=1e-15)
    assert m["depth"] == pytest.approx(x[5] + 0.03, abs=1e-15)
    assert m["rudder"] == pytest.approx(fins[0] + 0.004, abs=1e-15)
    assert m["stern"] == pytest.approx(fins[1] + 0.005, abs=1e-15)


@pytest.mark.parametrize("psi", [0.0, 0.6, 2.0, -2.8])
def test_one_step_over_ground_is_the_body_velocity_rotated_by_the_heading(psi):
    """ṅ, ė = R(ψ)·(u₀, v): speed √(u₀² + v²) on the course ψ + atan2(v, u₀) (Fossen's kinematics,
    at the start-of-step state), plus the current's own drift."""
    p = load_params("paper")
    v0 = 0.3
    veh = Vehicle(p, initial={"psi": psi, "v": v0}, dt=0.01)
    veh.step((0.0, 0.0))
    speed, course = math.hypot(p["u0"], v0), psi + math.atan2(v0, p["u0"])
    assert veh.north == pytest.approx(0.01 * speed * math.cos(course), abs=1e-15)
    assert veh.east == pytest.approx(0.01 * speed * math.sin(course), abs=1e-15)


def test_a_diverged_dive_plane_is_frozen_and_steering_runs_on():
    """q past 3 rad/s: the dive plane stops where it was; the (decoupled) steering plane is
    exactly that of a vehicle whose dive plane is still."""
    dive0 = {"q": 3.5, "theta": 0.2, "z": 4.0}
    frozen = Vehicle(load_params("paper"), initial=dive0)
    calm = Vehicle(load_params("paper"))
    for k in range(200):
        cmd = (0.05 * math.sin(k / 20), 0.1)
        frozen.step(cmd)
        calm.step(cmd)
    assert frozen.diverged("pitch") and frozen.diverged("depth") and not frozen.diverged("yaw")
    assert frozen.x[3:].tolist() == [3.5, 0.2, 4.0]
    np.testing.assert_array_equal(frozen.x[:3], calm.x[:3])
    assert np.abs(calm.x[:3]).max() > 1e-3


@pytest.mark.parametrize("index", range(6))
def test_divergence_limits_are_inclusive_and_per_plane(index):
    """Exactly at a limit is still in range; the next float past it, or NaN, is diverged."""
    name = STATE_NAMES[index]
    for value, diverged in ((DIVERGENCE_LIMITS.get(name, 1e6), False),
                            (math.nextafter(DIVERGENCE_LIMITS.get(name, math.inf), math.inf), True),
                            (math.nan, True)):
        v = Vehicle(load_params("paper"))
        x = np.zeros(6)
        x[index] = value
        v._check_divergence(x)
        steer = index < 3
        assert (v.steer_diverged, v.dive_diverged) == ((diverged, False) if steer else (False, diverged)), value


def test_disturbance_moments_and_vertical_current_drive_the_model_inputs():
    """A constant yaw moment N, pitch moment M and vertical current w_c (played in place of
    the random processes): the states are python-control's forced response of the models' E columns."""
    import control

    from auv_vehicles.models import dive_model, steering_model

    p = load_params("paper")
    veh = Vehicle(p, dt=0.01)
    levels = {"yaw_moment": 20.0, "pitch_moment": -30.0, "vertical": 0.05}
    for name, level in levels.items():
        setattr(veh.dist, name, _Constant(level))
    n = 300
    states = [veh.x.copy()]
    for _ in range(n):
        veh.step((0.0, 0.0))
        states.append(veh.x.copy())
    states = np.array(states)
    T = np.arange(n + 1) * 0.01
    for model, cols, w in ((steering_model(p), slice(0, 3), [0.0, 20.0]), (dive_model(p), slice(3, 6), [-30.0, 0.05])):
        sysd = control.c2d(control.ss(model.A, model.E, np.eye(3), np.zeros((3, 2))), 0.01, "zoh")
        resp = control.forced_response(sysd, T=T, U=np.tile(np.array(w)[:, None], n + 1), X0=np.zeros(3))
        np.testing.assert_allclose(states[:, cols], resp.states.T, rtol=1e-8, atol=1e-12)
    assert states[-1, 1] > 0 and states[-1, 3] < 0 and states[-1, 5] > 0  # N > 0 turns to starboard


class _Constant:
    def __init__(self, value: float) -> None:
        self.value = value

    def next(self) -> float:
        return self.value
