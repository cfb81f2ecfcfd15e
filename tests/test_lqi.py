"""The LQI baseline against independent references: its gain is python-control's ``dlqr``
on the ZOH-discretised, integrator-augmented model, and on a held pitch its feedforward fin
is the one that balances the restoring moment, W (z_G − z_B) θ = M_δ δ (from the parameter
table, not from the code's matrices)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi
from auv_vehicles.models import dive_model
from auv_vehicles.params import load_params

DT = 0.05


def _pitch_design(p):
    """[q, θ, δ] with the fin servo as a first-order lag, built here from the dive model."""
    tau = p.fins.time_constant
    m = dive_model(p)
    A = np.zeros((3, 3))
    A[:2, :2] = m.A[:2, :2]
    A[:2, 2] = m.B[:2]
    A[2, 2] = -1.0 / tau
    B = np.array([[0.0], [0.0], [1.0 / tau]])
    return A, B


@pytest.mark.parametrize("name", ["paper", "remus100"])
def test_pitch_gain_is_python_controls_dlqr(name):
    p = load_params(name)
    A, B = _pitch_design(p)
    sysd = control.c2d(control.ss(A, B, np.eye(3), np.zeros((3, 1))), DT, "zoh")
    Aa = np.eye(4)
    Aa[:3, :3] = sysd.A
    Aa[3, 1] = -DT  # ∫(r − θ)
    Ba = np.vstack((sysd.B, [[0.0]]))
    w = DEFAULT_WEIGHTS["pitch"]
    Q = np.diag([w.q_rate, w.q_output, 0.0, w.q_integral])
    K, _, _ = control.dlqr(Aa, Ba, Q, np.array([[w.r_input]]))
    lqi = Lqi("pitch", p, DT, p.fins.max_angle)
    np.testing.assert_allclose(lqi.K, np.asarray(K).ravel(), rtol=1e-6, atol=1e-9)


def test_held_pitch_gets_the_fin_that_balances_the_restoring_moment():
    p = load_params("paper")
    theta = 0.05
    delta = p["W"] * (p["z_G"] - p["z_B"]) * theta / p["M_delta"]
    lqi = Lqi("pitch", p, DT, p.fins.max_angle)
    ts = {"steer": np.zeros(3), "dive": np.array([0.0, theta, 0.0]), "fins": np.array([0.0, delta])}
    obs = Observation(0, 0.0, theta, Measurements(pitch=theta), (theta,) * 3, ts)
    out = lqi.step(obs)
    assert out.u == pytest.approx(delta, rel=1e-9, abs=1e-12) and abs(delta) > 1e-4
    assert out.status["error"] == 0.0


def _design(p, channel: str):
    """[plant states…, δ] with the servo lag: yaw [v, r, ψ, δ], depth [q, θ, z, δ]."""
    from auv_vehicles.models import steering_model

    tau = p.fins.time_constant
    m = steering_model(p) if channel == "yaw" else dive_model(p)
    A = np.zeros((4, 4))
    A[:3, :3], A[:3, 3], A[3, 3] = m.A, m.B, -1.0 / tau
    return A, np.array([[0.0], [0.0], [0.0], [1.0 / tau]])


@pytest.mark.parametrize("channel, rate", [("yaw", 1), ("depth", 1)])
def test_yaw_and_depth_gains_are_python_controls_dlqr(channel, rate):
    p = load_params("paper")
    A, B = _design(p, channel)
    sysd = control.c2d(control.ss(A, B, np.eye(4), np.zeros((4, 1))), DT, "zoh")
    Aa = np.eye(5)
    Aa[:4, :4] = sysd.A
    Aa[4, 2] = -DT
    Ba = np.vstack((sysd.B, [[0.0]]))
    w = DEFAULT_WEIGHTS[channel]
    Q = np.zeros((5, 5))
    Q[2, 2], Q[rate, rate], Q[4, 4] = w.q_output, w.q_rate, w.q_integral
    K, _, _ = control.dlqr(Aa, Ba, Q, np.array([[w.r_input]]))
    np.testing.assert_allclose(Lqi(channel, p, DT, p.fins.max_angle).K, np.asarray(K).ravel(), rtol=1e-6, atol=1e-9)


def test_a_steady_turn_gets_fossens_steady_sway_and_rudder():
    """ν̇ = 0 in M ν̇ + N ν = b δ at yaw rate r: N [v, r] = b δ, solved for (v, δ) from the table."""
    p = load_params("paper")
    m, xg, u0, r = p["m"], p["x_G"], p["u0"], 0.02
    N = np.array([[-p["Y_v"], m * u0 - p["Y_r"]], [-p["N_v"], m * xg * u0 - p["N_r"]]])
    b = np.array([p["Y_delta"], p["N_delta"]])
    v, delta = np.linalg.solve(np.column_stack((N[:, 0], -b)), -N[:, 1] * r)
    lqi = Lqi("yaw", p, DT, p.fins.max_angle)
    xr = lqi._reference_state(Observation(0, 0.0, 0.1, Measurements(yaw=0.1), (0.1 + r * DT, 0.1 + 2 * r * DT)))
    assert xr[1] == pytest.approx(r) and xr[2] == 0.1
    assert xr[0] == pytest.approx(v, rel=1e-9) and xr[3] == pytest.approx(delta, rel=1e-9)


def test_a_steady_dive_gets_the_pitch_and_fin_that_hold_the_depth_rate():
    """ż = −u₀ θ: diving at ż_r needs θ = −ż_r/u₀, held by W (z_G − z_B) θ = M_δ δ."""
    p = load_params("paper")
    zdot = 0.1
    theta = -zdot / p["u0"]
    delta = p["W"] * (p["z_G"] - p["z_B"]) * theta / p["M_delta"]
    lqi = Lqi("depth", p, DT, p.fins.max_angle)
    xr = lqi._reference_state(Observation(0, 0.0, 5.0, Measurements(depth=5.0), (5.0 + zdot * DT, 5.0 + 2 * zdot * DT)))
    assert xr[0] == pytest.approx(0.0, abs=1e-12) and xr[1] == pytest.approx(theta, rel=1e-9)
    assert xr[2] == 5.0 and xr[3] == pytest.approx(delta, rel=1e-9)


def _dlqr_gain(A, B, out: int, rate: int | None, w) -> np.ndarray:
    """python-control's dlqr on the ZOH model augmented with ∫(r − y)."""
    n = A.shape[0]
    sysd = control.c2d(control.ss(A, B, np.eye(n), np.zeros((n, 1))), DT, "zoh")
    Aa = np.eye(n + 1)
    Aa[:n, :n] = sysd.A
    Aa[n, out] = -DT
    Q = np.zeros((n + 1, n + 1))
    Q[out, out], Q[n, n] = w.q_output, w.q_integral
    if rate is not None:
        Q[rate, rate] = w.q_rate
    K, _, _ = control.dlqr(Aa, np.vstack((sysd.B, [[0.0]])), Q, np.array([[w.r_input]]))
    return np.asarray(K).ravel()


