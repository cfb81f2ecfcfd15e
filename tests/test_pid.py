"""PID: clamp, anti-windup, derivative on the measurement, yaw wrap, feedforward."""

import math

import pytest

from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.pid import Pid, PidGains


def obs(k, ref, y, channel="pitch", preview=()):
    m = Measurements(**{"pitch": y} if channel == "pitch" else {"yaw": y})
    return Observation(k=k, t=k * 0.05, ref=ref, meas=m, ref_preview=preview)


def test_output_clamped_and_sign_applied():
    pid = Pid("pitch", PidGains(kp=100.0), 0.05, u_max=0.4, plant_sign=-1.0)
    out = pid.step(obs(0, 1.0, 0.0))
    assert out.u == pytest.approx(-0.4)
    assert out.status["saturated"] == 1.0


def test_back_calculation_stops_windup():
    with_aw = Pid("pitch", PidGains(kp=1.0, ki=1.0), 0.05, u_max=0.1, plant_sign=1.0)
    without = Pid("pitch", PidGains(kp=1.0, ki=1.0, tracking_time=1e9), 0.05, u_max=0.1, plant_sign=1.0)
    for k in range(400):
        with_aw.step(obs(k, 1.0, 0.0))
        without.step(obs(k, 1.0, 0.0))
    assert without.i_term > 15.0
    assert with_aw.i_term < 1.0


def test_derivative_acts_on_measurement_not_reference():
    pid = Pid("pitch", PidGains(kp=1.0, kd=1.0), 0.05, u_max=10.0, plant_sign=1.0)
    pid.step(obs(0, 0.0, 0.0))
    out = pid.step(obs(1, 1.0, 0.0))  # reference step, no kick
    assert out.u == pytest.approx(1.0)
    pid.reset()
    pid.step(obs(0, 0.0, 0.0))
    out = pid.step(obs(1, 0.0, 0.01))  # measurement moves: the derivative opposes it
    assert out.u < -0.01


def test_yaw_error_and_derivative_wrap():
    pid = Pid("yaw", PidGains(kp=1.0, kd=1.0), 0.05, u_max=10.0, plant_sign=1.0)
    pid.step(obs(0, math.pi - 0.01, math.pi - 0.01, "yaw"))
    out = pid.step(obs(1, math.pi - 0.01, -math.pi + 0.01, "yaw"))
    # heading crossed ±π by 0.02 rad: error −0.02 (not ~2π), derivative small
    assert abs(out.u) < 2.0


def test_preview_and_rate_feedforward():
    pid = Pid("pitch", PidGains(kp=1.0, preview_steps=2, kff_rate=0.5), 0.05, u_max=10.0, plant_sign=1.0)
    out = pid.step(obs(0, 0.0, 0.0, preview=(0.1, 0.2, 0.3)))
    assert out.u == pytest.approx(0.2 + 0.5 * 0.1 / 0.05)


def test_bad_gains_name_the_key():
    with pytest.raises(ValueError, match="kd"):
        PidGains.from_dict({"kp": 1.0, "kd": -1.0})
    with pytest.raises(ValueError, match="kpp"):
        PidGains.from_dict({"kpp": 1.0})


@pytest.mark.parametrize("kp", [2.0, 0.5])
def test_derivative_filter_is_first_order_with_time_constant_kd_over_kp_n(kp):
    """tf = Kd/(Kp·N) (control_toolbox's convention); a measurement step of −0.1 gives the
    filtered D term a·raw, a = dt/(tf + dt), then decays by (1 − a) per step."""
    kd, n, dt = 0.5, 10.0, 0.05
    pid = Pid("pitch", PidGains(kp=kp, kd=kd, derivative_filter=n), dt, u_max=10.0, plant_sign=1.0)
    pid.step(obs(0, 0.0, 0.0))
    pid.step(obs(1, 0.0, -0.1))
    tf = kd / (kp * n)
    a = dt / (tf + dt)
    raw = -kd * (-0.1) / dt
    assert pid.d_term == pytest.approx(a * raw, rel=1e-12)
    pid.step(obs(2, 0.0, -0.1))
    assert pid.d_term == pytest.approx(a * raw * (1 - a), rel=1e-12)


