"""Run metrics against closed forms: a sine error's RMSE is A/√2 and its IAE 2A/π per
second, a ramp fin's rate is its slope, a first-order step response's overshoot is 0 and
its 2 % settling time τ·ln 50."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_graph.metrics import compute_metrics, tracking_error

DT = 0.01


def _grid(seconds: float) -> np.ndarray:
    return np.arange(int(round(seconds / DT))) * DT


def test_sine_error_has_the_closed_form_rmse_iae_and_peak():
    t = _grid(100.0)
    a = 0.2
    m = compute_metrics("pitch", t, np.zeros_like(t), a * np.sin(2 * np.pi * t / 10.0), np.zeros_like(t),
                        np.zeros_like(t), 0.4, settle_time=20.0)
    assert m["rmse"] == pytest.approx(a / math.sqrt(2), rel=1e-3)
    assert m["iae"] == pytest.approx(80.0 * 2 * a / math.pi, rel=1e-3)  # 80 s after the settling time
    assert m["max_abs_error"] == pytest.approx(a, rel=1e-3)
    assert m["samples"] == 8000 and m["stable"]


def test_effort_rate_and_saturation():
    t = _grid(50.0)
    fin = np.clip(0.01 * t, None, 0.4)  # a 0.01 rad/s ramp to the 0.4 rad limit at t = 40 s
    u = np.full_like(t, 0.3)
    m = compute_metrics("rudder", t, fin, fin, u, fin, 0.4, settle_time=0.0)
    assert m["control_effort"] == pytest.approx(0.09 * 50.0, rel=1e-3)
    assert m["saturation_fraction"] == pytest.approx(10.0 / 50.0, abs=2e-3)
    assert m["fin_rate_rms"] == pytest.approx(0.01 * math.sqrt(40.0 / 50.0), rel=1e-2)
    assert m["rmse"] == 0.0


def test_first_order_step_overshoot_and_settling():
    t = _grid(30.0)
    tau = 2.0
    ref = np.where(t >= 5.0, 1.0, 0.0)
    y = np.where(t >= 5.0, 1.0 - np.exp(-(t - 5.0) / tau), 0.0)
    m = compute_metrics("depth", t, ref, y, np.zeros_like(t), np.zeros_like(t), 0.4, settle_time=0.0)
    assert m["overshoot_pct"] == 0.0
    assert m["settling_time"] == pytest.approx(tau * math.log(50.0), abs=2 * DT)
    y2 = np.where(t >= 5.0, 1.0 + 0.2 * np.exp(-(t - 5.0) / tau) * np.sin(t - 5.0), 0.0)
    assert compute_metrics("depth", t, ref, y2, 0 * t, 0 * t, 0.4, 0.0)["overshoot_pct"] > 5.0


def test_yaw_errors_wrap_and_diverged_runs_are_infinite():
    e = tracking_error("yaw", np.array([math.pi - 0.1]), np.array([-math.pi + 0.1]))
    assert e[0] == pytest.approx(-0.2)
    assert tracking_error("pitch", np.array([1.0]), np.array([0.25]))[0] == 0.75
    t = _grid(10.0)
    m = compute_metrics("yaw", t, 0 * t, 0.01 + 0 * t, 0 * t, 0 * t, 0.4, 0.0, diverged=True)
    assert math.isinf(m["rmse"]) and not m["stable"]
    big = compute_metrics("yaw", t, 0 * t, 2.0 + 0 * t, 0 * t, 0 * t, 0.4, 0.0)
    assert not big["stable"] and big["rmse"] == pytest.approx(2.0)
    nn = compute_metrics("yaw", t, 0 * t, 0 * t, 0 * t, 0 * t, 0.4, 0.0, nn_pred_err=np.full_like(t, 0.03))
    assert nn["nn_pred_rmse"] == pytest.approx(0.03)