def _moment_balance_fin(p, theta: float, q: float) -> float:
    """Fossen's pitch equation at q̇ = 0: (M_q − m x_G u₀) q − W (z_G − z_B) θ + M_δ δ = 0."""
    return (p["W"] * (p["z_G"] - p["z_B"]) * theta - (p["M_q"] - p["m"] * p["x_G"] * p["u0"]) * q) / p["M_delta"]


def _ts(dive=(0.0, 0.0, 0.0), steer=(0.0, 0.0, 0.0), fins=(0.0, 0.0)):
    return {"steer": np.array(steer, float), "dive": np.array(dive, float), "fins": np.array(fins, float)}


def test_the_rudder_oracle_is_dlqr_on_the_servo_lag_and_holds_the_reference():
    """The rudder channel is the servo alone, δ̇ = (δ_c − δ)/τ: its gain is dlqr's, its
    feedforward the reference itself, and the law u = r − K [δ − r, ∫e]."""
    p = load_params("paper")
    tau = p.fins.time_constant
    K = _dlqr_gain(np.array([[-1.0 / tau]]), np.array([[1.0 / tau]]), 0, None, DEFAULT_WEIGHTS["rudder"])
    lqi = Lqi("rudder", p, DT, p.fins.max_angle)
    np.testing.assert_allclose(lqi.K, K, rtol=1e-6, atol=1e-9)
    r = 0.1
    out = lqi.step(Observation(0, 0.0, r, Measurements(rudder=r - 0.01), (r, r), _ts(fins=(r - 0.01, math.nan))))
    assert out.u == pytest.approx(r + K[0] * 0.01, rel=1e-6) and out.status["error"] == pytest.approx(0.01)


def test_the_lqi_needs_the_true_state():
    lqi = Lqi("pitch", load_params("paper"), DT, 0.4)
    with pytest.raises(ValueError, match=r"^the LQI needs the simulator's true state \(true_state\)$"):
        lqi.step(Observation(0, 0.0, 0.0, Measurements()))


