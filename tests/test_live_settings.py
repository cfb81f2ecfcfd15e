"""Live controller settings on the real cores: bumpless PID retuning worked by hand, the RNF's
network bound moved in flight, and the margin check against python-control's closed loop."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from auv_graph.scenario import graph_scenario
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.control_loop import make_loop
from auv_rnf_controller.live_settings import LIVE_MS_MAX, for_loop
from auv_rnf_controller.narma_l2 import NarmaConfig, NarmaL2
from auv_rnf_controller.pid import Pid, PidGains
from auv_rnf_controller.settings import SECTIONS
from auv_vehicles.models import channel_sign, steering_model

H = 0.05


def _obs(k: int, y: float, ref: float = 0.0) -> Observation:
    return Observation(k=k, t=k * H, ref=ref, meas=Measurements(pitch=y), ref_preview=())


def test_a_pi_retuned_in_flight_goes_on_from_its_output():
    """Constant error e: each step adds h·Ki·e; after the retune the output goes on from where it was
    (v(k+1) = v(k) + h·Ki_old·e, the old gain's integration of step k), and only then with the new gains."""
    kp0, ki0, kp1, ki1, e = 2.0, 0.5, 6.0, 1.5, 0.1
    pid = Pid("pitch", PidGains(kp=kp0, ki=ki0), H, u_max=1e9, plant_sign=1.0)
    v = [pid.step(_obs(k, 0.0, ref=e)).u for k in range(5)]
    np.testing.assert_allclose(v, [kp0 * e + k * H * ki0 * e for k in range(5)], rtol=1e-12)
    pid.retune(PidGains(kp=kp1, ki=ki1))
    after = [pid.step(_obs(5 + k, 0.0, ref=e)).u for k in range(3)]
    expected = [v[-1] + H * ki0 * e + k * H * ki1 * e for k in range(3)]
    np.testing.assert_allclose(after, expected, rtol=1e-12)
    assert abs(after[0] - v[-1]) < 0.01 * abs((kp1 - kp0) * e)  # without the transfer it jumps by ΔKp·e


def test_a_retuned_derivative_keeps_the_output_where_it_was():
    """y moves, then holds: with dy = 0 the filtered derivative only decays, D(k+1) = (1 − a)·D(k),
    a = h/(τ + h), τ = Td/N. The step after the retune differs from the old gains' next step only by
    that decay with the new filter (the integrator took up the rest)."""
    g0, g1 = PidGains(kp=2.0, ki=0.4, kd=1.0), PidGains(kp=3.0, ki=0.4, kd=2.5)
    a_pid, b_pid = (Pid("pitch", g0, H, u_max=1e9, plant_sign=1.0) for _ in range(2))
    ys = [0.0, 0.02, 0.05, 0.07, 0.07]
    for k, y in enumerate(ys):
        out = a_pid.step(_obs(k, y))
        b_pid.step(_obs(k, y))
    v_k, d_k = out.u, a_pid.d_term
    a_pid.retune(g1)
    new = a_pid.step(_obs(5, 0.07)).u
    old = b_pid.step(_obs(5, 0.07)).u

    def a(g: PidGains) -> float:
        return H / (g.kd / g.kp / g.derivative_filter + H)

    d1 = d_k * g1.kd / g0.kd
    np.testing.assert_allclose(new - old, -a(g1) * d1 + a(g0) * d_k, rtol=1e-9, atol=1e-15)
    assert abs(new - v_k) < abs(old - v_k) + abs(d1 - d_k)


def test_a_pd_has_no_integrator_to_take_the_jump():
    pid = Pid("pitch", PidGains(kp=2.0), H, u_max=1e9, plant_sign=1.0)
    before = pid.step(_obs(0, 0.0, ref=0.1)).u
    pid.retune(PidGains(kp=3.0))
    assert pid.step(_obs(1, 0.0, ref=0.1)).u - before == pytest.approx(0.1)


def test_the_network_bound_lowered_in_flight_is_reached_at_its_rate():
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, n_exo=1, n_x=1, n_hidden=3, d=1))
    phi = np.zeros(net.config.n_features)
    got = net.control(phi, target=5.0, u_prev=0.1, u_min=0.0, u_max=0.0, du_max=0.01).u
    assert got == pytest.approx(0.09)  # not 0.0 at once: a live u_nn_max cut is no bump
    assert net.control(phi, target=-5.0, u_prev=-0.1, u_min=-0.02, u_max=0.02, du_max=0.01).u == pytest.approx(-0.09)


def _live(name: str):
    scn = graph_scenario(name, sections=SECTIONS)
    loop = make_loop(scn, strict=True, timeout=0.5)
    return scn, loop, for_loop(loop, scn)


def _python_control_ms(p, kp: float, ki: float, kd: float, n: float) -> float:
    """Peak sensitivity of the paper's yaw loop closed by a PID, built with python-control (inf: unstable)."""
    m = steering_model(p)
    plant = control.ss(m.A, m.B.reshape(-1, 1), [[0.0, 0.0, 1.0]], 0.0)
    servo = control.tf([1.0], [p.fins.time_constant, 1.0])
    g = control.c2d(control.ss2tf(channel_sign(p, "yaw") * plant * servo), H, "zoh")
    z = control.tf([1.0, 0.0], [1.0], H)
    tau = kd / kp / n
    a = H / (tau + H)
    loop = g * (kp + ki * H / (z - 1) + kd * a / H * (z - 1) / (z - (1 - a)))
    if np.max(np.abs(control.feedback(loop, 1).poles())) >= 1.0:
        return math.inf
    w = np.logspace(-5, 0, 4000) * math.pi / H
    mag = np.abs(1.0 / (1.0 + loop(np.exp(1j * w * H))))
    return float(mag.max())


