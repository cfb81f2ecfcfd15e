"""Run metrics against closed forms: a sine error's RMSE is A/√2 and its IAE 2A/π per
second, a ramp fin's rate is its slope, a first-order step response's overshoot is 0 and
its 2 % settling time τ·ln 50."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_graph.metrics import LINEAR_RANGE, compute_metrics, in_linear_range, tracking_error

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
    # An error of 0.2 rad about a constant reference is far past the floor: not stable.
    assert m["samples"] == 8000 and not m["stable"]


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


def _run(channel, ref, y, fin=None, u_max=0.4, **kw):
    t = _grid(len(ref) * DT)
    fin = np.zeros_like(t) if fin is None else fin
    return compute_metrics(channel, t, ref, y, 0 * t, fin, u_max, 0.0, **kw)


def test_stable_means_bounded_by_twice_the_amplitude_plus_the_floor():
    """Pitch: floor 1°, so with a 10° sine the bound is 21°."""
    t = _grid(100.0)
    ref = math.radians(10) * np.sin(2 * np.pi * t / 20.0)
    still = _run("pitch", ref, 0 * t)  # holding still: bounded, not tracking
    assert still["stable"] and not still["tracking"]
    assert still["error_bound"] == pytest.approx(math.radians(21.0), rel=1e-4)
    inside = _run("pitch", ref, ref - math.radians(20.9))
    outside = _run("pitch", ref, ref - math.radians(21.1))
    assert inside["stable"] and not outside["stable"]


def test_tracking_means_an_rmse_under_a_fifth_of_the_reference_spread():
    """A 10° sine has an RMS spread of 7.07°; a fifth of it plus a fifth of the 1° floor is 1.614°."""
    t = _grid(100.0)
    ref = math.radians(10) * np.sin(2 * np.pi * t / 20.0)
    good = _run("pitch", ref, ref + math.radians(1.60))
    poor = _run("pitch", ref, ref + math.radians(1.63))
    assert good["stable"] and good["tracking"]
    assert poor["stable"] and not poor["tracking"]


def test_depth_uncontrolled_at_thirty_metres_is_not_stable():
    t = _grid(200.0)
    ref = 5.0 * np.sin(2 * np.pi * t / 120.0)
    m = _run("depth", ref, ref + 30.0 * np.sin(2 * np.pi * t / 300.0))
    assert m["error_bound"] == pytest.approx(10.5, rel=1e-3)
    assert not m["stable"]


def test_saturation_driven_growth_is_not_stable():
    t = _grid(90.0)
    ref = math.radians(10) * np.sin(2 * np.pi * t / 30.0)
    growing = math.radians(10) * (t / t[-1]) * np.sin(2 * np.pi * t / 7.0)
    pinned = np.where(t > 55.0, 0.4, 0.1)  # fins at the limit over the last third and more
    free = np.full_like(t, 0.1)
    assert _run("pitch", ref, ref + growing, free)["stable"]
    m = _run("pitch", ref, ref + growing, pinned)
    assert m["saturated_growth"] and not m["stable"]
    shrinking = growing[::-1]
    assert _run("pitch", ref, ref + shrinking, pinned)["stable"]  # saturated but settling


def test_leaving_the_linear_range_is_not_stable():
    t = _grid(20.0)
    ok = np.ones_like(t, bool)
    once = ok.copy()
    once[500] = False
    assert _run("yaw", 0 * t, 0 * t, in_range=ok)["stable"]
    m = _run("yaw", 0 * t, 0 * t, in_range=once)
    assert not m["stable"] and not m["in_linear_range"]


@pytest.mark.parametrize(("channel", "index", "name"),
                         [("yaw", 0, "v"), ("yaw", 1, "r"), ("pitch", 3, "q"), ("pitch", 4, "theta"),
                          ("depth", 3, "q"), ("depth", 4, "theta")])
def test_linear_range_is_per_plane_and_inclusive(channel, index, name):
    x = [0.0] * 8
    x[index] = LINEAR_RANGE[name]
    assert in_linear_range(channel, x)
    x[index] = math.nextafter(LINEAR_RANGE[name], math.inf)
    assert not in_linear_range(channel, x)
    assert in_linear_range("rudder", x)  # the rudder channel is the servo alone
    other = "pitch" if channel == "yaw" else "yaw"
    assert in_linear_range(other, x)


def test_measured_rmse_is_kept_beside_the_true_one():
    t = _grid(50.0)
    ref = 0 * t
    noise = 0.003 * np.sign(np.sin(2 * np.pi * t / 0.4))
    m = _run("pitch", ref, ref + 0.001, y_measured=ref + 0.001 + noise)
    assert m["rmse"] == pytest.approx(0.001, rel=1e-9)
    assert m["rmse_measured"] == pytest.approx(math.sqrt(0.001**2 + 0.003**2), rel=1e-3)
