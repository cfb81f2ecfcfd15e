"""Loop-shaping designs checked against references outside their own formulas: the real
controllers' responses (Pid, the RNF's PD), python-control's closed loop, and the
nonlinear simulation."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy.signal import dlsim

from auv_experiments import loop_shaping as ls
from auv_experiments.suite import DISTURBANCE, scenario_for
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.pid import Pid, PidGains
from auv_rnf_controller.rnf import RnfConfig, RnfController
from auv_vehicles.models import channel_sign, dive_model, steering_model
from auv_vehicles.params import load_params

H = 0.05
IMPULSE = np.r_[0.0, 1.0, np.zeros(60)]


def _obs(k: int, y: float) -> Observation:
    return Observation(k=k, t=k * H, ref=0.0, meas=Measurements(pitch=y), ref_preview=())


def _tf_response(num, den, u):
    return dlsim((num, den, H), u)[1].ravel()


@pytest.mark.parametrize("kp, ki, kd, n", [(2.0, 0.7, 1.5, 10.0), (1.2, 0.0, 3.0, 100.0), (0.8, 2.0, 0.0, 10.0)])
def test_the_pid_transfer_function_is_the_pid_classs_response(kp, ki, kd, n):
    pid = Pid("pitch", PidGains(kp=kp, ki=ki, kd=kd, derivative_filter=n), H, u_max=1e9, plant_sign=1.0)
    got = [pid.step(_obs(k, y)).u for k, y in enumerate(IMPULSE)]
    tau = kd / kp / n if kd > 0 else 0.0
    fb, _, den = ls.controller_tf(kp, ki, kd, H, tau)
    np.testing.assert_allclose(got, _tf_response(fb, den, -IMPULSE), rtol=1e-9, atol=1e-12)


def test_the_pd_transfer_function_is_the_rnf_pd_response():
    rnf = RnfController(RnfConfig(channel="pitch", mode="pd", kp=2.2, kd=1.6, d_filter_tau=0.02, r_decay=0.0,
                                  u_max=1e9), 1.0)
    got = [rnf.step(_obs(k, y)).u for k, y in enumerate(IMPULSE)]
    fb, _, den = ls.controller_tf(2.2, 0.0, 1.6, H, 0.02)
    np.testing.assert_allclose(got, _tf_response(fb, den, -IMPULSE), rtol=1e-9, atol=1e-12)


def _control_loop(p, channel: str, d: ls.Design):
    """The same loop built with python-control: plant, servo, ZOH, the controller's tf."""
    if channel == "yaw":
        m = steering_model(p)
        plant = control.ss(m.A, m.B.reshape(-1, 1), [[0.0, 0.0, 1.0]], 0.0)
    else:
        m = dive_model(p)
        plant = control.ss(m.A[:2, :2], m.B[:2].reshape(-1, 1), [[0.0, 1.0]], 0.0)
    servo = control.tf([1.0], [p.fins.time_constant, 1.0])
    g = control.c2d(control.ss2tf(channel_sign(p, channel) * plant * servo), H, "zoh")
    z = control.tf([1.0, 0.0], [1.0], H)
    a = H / (d.filter_tau + H)
    c = d.kp + (d.ki * H / (z - 1) if d.ki else 0) + d.kd * a / H * (z - 1) / (z - (1 - a))
    return g * c


@pytest.mark.parametrize("vehicle, channel, integral", [("paper", "yaw", False), ("remus100", "yaw", True),
                                                        ("remus100", "pitch", False)])
def test_a_design_meets_its_bounds_in_python_control(vehicle, channel, integral):
    p = load_params(vehicle)
    d = ls.design_loop(p, channel, H, DISTURBANCE[f"noise_{channel}"], integral)
    loop = _control_loop(p, channel, d)
    poles = control.poles(control.feedback(loop, 1))
    assert np.max(np.abs(poles)) < 1.0
    assert np.max(np.abs(poles)) == pytest.approx(d.poles_max, abs=1e-6)
    w = np.logspace(-4, math.log10(math.pi / H), 4000)
    s = control.frequency_response(control.feedback(1, loop), w)
    ms = float(np.max(np.abs(s.complex)))
    assert ms <= ls.MS_MAX * 1.01
    assert ms == pytest.approx(d.ms, rel=0.02)
    assert d.fin_rate_noise <= ls.NOISE_SHARE * p.fins.max_rate
    assert (d.ki > 0) == integral


def test_a_higher_gain_than_the_design_breaks_a_bound():
    """The design is the largest gain meeting the bounds: twice its Kp violates M_s or stability."""
    p = load_params("remus100")
    d = ls.design_loop(p, "yaw", H, DISTURBANCE["noise_yaw"], integral=False)
    loop = _control_loop(p, "yaw", ls.Design(2 * d.kp, 0.0, 2 * d.kd, d.filter_tau, 0, 0, 0))
    poles = control.poles(control.feedback(loop, 1))
    s = control.frequency_response(control.feedback(1, loop), np.logspace(-4, math.log10(math.pi / H), 4000))
    assert np.max(np.abs(poles)) >= 1.0 or np.max(np.abs(s.complex)) > ls.MS_MAX


def test_the_designed_rnf_pd_holds_remus_yaw_in_the_nonlinear_simulation():
    """remus100's yaw is open-loop unstable (λ ≈ +1 rad/s): the loop-shaped PD alone holds it
    in the suite's disturbances, with the rate-limited servo the linear design leaves out."""
    from auv_experiments.closed_loop import run

    p = load_params("remus100")
    d = ls.design_loop(p, "yaw", H, DISTURBANCE["noise_yaw"], integral=False)
    spec = {"kind": "rnf", "mode": "pd", **d.rnf_pd()}
    m = run(scenario_for("yaw", "sine", spec, 101, duration=120.0, vehicle="remus100")).metrics
    assert m["stable"] and m["rmse"] < math.radians(5.0)
    assert m["fin_rate_rms"] < p.fins.max_rate


def test_the_cascade_outer_design_is_stable_around_its_inner_loop():
    p = load_params("remus100")
    inner = ls.design_loop(p, "pitch", H, DISTURBANCE["noise_pitch"], integral=True)
    outer = ls.design_depth_outer(p, H, inner, DISTURBANCE["noise_depth"])
    assert outer.poles_max < 1.0 and outer.ms <= ls.MS_MAX and outer.ki > 0
    assert ls.as_design(inner.gains()).filter_tau == pytest.approx(inner.filter_tau)


def test_the_tuners_sensitivity_bound_reads_the_same_loop():
    from auv_experiments import tuning

    p = load_params("remus100")
    d = ls.design_loop(p, "pitch", H, DISTURBANCE["noise_pitch"], integral=True)
    assert ls.peak_sensitivity(p, "pitch", H, d.gains()) == pytest.approx(d.ms, rel=1e-9)
    assert ls.peak_sensitivity(p, "yaw", H, {"kp": 0.01}) == math.inf  # too weak to hold the unstable yaw
    assert tuning.sensitivity_penalty(1.9) == 1.0 and tuning.sensitivity_penalty(2.5) == pytest.approx(6.0)
    assert tuning.sensitivity_penalty(math.inf) == 11.0