def test_the_margin_check_refuses_what_python_control_calls_unsafe():
    scn, loop, live = _live("yaw-random-pid-tuned")
    p = scn.design_params()
    g = loop.ctrl.gains
    now = _python_control_ms(p, g.kp, g.ki, g.kd, g.derivative_filter)
    verdicts = []
    for kp in (0.5, 1.0, 2.0, 5.0, 20.0, 40.0, 80.0, 160.0):
        ms = _python_control_ms(p, kp, g.ki, g.kd, g.derivative_filter)
        if math.isfinite(ms) and abs(ms / LIVE_MS_MAX - 1.0) < 0.05:
            continue  # too near the bound for two frequency grids to agree
        safe = math.isfinite(ms) and (ms <= LIVE_MS_MAX or ms <= now)
        why, _ = live.change({"yaw.kp": kp})
        assert (why is None) == safe, (kp, ms, why)
        verdicts.append(safe)
        if why is None:
            live.change({"yaw.kp": g.kp})
    assert True in verdicts and False in verdicts  # the grid crosses the bound


def test_a_change_may_add_margin_to_a_loop_already_past_the_bound():
    _, loop, live = _live("depth-random-pid-tuned")  # the paper's plain cascade: M_s 3.5
    start = live.channels["depth"].margin({})
    assert start > LIVE_MS_MAX
    outer_ki = loop.ctrl.outer.gains.ki
    why, changed = live.change({"depth.outer.ki": 0.8 * outer_ki})  # less integral action: more margin
    assert why is None and live.channels["depth"].margin({}) < start
    why, _ = live.change({"depth.outer.ki": 1.5 * outer_ki})
    assert why is not None and "peak sensitivity" in why
    assert loop.ctrl.outer.gains.ki == pytest.approx(0.8 * outer_ki)  # the refusal changed nothing


def test_refusals_change_nothing_and_are_counted():
    _, loop, live = _live("yaw-random-rnf")
    rnf = loop.ctrl
    before = rnf.config
    for values, words in [({"yaw.rnf.window": 10}, "read-only in flight"),
                          ({"yaw.rnf.u_nn_max": 1.0}, "must be in"),
                          ({"yaw.kp": math.nan}, "finite"),
                          ({"yaw.kpp": 1.0}, "not a controller setting"),
                          ({"yaw.rnf.u_nn_max": 0.05, "yaw.kp": 1e-3, "yaw.kd": 0.0}, "unstable")]:
        why, changed = live.change(values)
        assert why is not None and words in why and changed == []
    assert rnf.config == before
    st = loop.status()
    assert st["rejected_settings"] == 5.0 and st["setting_changes"] == 0.0 and "unstable" in st["setting"]


def test_an_accepted_change_acts_from_the_next_step_and_shows_in_the_status():
    _, loop, live = _live("yaw-random-rnf")
    why, changed = live.change({"yaw.rnf.learning": False, "yaw.rnf.u_nn_max": 0.05})
    assert why is None and len(changed) == 2
    assert loop.ctrl.config.online is False and loop.ctrl.config.u_nn_max == 0.05
    st = loop.status()
    assert st["setting_changes"] == 2.0 and "yaw.rnf.learning True -> False" in st["setting"]
    assert live.current("yaw.rnf.u_nn_max") == 0.05


def test_vehicle_mode_counts_each_channels_changes_in_its_own_loop():
    _, loop, live = _live("vehicle-lawnmower-rnf")
    why, _ = live.change({"depth.outer.ki": 0.9 * loop.loops["depth"].ctrl.outer.gains.ki})
    assert why is None
    st = loop.status()
    assert st["depth.setting_changes"] == 1.0 and st["yaw.setting_changes"] == 0.0


def test_the_paper_table3_rudder_is_unstable_in_the_linear_loop_so_it_only_takes_a_fix():
    """Table 3's rudder PID (Kp 13, Kd 8 on the servo alone) is unstable on the linear loop, as
    python-control's closed loop says; no change that keeps it unstable is taken."""
    scn, _, live = _live("rudder-sine-pid-table3")
    p = scn.design_params()
    servo = control.c2d(control.tf([1.0], [p.fins.time_constant, 1.0]), H, "zoh")
    z = control.tf([1.0, 0.0], [1.0], H)

    def unstable(kp: float, ki: float, kd: float) -> bool:
        a = H / (kd / kp / 10.0 + H) if kd else 1.0
        c = kp + ki * H / (z - 1) + (kd * a / H * (z - 1) / (z - (1 - a)) if kd else 0)
        return bool(np.max(np.abs(control.feedback(servo * c, 1).poles())) >= 1.0)

    assert unstable(13.0, 4.8, 8.0) and not unstable(1.0, 0.5, 0.0)
    assert live.channels["rudder"].margin({}) == math.inf
    why, _ = live.change({"rudder.ki": 5.0})
    assert why is not None and "unstable" in why
    why, _ = live.change({"rudder.kp": 1.0, "rudder.kd": 0.0, "rudder.ki": 0.5})
    assert why is None and math.isfinite(live.channels["rudder"].margin({}))