def test_back_calculation_tracking_time_is_sqrt_ti_td_by_default():
    """Saturated: I ← I + dt·(Ki·e + (v_sat − v)/Tt), Tt = √(Ti·Td), Ti = Kp/Ki, Td = Kd/Kp."""
    kp, ki, kd, dt, umax = 2.0, 0.5, 0.5, 0.05, 0.1  # Ti = 4 s, Td = 0.25 s, Tt = 1 s
    pid = Pid("pitch", PidGains(kp=kp, ki=ki, kd=kd), dt, u_max=umax, plant_sign=1.0)
    pid.step(obs(0, 1.0, 0.0))  # e = 1, D = 0 on the first step, v = Kp·e = 2 > u_max
    tt = math.sqrt((kp / ki) * (kd / kp))
    assert pid.tt == pytest.approx(tt)
    assert pid.i_term == pytest.approx(dt * (ki * 1.0 + (umax - kp * 1.0) / tt), rel=1e-12)
    no_d = Pid("pitch", PidGains(kp=kp, ki=ki), dt, u_max=umax, plant_sign=1.0)
    assert no_d.tt == pytest.approx((kp / ki) / 2.0)


def _fin_obs(k, ref, y, fin):
    return Observation(k=k, t=k * 0.05, ref=ref, meas=Measurements(pitch=y, stern=fin))


def test_anti_windup_sees_the_fin_rate_limit():
    """Kp 1, Ki 2, Tt 0.5 s, no angle clamp; the fin at 0 can move 30°/s · 0.05 s this step.

    The integrator takes dt·(Ki·e + (v_ach − v)/Tt) with v_ach the fin's reach, by hand:
    e = 0.2, v = 0.2, v_ach = 0.0261799 (1.5°): I = 0.05·(0.4 + (0.0261799 − 0.2)/0.5) = 0.0026180.
    """
    gains = PidGains(kp=1.0, ki=2.0, tracking_time=0.5)
    pid = Pid("pitch", gains, 0.05, u_max=10.0, plant_sign=1.0, max_rate=math.radians(30))
    out = pid.step(_fin_obs(0, 0.2, 0.0, fin=0.0))
    assert pid.i_term == pytest.approx(0.05 * (0.4 + (math.radians(1.5) - 0.2) / 0.5), rel=1e-12)
    assert out.u == pytest.approx(0.2) and out.status["saturated"] == 1.0
    # With the fin already there the rate limit does not bind: plain integration.
    pid.reset()
    pid.step(_fin_obs(0, 0.2, 0.0, fin=0.19))
    assert pid.i_term == pytest.approx(0.05 * 0.4, rel=1e-12)


def test_rate_aware_anti_windup_follows_the_plant_sign_and_needs_a_fin():
    gains = PidGains(kp=1.0, ki=2.0, tracking_time=0.5)
    neg = Pid("pitch", gains, 0.05, u_max=10.0, plant_sign=-1.0, max_rate=math.radians(30))
    out = neg.step(_fin_obs(0, 0.2, 0.0, fin=0.0))  # commands −0.2: the fin reaches −1.5°
    assert out.u == pytest.approx(-0.2)
    assert neg.i_term == pytest.approx(0.05 * (0.4 + (math.radians(1.5) - 0.2) / 0.5), rel=1e-12)
    blind = Pid("pitch", gains, 0.05, u_max=10.0, plant_sign=1.0, max_rate=math.radians(30))
    blind.step(_fin_obs(0, 0.2, 0.0, fin=math.nan))  # no fin reading: angle clamp only
    assert blind.i_term == pytest.approx(0.05 * 0.4, rel=1e-12)
    rudder = Pid("yaw", gains, 0.05, u_max=10.0, plant_sign=1.0, max_rate=math.radians(30))
    rudder.step(Observation(0, 0.0, 0.2, Measurements(yaw=0.0, rudder=0.0, stern=0.19)))
    assert rudder.i_term < 0.05 * 0.4 - 1e-3  # the yaw PID reads the rudder, not the stern


def test_bias_is_added_before_the_clamp():
    pid = Pid("pitch", PidGains(kp=1.0), 0.05, u_max=0.3, plant_sign=1.0)
    out = pid.step(obs(0, 0.1, 0.0), bias=0.25)
    assert out.u == pytest.approx(0.3) and out.status["unclamped"] == pytest.approx(0.35)


def test_gains_from_a_mapping_and_their_errors_name_the_path():
    assert PidGains.from_dict({"kp": 2.0, "ki": 0.5, "preview_steps": 3}) == PidGains(kp=2.0, ki=0.5, preview_steps=3)
    with pytest.raises(ValueError, match=r"^pid\.kp: required"):
        PidGains.from_dict({"ki": 0.5})
    with pytest.raises(ValueError, match=r"^pid\.kd: "):
        PidGains.from_dict({"kp": 1.0, "kd": -1.0})
    with pytest.raises(ValueError, match=r"^outer\.kp: required"):
        PidGains.from_dict({}, "outer")
    for dt in (0.0, -0.05):
        with pytest.raises(ValueError, match=r"pid: dt must be > 0 s"):
            Pid("pitch", PidGains(kp=1.0), dt, u_max=0.4, plant_sign=1.0)


