"""The LQI baseline against independent references: its gain is python-control's ``dlqr``
on the ZOH-discretised, integrator-augmented model, and on a held pitch its feedforward fin
is the one that balances the restoring moment, W (z_G − z_B) θ = M_δ δ (from the parameter
table, not from the code's matrices)."""

from __future__ import annotations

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