def test_yaw_reads_the_steering_plane_and_the_rudder_and_wraps_the_error():
    """Heading reference just short of +π, heading just past −π: the error is −0.02, not 2π − 0.02.
    The dive plane and the stern plane are NaN: the yaw oracle must not read them."""
    p = load_params("paper")
    K = _dlqr_gain(*_design(p, "yaw"), 2, 1, DEFAULT_WEIGHTS["yaw"])
    lqi = Lqi("yaw", p, DT, p.fins.max_angle)
    ref, psi, v, r, delta = math.pi - 0.01, -math.pi + 0.01, 0.01, 0.002, 0.01
    ts = _ts(dive=(math.nan,) * 3, steer=(v, r, psi), fins=(delta, math.nan))
    out = lqi.step(Observation(0, 0.0, ref, Measurements(yaw=psi), (ref, ref), ts))
    assert out.status["error"] == pytest.approx(-0.02, abs=1e-12)
    assert out.u == pytest.approx(-(K[0] * v + K[1] * r + K[2] * 0.02 + K[3] * delta), rel=1e-6)


@pytest.mark.parametrize("offset", [0.002, -0.002])
def test_the_pitch_law_is_feedforward_minus_state_and_integral_feedback(offset):
    """u = δ_r − K [x − x_r, ∫e] with python-control's K, x_r = [0, θ_r, δ_r] from the moment
    balance, ∫e = dt·e after one unsaturated step; the output error enters x − x_r as y − r."""
    p = load_params("paper")
    A, B = _pitch_design(p)
    K = _dlqr_gain(A, B, 1, 0, DEFAULT_WEIGHTS["pitch"])
    lqi = Lqi("pitch", p, DT, p.fins.max_angle)
    theta_r, q, delta = 0.05, 0.002, 0.02
    theta = theta_r + offset
    d_r = _moment_balance_fin(p, theta_r, 0.0)
    obs = Observation(0, 0.0, theta_r, Measurements(pitch=theta), (theta_r, theta_r), _ts(dive=(q, theta, 0.0),
                                                                                         fins=(0.0, delta)))
    dx = np.array([q, offset, delta - d_r])
    first = lqi.step(obs)
    assert first.u == pytest.approx(d_r - K[:3] @ dx, rel=1e-6) and first.status["saturated"] == 0.0
    assert lqi.integral == pytest.approx(-DT * offset, rel=1e-12)
    second = lqi.step(obs)
    assert second.u == pytest.approx(d_r - K[:3] @ dx - K[3] * (-DT * offset), rel=1e-6)
    assert lqi.integral == pytest.approx(-2 * DT * offset, rel=1e-12)


def test_a_pitch_ramp_gets_its_rate_and_the_fin_that_holds_it():
    """θ_r rising at ω (one preview sample is enough): x_r = [ω, θ_r, δ] with δ from the moment
    balance at q = ω; with no preview the reference is held (ω = 0)."""
    p = load_params("paper")
    lqi = Lqi("pitch", p, DT, p.fins.max_angle)
    theta, w = 0.05, 0.01
    xr = lqi._reference_state(Observation(0, 0.0, theta, Measurements(pitch=theta), (theta + w * DT,)))
    assert xr[0] == pytest.approx(w, rel=1e-9) and xr[1] == theta
    assert xr[2] == pytest.approx(_moment_balance_fin(p, theta, w), rel=1e-9)
    held = lqi._reference_state(Observation(0, 0.0, theta, Measurements(pitch=theta)))
    assert held[0] == 0.0 and held[2] == pytest.approx(_moment_balance_fin(p, theta, 0.0), rel=1e-12)


@pytest.mark.parametrize("n_preview", [1, 2, 3])
def test_an_accelerating_dive_gets_the_pitch_rate_that_bends_the_path(n_preview):
    """z_r = z₀ + ż t + a t²/2: θ_r = −(forward difference)/u₀ = −(ż + a dt/2)/u₀, and from
    z̈ = −u₀ q, q_r = −a/u₀ (which needs two preview samples; with one, q_r = 0)."""
    p = load_params("paper")
    lqi = Lqi("depth", p, DT, p.fins.max_angle)
    z0, zdot, a = 5.0, 0.1, 0.02
    zs = [z0 + zdot * (k * DT) + 0.5 * a * (k * DT) ** 2 for k in range(1, n_preview + 1)]
    xr = lqi._reference_state(Observation(0, 0.0, z0, Measurements(depth=z0), tuple(zs)))
    theta = -(zdot + a * DT / 2) / p["u0"]
    q = -a / p["u0"] if n_preview > 1 else 0.0
    assert xr[1] == pytest.approx(theta, rel=1e-9) and xr[0] == pytest.approx(q, rel=1e-6, abs=1e-15)
    assert xr[2] == z0 and xr[3] == pytest.approx(_moment_balance_fin(p, theta, q), rel=1e-6)