def test_a_pi_output_adds_the_integral_to_the_proportional_part():
    """Kp 2, Ki 0.5, error 0.1 held: I = dt·Ki·e after the first step, so the second output is
    Kp·e + I = 0.2 + 0.0025 (unsaturated: no back-calculation)."""
    pid = Pid("pitch", PidGains(kp=2.0, ki=0.5), 0.05, u_max=1.0, plant_sign=1.0)
    assert pid.step(obs(0, 0.1, 0.0)).u == pytest.approx(0.2, rel=1e-12)
    out = pid.step(obs(1, 0.1, 0.0))
    assert out.u == pytest.approx(0.2 + 0.0025, rel=1e-12)
    assert out.status["error"] == pytest.approx(0.1) and out.status["saturated"] == 0.0


def test_without_ki_there_is_no_integrator_even_with_a_tracking_time():
    pid = Pid("pitch", PidGains(kp=100.0, tracking_time=1.0), 0.05, u_max=0.1, plant_sign=1.0)
    for k in range(5):
        assert pid.step(obs(k, 1.0, 0.0)).u == pytest.approx(0.1)
    assert pid.i_term == 0.0
    assert Pid("pitch", PidGains(kp=1.0), 0.05, u_max=0.1, plant_sign=1.0).tt == math.inf


def test_an_infinite_tracking_time_turns_back_calculation_off():
    pid = Pid("pitch", PidGains(kp=10.0, ki=1.0, tracking_time=math.inf), 0.05, u_max=0.1, plant_sign=1.0)
    pid.step(obs(0, 1.0, 0.0))  # saturated: v = 10, v_sat = 0.1
    assert pid.i_term == pytest.approx(0.05 * 1.0, rel=1e-12)


def test_without_kp_the_derivative_is_unfiltered():
    """Kp = 0: no Td = Kd/Kp, so no filter; D is the raw −Kd·Δy/dt = −0.5·(−0.1)/0.05 = 1."""
    pid = Pid("pitch", PidGains(kp=0.0, kd=0.5), 0.05, u_max=10.0, plant_sign=1.0)
    pid.step(obs(0, 0.0, 0.0))
    assert pid.step(obs(1, 0.0, -0.1)).u == pytest.approx(1.0, rel=1e-12)


def test_preview_beyond_the_offered_samples_uses_the_last_and_the_rate_needs_one():
    pid = Pid("pitch", PidGains(kp=1.0, preview_steps=5, kff_rate=0.5), 0.05, u_max=10.0, plant_sign=1.0)
    # Two preview samples: the error uses the last (0.3), the rate the first step (1.1 − 1.0)/dt.
    assert pid.step(obs(0, 1.0, 0.0, preview=(1.1, 1.3))).u == pytest.approx(1.3 + 0.5 * 0.1 / 0.05, rel=1e-9)
    pid.reset()
    assert pid.step(obs(0, 1.0, 0.0, preview=(1.1,))).u == pytest.approx(1.1 + 0.5 * 0.1 / 0.05, rel=1e-9)
    pid.reset()
    assert pid.step(obs(0, 1.0, 0.0)).u == pytest.approx(1.0, rel=1e-12)  # no preview: no rate


def test_the_rudder_pid_reads_the_rudder_for_its_rate_limit():
    gains = PidGains(kp=1.0, ki=2.0, tracking_time=0.5)
    pid = Pid("rudder", gains, 0.05, u_max=10.0, plant_sign=1.0, max_rate=math.radians(30))
    pid.step(Observation(0, 0.0, 0.2, Measurements(rudder=0.0, stern=0.19)))
    assert pid.i_term == pytest.approx(0.05 * (0.4 + (math.radians(1.5) - 0.2) / 0.5), rel=1e-12)


def test_pure_integral_pid_saturates_without_dividing_by_zero():
    """Kp = 0 has no Ti: the tracking time is dt, so a saturated integrator ends each step at
    the limit plus one step's integration, I = u_max + dt·Ki·e = 0.05 + 0.1, and stays there."""
    pid = Pid("pitch", PidGains(kp=0.0, ki=2.0), 0.05, u_max=0.05, plant_sign=1.0)
    assert pid.tt == 0.05
    first = pid.step(obs(0, 1.0, 0.0))
    assert first.u == 0.0 and pid.i_term == pytest.approx(0.1)
    for k in range(1, 50):
        out = pid.step(obs(k, 1.0, 0.0))
        assert out.u == pytest.approx(0.05) and pid.i_term == pytest.approx(0.15)
