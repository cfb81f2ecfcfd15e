"""Run metrics against closed forms: a sine error's RMSE is A/√2 and its IAE 2A/π per
second, a ramp fin's rate is its slope, a first-order step response's overshoot is 0 and
its 2 % settling time τ·ln 50."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from auv_graph.metrics import (
    LINEAR_RANGE,
    STABILITY_FLOOR,
    TRACKING_FRACTION,
    compute_metrics,
    in_linear_range,
    tracking_error,
)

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
    # The last sample outside the 2 % band is the last grid time before τ ln 50.
    assert tau * math.log(50.0) - DT < m["settling_time"] <= tau * math.log(50.0) + 1e-9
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
    # Fins at 99.9 % of the limit (which counts) over 20 of the last 30 s: more than half of the
    # last third, but not of the last two thirds.
    pinned = np.where(t > 70.0, 0.999 * 0.4, 0.1)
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
    assert _run("yaw", 0 * t, 0 * t, in_range=ok)["stable"] and _run("yaw", 0 * t, 0 * t, in_range=ok)["in_linear_range"]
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


def _second_order_step(t: np.ndarray, t0: float, zeta: float, wd: float) -> np.ndarray:
    """The unit step response of ω²/(s² + 2ζω s + ω²), ω_d = ω√(1 − ζ²), starting at t0."""
    s = np.clip(t - t0, 0.0, None)
    sigma = zeta * wd / math.sqrt(1 - zeta**2)
    return np.where(t >= t0, 1.0 - np.exp(-sigma * s) * (np.cos(wd * s) + sigma / wd * np.sin(wd * s)), 0.0)


def test_second_order_step_overshoot_from_a_nonzero_level():
    """ζ = 0.5: overshoot e^{−ζπ/√(1−ζ²)} = 16.3 % of the span, at t_p = π/ω_d = 2 s (a grid point),
    for a pitch step from 0.05 to 0.15 rad (levels closer than 1: rounding them to whole units would merge them)."""
    t = _grid(30.0)
    ref = np.where(t >= 5.0, 0.15, 0.05)
    y = 0.05 + 0.1 * _second_order_step(t, 5.0, 0.5, math.pi / 2)
    m = compute_metrics("pitch", t, ref, y, 0 * t, 0 * t, 0.4, 0.0)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-0.5 * math.pi / math.sqrt(0.75)), rel=1e-6)


def test_step_metrics_at_the_edges_of_the_series():
    ref = np.ones(100)
    ref[0] = 0.0
    at_once = compute_metrics("depth", _grid(1.0), ref, ref, 0 * ref, 0 * ref, 0.4, 0.0)
    assert at_once["overshoot_pct"] == 0.0 and at_once["settling_time"] == 0.0  # a step at the second sample
    last = np.zeros(100)
    last[-1] = 1.0
    late = compute_metrics("depth", _grid(1.0), last, last, 0 * last, 0 * last, 0.4, 0.0)
    assert late["overshoot_pct"] == 0.0 and late["settling_time"] == 0.0  # a step at the last sample
    # Levels that differ by float rounding (4e-13) are one level: still a single step.
    wobble = np.where(np.arange(100) % 2 == 0, 1.0, 1.0 + 4e-13)
    ref2 = np.where(np.arange(100) < 10, 0.0, wobble)
    assert "overshoot_pct" in compute_metrics("depth", _grid(1.0), ref2, ref2, 0 * ref2, 0 * ref2, 0.4, 0.0)


def test_short_series_and_the_settling_window():
    one = compute_metrics("pitch", [0.0], [0.1], [0.0], [0.2], [0.0], 0.4, 0.0)
    assert (one["rmse"], one["iae"], one["control_effort"], one["fin_rate_rms"], one["duration"], one["samples"]) == \
        (0.1, 0.0, 0.0, 0.0, 0.0, 1)
    two = compute_metrics("pitch", [0.0, 0.01], [0.1, 0.1], [0.0, 0.0], [0.2, 0.2], [0.0, 0.02], 0.4, 0.0)
    assert two["iae"] == pytest.approx(0.002) and two["fin_rate_rms"] == pytest.approx(2.0)
    t = _grid(1.0)
    e = np.where(t < 0.9, 0.0, 1.0)
    # Exactly two samples at or after the settling time are scored ...
    end = compute_metrics("pitch", t, e, 0 * t, 0 * t, 0 * t, 0.4, settle_time=0.975)
    assert end["samples"] == 2 and end["rmse"] == 1.0
    # ... fewer, and the whole run is.
    past = compute_metrics("pitch", t, e, 0 * t, 0 * t, 0 * t, 0.4, settle_time=5.0)
    assert past["samples"] == 100 and past["rmse"] == pytest.approx(math.sqrt(0.1))
    shifted = compute_metrics("pitch", 3.0 + t, e, 0 * t, 0 * t, 0 * t, 0.4, 0.0)
    assert shifted["duration"] == pytest.approx(0.99)


def test_a_run_that_diverged_before_its_first_sample():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the saturation share of no sample is NaN
        m = compute_metrics("depth", [], [], [], [], [], 0.4, 0.0, diverged=True)
    assert math.isinf(m["rmse"]) and math.isinf(m["max_abs_error"]) and not m["stable"] and not m["tracking"]
    assert (m["samples"], m["duration"], m["error_bound"], m["iae"]) == (0, 0.0, STABILITY_FLOOR["depth"], 0.0)


def test_diverged_and_wrapped_measured_errors():
    t = _grid(10.0)
    ref = np.full_like(t, math.pi - 0.01)
    m = compute_metrics("yaw", t, ref, 0 * t - math.pi + 0.01, 0 * t, 0 * t, 0.4, 0.0,
                        y_measured=0 * t - math.pi + 0.03)
    assert m["rmse"] == pytest.approx(0.02) and m["rmse_measured"] == pytest.approx(0.04)
    d = compute_metrics("yaw", t, 0 * t, 0 * t + 0.01, 0 * t, 0 * t, 0.4, 0.0, diverged=True, y_measured=0 * t)
    assert math.isinf(d["max_abs_error"]) and math.isinf(d["rmse_measured"])


def test_float32_samples_are_scored_in_double_precision():
    """A bag may carry float32 samples; squares and sums are taken in float64."""
    t = _grid(10.0)
    u = np.full(t.size, 0.1, np.float32)
    m = compute_metrics("pitch", t, 0 * t, 0 * t, u, u, 0.4, 0.0)
    assert m["control_effort"] == pytest.approx(t.size * float(np.float32(0.1)) ** 2 * DT, rel=1e-12)


def test_no_prediction_at_all_gives_nan_without_a_warning():
    t = _grid(10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = compute_metrics("yaw", t, 0 * t, 0 * t, 0 * t, 0 * t, 0.4, 0.0, nn_pred_err=np.full_like(t, math.nan))
    assert math.isnan(m["nn_pred_rmse"])


def test_the_stability_and_tracking_bounds_are_inclusive():
    """Reference 0: the bound is the floor (1° on pitch) and the tracking limit a fifth of it."""
    floor = STABILITY_FLOOR["pitch"]
    at = _run("pitch", np.zeros(100), np.full(100, -floor))
    assert at["error_bound"] == floor and at["max_abs_error"] == floor and at["stable"]
    limit = TRACKING_FRACTION * floor
    edge = compute_metrics("pitch", [0.0, 0.01], [0.0, 0.0], [-limit, -limit], [0.0, 0.0], [0.0, 0.0], 0.4, 0.0)
    assert edge["rmse"] == limit and edge["tracking"]


def test_tracking_measures_the_spread_about_the_references_mean():
    """Depth sine of 1 m about 10 m: spread 0.707 m, limit 0.2·(0.707 + 0.5) = 0.24 m."""
    t = _grid(200.0)
    ref = 10.0 + np.sin(2 * np.pi * t / 50.0)
    m = _run("depth", ref, ref + 0.3)
    assert m["stable"] and not m["tracking"]


def _growth_case(pinned: int, envelope) -> dict:
    """90 s of pitch (thirds of 3000 samples), the fins at the limit over the last ``pinned`` samples."""
    t = _grid(90.0)
    ref = math.radians(10) * np.sin(2 * np.pi * t / 30.0)
    e = math.radians(4) * envelope(t) * np.sin(2 * np.pi * t / 0.7)
    return _run("pitch", ref, ref + e, np.where(np.arange(t.size) >= t.size - pinned, 0.4, 0.1))


def test_saturation_growth_needs_more_than_half_of_the_last_third():
    rising = _growth_case(1350, lambda t: t / 90.0)  # 45 % of the last third (60 % of the last quarter)
    assert rising["stable"] and not rising["saturated_growth"]
    half = _growth_case(1500, lambda t: t / 90.0)  # exactly half of it
    assert half["stable"] and not half["saturated_growth"]
    assert _growth_case(1501, lambda t: t / 90.0)["saturated_growth"]


def test_saturation_growth_compares_the_last_third_with_the_first():
    """Error 1 in the first third, 0.1 in the middle, 1.1 in the last: the last third grew (the
    last two thirds together did not); a constant error has the same RMS in both thirds."""
    grew = _growth_case(3000, lambda t: np.select([t < 30.0, t < 60.0], [1.0, 0.1], 1.1))
    assert grew["saturated_growth"] and not grew["stable"]
    t = _grid(90.0)
    flat = _run("pitch", 0 * t, 0 * t + 0.01, np.where(np.arange(t.size) >= 6000, 0.4, 0.1))
    assert not flat["saturated_growth"] and flat["stable"]


def test_saturation_growth_on_a_three_sample_run_compares_single_samples():
    m = compute_metrics("pitch", [0.0, 0.01, 0.02], [0.0] * 3, [-0.001, -0.001, -0.002], [0.0] * 3,
                        [0.0, 0.0, 0.4], 0.4, 0.0)
    assert m["saturated_growth"] and not m["stable"]


def test_a_fin_at_99_9_percent_of_its_limit_counts_as_saturated():
    t = _grid(10.0)
    fin = np.where(t < 5.0, 0.999 * 0.4, math.nextafter(0.999 * 0.4, 0.0))
    assert _run("pitch", 0 * t, 0 * t, fin)["saturation_fraction"] == pytest.approx(0.5)


def test_step_response_band_heading_steps_and_a_response_that_never_settles():
    from auv_graph.metrics import step_response

    t = _grid(60.0)
    tau = 4.0
    ref = np.where(t >= 5.0, 1.0, 0.0)
    y = np.where(t >= 5.0, 1.0 - np.exp(-(t - 5.0) / tau), 0.0)
    five = step_response(t, ref, y, band=0.05)
    assert tau * math.log(20.0) - DT < five["settling_time"] <= tau * math.log(20.0) + 1e-9  # closed form
    # A heading step from 170° to −170° is +20° the short way; the response crosses ±180°.
    a0, a1 = math.radians(170.0), math.radians(-170.0)
    ref_h = np.where(t >= 5.0, a1, a0)
    y_h = a0 + math.radians(20.0) * np.where(t >= 5.0, 1.0 - np.exp(-(t - 5.0) / tau), 0.0)
    y_h = (y_h + math.pi) % (2 * math.pi) - math.pi  # as a driver reports it
    h = step_response(t, ref_h, y_h, band=0.05, angular=True)
    assert h["overshoot_pct"] == 0.0 and h["settling_time"] == pytest.approx(five["settling_time"], abs=DT)
    assert compute_metrics("yaw", t, ref_h, y_h, 0 * t, 0 * t, 0.4, 0.0)["overshoot_pct"] == 0.0
    slow = step_response(t, ref, np.where(t >= 5.0, 0.5, 0.0))
    assert slow["overshoot_pct"] == 0.0 and math.isnan(slow["settling_time"])


def test_a_180_degree_heading_step_is_measured_on_the_turn_the_vehicle_makes():
    from auv_graph.metrics import step_response

    t = _grid(60.0)
    ref = np.where(t >= 5.0, math.pi, 0.0)
    frac = np.where(t >= 5.0, 1.0 - np.exp(-(t - 5.0) / 4.0), 0.0)
    for turn in (-math.pi, math.pi):  # to port or to starboard: the same heading at the end
        m = step_response(t, ref, turn * frac, band=0.05, angular=True)
        assert m["overshoot_pct"] == 0.0 and m["settling_time"] == pytest.approx(4.0 * math.log(20.0), abs=DT)


def _shaped(channel: str, ref: np.ndarray, y: np.ndarray) -> dict:
    t = np.arange(ref.size) * DT
    return compute_metrics(channel, t, ref, y, 0 * t, 0 * t, 0.4, 0.0, shaped=True)


def test_a_shaped_heading_tracks_only_within_ten_degrees_whatever_the_missions_span():
    """A survey's shaped heading: 180° turns at 8.35 °/s (the governor's pace) between 300 s legs.
    A loop 11 s behind the turns (91.9° off at worst, as the 6-DOF REMUS was) was *tracking* by the
    spread rule (its RMSE is under a fifth of the reference's ~90° spread); against the shaped
    reference the bound is 5 floors, 10° (2° yaw floor), at every sample, inclusive."""
    t = _grid(1200.0)
    turn = np.clip((t % 600.0 - 300.0) * math.radians(8.35), 0.0, math.pi)
    ref = np.where(t < 600.0, turn, math.pi - turn)
    lag = np.interp(t - 11.0, t, ref)
    assert 91.0 < math.degrees(np.max(np.abs(ref - lag))) < 92.0
    spread = compute_metrics("yaw", t, ref, lag, 0 * t, 0 * t, 0.4, 0.0)
    assert spread["stable"] and spread["tracking"]  # the old rule's verdict
    behind = _shaped("yaw", ref, lag)
    assert behind["stable"] and not behind["tracking"] and behind["tracking_bound"] == pytest.approx(math.radians(10))
    edge = _shaped("yaw", ref, ref - math.radians(10.0))
    close = _shaped("yaw", ref, ref - math.radians(10.01))
    assert edge["tracking"] and not close["tracking"]
    assert "tracking_bound" not in spread


def test_a_shaped_depth_tracks_within_two_and_a_half_metres():
    """Depth: 5 floors of 0.5 m; an error of 2.4 m tracks, 2.6 m does not; not stable, never tracking."""
    ref = np.linspace(5.0, 15.0, 2000)
    assert _shaped("depth", ref, ref + 2.4)["tracking"]
    assert not _shaped("depth", ref, ref + 2.6)["tracking"]
    far = _shaped("depth", np.full(100, 5.0), np.full(100, 20.0))
    assert not far["stable"] and not far["tracking"]


def test_a_depth_error_of_exactly_five_floors_still_tracks():
    """The shaped bound is inclusive: an error of exactly 5 × 0.5 m (every value a multiple of 0.5 m, so
    exact in floats) tracks."""
    from auv_graph.metrics import stability

    ref = np.arange(40) * 0.5
    e = np.full(40, -2.5)
    m = stability("depth", ref, e, 0 * ref, 0.4, True, True, shaped=True)
    assert m["tracking_bound"] == 2.5 and m["stable"] and m["tracking"]
    assert not stability("depth", ref, np.full(40, math.nextafter(-2.5, -3.0)), 0 * ref, 0.4, True, True,
                         shaped=True)["tracking"]


def test_stability_judges_tracking_by_the_spread_unless_told_the_reference_is_shaped():
    """The default is the spread rule (no tracking_bound): an error of 3 m about a 0..199.5 m ramp (RMS
    deviation 57.7 m) tracks within a fifth of it plus the floor (11.6 m), but not within 5 floors (2.5 m)."""
    from auv_graph.metrics import stability

    ref = np.arange(400) * 0.5
    assert float(np.sqrt(np.mean((ref - ref.mean()) ** 2))) == pytest.approx(57.735, abs=1e-3)
    m = stability("depth", ref, np.full(400, 3.0), 0 * ref, 0.4, True, True)
    assert "tracking_bound" not in m and m["stable"] and m["tracking"]
    assert not stability("depth", ref, np.full(400, 3.0), 0 * ref, 0.4, True, True, shaped=True)["tracking"]


def test_a_run_without_samples_is_neither_stable_nor_tracking_and_warns_of_nothing():
    """A run that diverged before its first sample: empty error and fins; no mean of an empty slice."""
    from auv_graph.metrics import stability

    empty = np.zeros(0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = stability("pitch", empty, empty, empty, 0.4, False, True)
    assert not m["stable"] and not m["tracking"] and not m["saturated_growth"]


def test_tracking_error_is_float64_whatever_the_input():
    """Extended-precision inputs give the float64 error of their float64 values."""
    ld = np.longdouble
    assert np.finfo(ld).eps < np.finfo(np.float64).eps  # an extended type on this platform
    ref, y = np.array([0.3, 2.0, -1.25]), np.array([0.1, -0.5, 0.75])
    for channel in ("depth", "yaw"):
        for a, b in ((ref.astype(ld), y), (ref, y.astype(ld))):
            e = tracking_error(channel, a, b)
            assert e.dtype == np.float64
            np.testing.assert_array_equal(e, tracking_error(channel, ref, y))


def test_a_step_is_not_wrapped_unless_angular():
    """A 10 m depth step (more than 2π) that the response only half follows: 10 m, not 10 − 4π, so no
    overshoot and not settled (as a heading, the turn it ends nearest would be 10 − 2π = 3.72 and
    the half-way 5 m a 34 % overshoot)."""
    from auv_graph.metrics import step_response

    t = _grid(60.0)
    ref = np.where(t >= 5.0, 10.0, 0.0)
    y = np.where(t >= 5.0, 5.0 * (1.0 - np.exp(-(t - 5.0) / 4.0)), 0.0)
    m = step_response(t, ref, y)
    assert m["overshoot_pct"] == 0.0 and math.isnan(m["settling_time"])


def test_a_sample_exactly_on_the_band_edge_is_inside():
    """A 4 m step and samples at 1, 2, 5, 4 … m: 5 m is 1.25 × the step (exact in floats), on the edge
    of band 0.25, so inside: the last sample outside is the one at 2 m, 1 s after the step."""
    from auv_graph.metrics import step_response

    t = np.arange(7) * 1.0
    ref = np.array([0.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0])
    y = np.array([0.0, 1.0, 2.0, 5.0, 4.0, 4.0, 4.0])
    assert step_response(t, ref, y, band=0.25) == {"overshoot_pct": 25.0, "settling_time": 1.0}


def test_a_heading_step_is_the_turn_the_last_sample_ends_nearest():
    """A heading step to 170° that the vehicle makes the long way, −190°, and a 90° step made with two
    extra whole turns, 810°: each measured on its own turn (no overshoot, settled at τ·ln 20), not on
    the short one. A reference back at its first heading, or a whole turn on, is no step."""
    from auv_graph.metrics import step_response

    t = _grid(60.0)
    tau = 4.0
    frac = np.where(t >= 5.0, 1.0 - np.exp(-(t - 5.0) / tau), 0.0)
    for step, turn in ((170.0, -190.0), (90.0, 810.0)):
        ref = np.where(t >= 5.0, math.radians(step), 0.0)
        y = (math.radians(turn) * frac + math.pi) % (2 * math.pi) - math.pi  # as a driver reports it
        m = step_response(t, ref, y, band=0.05, angular=True)
        assert m["overshoot_pct"] == 0.0, (step, turn)
        assert m["settling_time"] == pytest.approx(tau * math.log(20.0), abs=DT), (step, turn)
    pulse = np.where((t >= 5.0) & (t < 10.0), 1.0, 0.0)
    assert step_response(t, pulse, pulse, angular=True) == {}
    whole = np.where(t >= 5.0, 2 * math.pi, 0.0)
    assert step_response(t, whole, 0 * t, angular=True) == {}


def test_the_turn_is_chosen_by_the_last_sample_alone():
    """A 170° step; the heading swings out to 250° and back, its last two samples −5° and −15°. The last,
    −15°, is nearer −190° than 170° (by 175° to 185°): measured against −190°, nothing passes the new
    heading (no overshoot), and the response ends outside the band (not settled). Against 170° the swing
    would be a 47 % overshoot."""
    from auv_graph.metrics import step_response

    moved = [0.0, 50.0, 100.0, 150.0, 200.0, 250.0, 200.0, 150.0, 100.0, 50.0, -5.0, -15.0]
    t = np.arange(len(moved) + 1) * 1.0
    ref = np.radians([0.0] + [170.0] * len(moved))
    y = np.radians([0.0] + moved)
    m = step_response(t, ref, y, angular=True)
    assert m["overshoot_pct"] == 0.0 and math.isnan(m["settling_time"])
