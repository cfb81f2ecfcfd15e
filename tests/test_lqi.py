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