def _saturating(channel: str, side: float, e_sign: float, u_max: float = 0.05):
    """One step of a held output 0.01 off (the sign of e = r − y given), the fin 2 rad off the way
    that saturates the command on ``side``; the integral after it."""
    p = load_params("paper")
    lqi = Lqi(channel, p, DT, u_max)
    r = 0.05 if channel == "pitch" else 5.0
    y = r - 0.01 * e_sign
    delta = -side * 2.0 * math.copysign(1.0, lqi.K[-2])
    plant = (0.0, y, 0.0) if channel == "pitch" else (0.0, 0.0, y)
    ts = _ts(dive=plant, fins=(0.0, delta))
    out = lqi.step(Observation(0, 0.0, r, Measurements(), (r, r), ts))
    return lqi, out


@pytest.mark.parametrize("channel", ["pitch", "depth"])
@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("e_sign", [1.0, -1.0])
def test_the_integrator_freezes_only_while_it_would_drive_the_command_further_into_the_limit(channel, side, e_sign):
    lqi, out = _saturating(channel, side, e_sign)
    e = out.status["error"]
    assert out.status["saturated"] == 1.0 and out.u == side * 0.05 and abs(e) == pytest.approx(0.01)
    pushing = side * (-lqi.K[-1] * e) > 0  # the integral's share of u, −K_I·∫e, grows towards the limit
    assert lqi.integral == (0.0 if pushing else pytest.approx(DT * e, rel=1e-12))


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_command_exactly_at_the_limit_is_not_saturated_and_integrates(side):
    """Run once unclamped to learn u, then clamp at exactly |u|: the command reaches the limit
    without passing it, so the integrator runs even though it pushes that way."""
    probe, out = _saturating("pitch", side, -side * 1.0, u_max=10.0)
    assert side * (-probe.K[-1] * out.status["error"]) > 0 and side * out.u > 0
    lqi, at = _saturating("pitch", side, -side * 1.0, u_max=abs(out.u))
    assert at.u == out.u and at.status["saturated"] == 0.0
    assert lqi.integral == pytest.approx(DT * at.status["error"], rel=1e-12)


def test_a_limited_reference_pitch_ramps_from_zero_at_its_rate():
    """A depth ramp at ż_r = 0.2 m/s asks θ_r = −0.1 rad at once (u₀ = 2). With a limit of
    0.1 rad/s the reference pitch is −0.005·(k + 1), its rate −0.1 rad/s and the fin the one that
    holds both, until θ_r reaches −0.1; then q_r = 0 (the ramp's own). Without a limit θ_r is
    −0.1 from the first step; reset starts the ramp again."""
    p = load_params("paper")
    rate, zdot = 0.1, 0.2
    lqi = Lqi("depth", p, DT, p.fins.max_angle, ff_rate_max=rate)

    def obs(k):
        return Observation(k, k * DT, zdot * k * DT, Measurements(depth=0.0),
                           (zdot * (k + 1) * DT, zdot * (k + 2) * DT))

    for k in range(30):
        xr = lqi._reference_state(obs(k))
        theta = max(-zdot / p["u0"], -rate * DT * (k + 1))
        assert xr[1] == pytest.approx(theta, abs=1e-12), k
        if k != 19:  # the step that lands on −0.1: limited or not by a rounding
            q = -rate if k < 19 else 0.0
            assert xr[0] == pytest.approx(q, abs=1e-9), k
            assert xr[3] == pytest.approx(_moment_balance_fin(p, theta, q), rel=1e-6, abs=1e-12), k
    free = Lqi("depth", p, DT, p.fins.max_angle)
    assert free._reference_state(obs(0))[1] == pytest.approx(-zdot / p["u0"], rel=1e-12)
    lqi.reset()
    assert lqi._reference_state(obs(0))[1] == pytest.approx(-rate * DT, abs=1e-12)


@pytest.mark.parametrize("rate", [0.0, -1.0, math.nan])
def test_a_reference_pitch_rate_limit_must_be_positive(rate):
    with pytest.raises(ValueError, match="ff_rate_max must be > 0 rad/s"):
        Lqi("depth", load_params("paper"), DT, 0.4, ff_rate_max=rate)
