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


def test_a_retuned_derivative_gain_rescales_the_filtered_derivative():
    """The filter state is linear in Kd: Kd 2 → 3 multiplies it by 3/2 (and with Ki the integrator takes
    up the difference, so the output holds)."""
    pid = Pid("pitch", PidGains(kp=2.0, ki=0.4, kd=2.0), H, u_max=1e9, plant_sign=1.0)
    for k, y in enumerate([0.0, 0.02, 0.05, 0.07]):
        pid.step(_obs(k, y))
    d, i = pid.d_term, pid.i_term
    assert d != 0.0
    pid.retune(PidGains(kp=2.0, ki=0.4, kd=3.0))
    assert pid.d_term == pytest.approx(1.5 * d, rel=1e-12)
    assert pid.i_term == pytest.approx(i + (d - 1.5 * d), rel=1e-12)


def test_a_pd_has_no_integrator_to_take_the_jump():
    pid = Pid("pitch", PidGains(kp=2.0), H, u_max=1e9, plant_sign=1.0)
    before = pid.step(_obs(0, 0.0, ref=0.1)).u
    pid.retune(PidGains(kp=3.0))
    assert pid.step(_obs(1, 0.0, ref=0.1)).u - before == pytest.approx(0.1)


def _ramp_obs(k: int, e: float, rate: float) -> Observation:
    """y = 0, reference e now and e + rate·h one step ahead: error e, reference rate ``rate``."""
    return Observation(k=k, t=k * H, ref=e, meas=Measurements(pitch=0.0), ref_preview=(e + rate * H,))


def test_a_retuned_rate_feedforward_is_taken_up_by_the_integrator():
    """Constant error 0.1 and reference rate 0.2: v = Kp·e + I + Kff·rate, I grows by h·Ki·e a step.
    Kff 0.5 → 2.0 in flight: the next output is still v(k) + h·Ki·e (= 0.005), not the jump 1.5·0.2."""
    e, rate = 0.1, 0.2
    pid = Pid("pitch", PidGains(kp=2.0, ki=1.0, kff_rate=0.5), H, u_max=1e9, plant_sign=1.0)
    v = [pid.step(_ramp_obs(k, e, rate)).u for k in range(4)]
    np.testing.assert_allclose(v, [0.2 + k * 0.005 + 0.1 for k in range(4)], rtol=1e-12)
    pid.retune(PidGains(kp=2.0, ki=1.0, kff_rate=2.0))
    after = [pid.step(_ramp_obs(4 + k, e, rate)).u for k in range(2)]
    np.testing.assert_allclose(after, [v[-1] + 0.005, v[-1] + 0.010], rtol=1e-12)


def test_a_pi_retuned_to_p_holds_its_integrator_and_a_p_retuned_to_pi_starts_from_zero():
    """Without Ki before or after there is nothing to take the jump: PI (Kp 2, Ki 0.5) for 5 steps at
    e = 0.1 holds I = 5·h·0.5·0.1 = 0.0125; as a P (Kp 3) its output is 3·0.1 + 0.0125 from then on.
    A P (Kp 2) made a PI (Kp 3, Ki 1) steps by ΔKp·e, then integrates h·1·0.1 a step."""
    e = 0.1
    pid = Pid("pitch", PidGains(kp=2.0, ki=0.5), H, u_max=1e9, plant_sign=1.0)
    for k in range(5):
        pid.step(_obs(k, 0.0, ref=e))
    pid.retune(PidGains(kp=3.0))
    np.testing.assert_allclose([pid.step(_obs(5 + k, 0.0, ref=e)).u for k in range(2)], [0.3125, 0.3125],
                               rtol=1e-12)
    p = Pid("pitch", PidGains(kp=2.0), H, u_max=1e9, plant_sign=1.0)
    assert p.step(_obs(0, 0.0, ref=e)).u == pytest.approx(0.2, rel=1e-12)
    p.retune(PidGains(kp=3.0, ki=1.0))
    np.testing.assert_allclose([p.step(_obs(1 + k, 0.0, ref=e)).u for k in range(2)], [0.3, 0.305], rtol=1e-12)


def test_a_retune_before_the_first_step_or_after_a_reset_has_no_jump_to_take_up():
    """No step since the start (or the reset): no last error or reference rate, so the integrator takes
    up nothing and the first step is the new gains' own: Kp·e + Kff·rate = 3·0.1 + 2·0.2 = 0.7, then
    + h·Ki·e = 0.005 a step, as a PID built with them."""
    e, rate = 0.1, 0.2
    fresh, reset = (Pid("pitch", PidGains(kp=2.0, ki=1.0, kff_rate=0.5), H, u_max=1e9, plant_sign=1.0)
                    for _ in range(2))
    for k in range(4):
        reset.step(_ramp_obs(k, e, rate))
    reset.reset()
    for pid in (fresh, reset):
        pid.retune(PidGains(kp=3.0, ki=1.0, kff_rate=2.0))
        assert pid.i_term == 0.0
        np.testing.assert_allclose([pid.step(_ramp_obs(k, e, rate)).u for k in range(2)], [0.7, 0.705], rtol=1e-12)


def test_a_derivative_added_in_flight_starts_from_zero():
    """A P (Kd 0) given Kd 1 while y holds still: the filtered derivative starts at 0 and stays 0."""
    pid = Pid("pitch", PidGains(kp=2.0, ki=0.5), H, u_max=1e9, plant_sign=1.0)
    v0 = pid.step(_obs(0, 0.05)).u  # e = −0.05: −0.1, I then −h·0.5·0.05
    pid.retune(PidGains(kp=2.0, ki=0.5, kd=1.0))
    assert pid.d_term == 0.0
    v1 = pid.step(_obs(1, 0.05)).u
    assert v1 - v0 == pytest.approx(-H * 0.5 * 0.05, rel=1e-12) and pid.d_term == 0.0


def test_the_preview_cannot_change_in_flight():
    pid = Pid("pitch", PidGains(kp=2.0, preview_steps=2), H, u_max=1e9, plant_sign=1.0)
    with pytest.raises(ValueError, match=r"^pid: preview_steps cannot change in flight \(the reference window is "
                                         r"fixed at start\)$"):
        pid.retune(PidGains(kp=2.0, preview_steps=3))
    pid.retune(PidGains(kp=3.0, preview_steps=2))
    assert pid.gains.kp == 3.0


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


def _yaw_plant(p):
    """The paper's yaw plant behind the fin servo, ZOH at the control step, by python-control."""
    m = steering_model(p)
    plant = control.ss(m.A, m.B.reshape(-1, 1), [[0.0, 0.0, 1.0]], 0.0)
    servo = control.tf([1.0], [p.fins.time_constant, 1.0])
    return control.c2d(control.ss2tf(channel_sign(p, "yaw") * plant * servo), H, "zoh")


def _python_control_ms(p, kp: float, ki: float, kd: float, n: float) -> float:
    """Peak sensitivity of the paper's yaw loop closed by a PID, built with python-control (inf: unstable)."""
    return _closed_ms(_yaw_plant(p), kp, ki, kd, kd / kp / n)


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


def _table(live) -> dict:
    return {n: (s.lo, s.hi, s.unit, bool(s.fixed)) for n, s in live.settings.items()}


def test_a_pid_channel_declares_its_gains_with_units_and_ranges():
    _, loop, live = _live("yaw-random-pid-tuned")
    g = loop.ctrl.gains
    assert _table(live) == {
        "yaw.kind": (None, None, "", True),
        "yaw.kp": (0.0, 1000.0, "rad/rad", False), "yaw.ki": (0.0, 1000.0, "rad/(rad·s)", False),
        "yaw.kd": (0.0, 1000.0, "rad·s/rad", False), "yaw.derivative_filter": (0.1, 1000.0, "", False),
        "yaw.kff_rate": (0.0, 1000.0, "rad·s/rad", False), "yaw.preview_steps": (None, None, "steps", True)}
    values = {n: s.value for n, s in live.settings.items()}
    assert values == {"yaw.kind": "pid-tuned", "yaw.kp": g.kp, "yaw.ki": g.ki, "yaw.kd": g.kd,
                      "yaw.derivative_filter": g.derivative_filter, "yaw.kff_rate": g.kff_rate,
                      "yaw.preview_steps": g.preview_steps}
    kp, steps = live.settings["yaw.kp"], live.settings["yaw.preview_steps"]
    assert kp.text() == "the yaw loop: proportional gain [rad/rad]; live: takes effect at the next step"
    assert steps.text().endswith("[steps]; read-only in flight: the reference window is fixed at start")


def test_an_rnf_channel_declares_its_pd_and_network_settings():
    _, loop, live = _live("yaw-random-rnf")
    c, u_max = loop.ctrl.config, math.radians(25.0)
    table = _table(live)
    assert {n: table[n] for n in ("yaw.kp", "yaw.kd", "yaw.d_filter_tau", "yaw.r_decay")} == {
        "yaw.kp": (0.0, 1000.0, "rad/rad", False), "yaw.kd": (0.0, 1000.0, "rad·s/rad", False),
        "yaw.d_filter_tau": (0.0, 10.0, "s", False), "yaw.r_decay": (0.0, 1.0, "1/s", False)}
    assert table["yaw.rnf.u_nn_max"] == (0.0, pytest.approx(u_max), "rad", False)
    assert table["yaw.rnf.du_nn_max"] == (1e-6, pytest.approx(u_max), "rad", False)
    assert table["yaw.rnf.rho"] == (0.0, 1.0, "", False)
    assert table["yaw.rnf.pred_err_max"] == (1e-6, 10.0, "rad", False)
    assert table["yaw.rnf.learning"] == (None, None, "", False) and live.current("yaw.rnf.learning") is True
    for k in ("nn_period", "d", "n_hidden", "window"):
        s = live.settings[f"yaw.rnf.{k}"]
        assert s.value == getattr(c, k) and "the trained network's structure and sampling" in s.fixed
    assert set(table) == {"yaw.kind", "yaw.kp", "yaw.kd", "yaw.d_filter_tau", "yaw.r_decay", "yaw.rnf.u_nn_max",
                          "yaw.rnf.du_nn_max", "yaw.rnf.rho", "yaw.rnf.pred_err_max", "yaw.rnf.learning",
                          "yaw.rnf.nn_period", "yaw.rnf.d", "yaw.rnf.n_hidden", "yaw.rnf.window"}
    assert live.current("yaw.rnf.u_nn_max") == c.u_nn_max and live.current("yaw.kd") == c.kd


def test_the_depth_cascade_names_its_inner_and_outer_loops():
    _, _, live = _live("depth-random-pid-tuned")
    s = live.settings
    assert s["depth.kp"].unit == "rad/rad" and "the depth cascade's inner pitch loop" in s["depth.kp"].description
    assert s["depth.outer.kp"].unit == "rad/m" and s["depth.outer.ki"].unit == "rad/(m·s)"
    assert "the depth cascade's outer depth loop" in s["depth.outer.kd"].description
    _, _, lqi = _live("pitch-sine-lqi")
    assert list(lqi.settings) == ["pitch.kind"] and "LQI gain is solved at start" in \
        lqi.settings["pitch.kind"].description


def _python_control_pd_ms(p, kp: float, kd: float, tau: float) -> float:
    """The paper's yaw loop closed by the RNF's PD (D on the measurement through τ), by python-control."""
    return _closed_ms(_yaw_plant(p), kp, 0.0, kd, tau)


@pytest.mark.parametrize("change", [{"yaw.kp": 4.0}, {"yaw.kd": 3.0}, {"yaw.d_filter_tau": 0.02},
                                    {"yaw.kp": 25.0, "yaw.kd": 12.0}])
def test_the_rnf_pd_margin_is_python_controls_for_each_of_its_settings(change):
    scn, loop, live = _live("yaw-random-rnf")
    c = loop.ctrl.config
    kp, kd, tau = (change.get(f"yaw.{k}", getattr(c, k)) for k in ("kp", "kd", "d_filter_tau"))
    expected = _python_control_pd_ms(scn.design_params(), kp, kd, tau)
    got = live.channels["yaw"].margin(change)
    assert (math.isinf(got) and math.isinf(expected)) or got == pytest.approx(expected, rel=0.02)


def test_a_range_is_inclusive_and_types_are_strict():
    _, loop, live = _live("yaw-random-rnf")
    u_max = live.settings["yaw.rnf.u_nn_max"].hi
    assert live.change({"yaw.rnf.u_nn_max": u_max})[0] is None
    assert live.change({"yaw.rnf.u_nn_max": 0.0})[0] is None
    assert live.change({"yaw.rnf.rho": 1.0})[0] is None and live.change({"yaw.rnf.rho": 0.0})[0] is None
    assert "must be a bool" in live.change({"yaw.rnf.learning": 1})[0]
    assert "finite number" in live.change({"yaw.kp": True})[0]
    assert "finite number" in live.change({"yaw.kp": "5"})[0]
    assert live.change({"yaw.kind": "rnf"}) == (None, [])  # its own value: nothing to change, nothing refused


def test_each_setting_says_what_it_is_and_whether_it_may_change():
    _, _, live = _live("yaw-random-rnf")
    text = {n: s.text() for n, s in live.settings.items()}
    assert text["yaw.kp"] == "the yaw loop: the PD's proportional gain K_P (eq. 6) [rad/rad]; live: takes effect at " \
                             "the next step"
    assert text["yaw.rnf.learning"] == "the yaw loop: online RPROP identification on; live: takes effect at the next step"
    assert text["yaw.rnf.rho"] == "the yaw loop: reference model e(k+d) = rho·e(k); live: takes effect at the next step"
    assert text["yaw.rnf.u_nn_max"].startswith("the yaw loop: largest network command |u_NN| [rad]; live")
    assert text["yaw.rnf.window"] == "the yaw loop: RNF setting window (docs/rnf.md); read-only in flight: the " \
                                     "trained network's structure and sampling"
    assert text["yaw.kind"] == "the yaw controller's kind; read-only in flight: a controller is built at start; " \
                               "restart with another scenario to change it"
    _, _, pid = _live("yaw-random-pid-tuned")
    assert pid.settings["yaw.preview_steps"].text() == "the yaw loop: reference samples the error looks ahead " \
        "[steps]; read-only in flight: the reference window is fixed at start"
    _, _, lqi = _live("pitch-sine-lqi")
    assert lqi.settings["pitch.kind"].description == "the pitch controller's kind (no live settings: the LQI gain " \
        "is solved at start from the scenario's weights)"


def test_a_single_depth_loop_has_depth_units():
    from auv_experiments.suite import scenario_for

    scn = scenario_for("depth", "sine", {"kind": "pid-table3"}, 1, duration=5.0)
    live = for_loop(make_loop(scn, strict=True, timeout=0.5), scn)
    assert live.settings["depth.kp"].unit == "rad/m" and live.settings["depth.ki"].unit == "rad/(m·s)"
    assert "the depth loop" in live.settings["depth.kp"].description


def test_changes_reach_the_controller_and_only_their_own_channel():
    _, loop, live = _live("yaw-random-rnf")
    assert live.change({"yaw.kp": 4.0, "yaw.kd": 3.0})[0] is None
    assert (loop.ctrl.config.kp, loop.ctrl.config.kd) == (4.0, 3.0)
    assert live.change({}) == (None, [])
    _, vloop, vlive = _live("vehicle-lawnmower-rnf")
    assert vlive.current("yaw.kind") == "rnf" and vlive.current("depth.kind") == "rnf"
    why, _ = vlive.change({"depth.kp": 1e-4, "depth.kd": 0.0})
    assert why is not None
    st = vloop.status()
    assert st["depth.rejected_settings"] == 1.0 and st["yaw.rejected_settings"] == 0.0
    assert "yaw.setting" not in st


def test_a_change_that_leaves_the_margin_as_it_is_is_taken_even_past_the_bound():
    _, loop, live = _live("depth-random-pid-tuned")  # M_s 3.5, over the bound
    assert live.channels["depth"].margin({}) > LIVE_MS_MAX
    assert live.change({"depth.outer.kff_rate": 0.1})[0] is None  # the feedforward is not in the loop
    assert loop.ctrl.outer.gains.kff_rate == 0.1


def test_a_table3_rudder_with_nothing_to_change_starts():
    _, _, live = _live("rudder-sine-pid-table3")  # unstable in the linear loop: a params file without changes
    assert live.change({}) == (None, [])


def _closed_ms(plant_tf, kp: float, ki: float, kd: float, tau: float) -> float:
    """M_s of a discrete plant closed by the documented PID, by python-control (inf: unstable)."""
    z = control.tf([1.0, 0.0], [1.0], H)
    c = kp + (ki * H / (z - 1) if ki else 0)
    if kd:
        a = H / (tau + H)
        c = c + kd * a / H * (z - 1) / (z - (1 - a))
    loop = plant_tf * c
    if np.max(np.abs(control.feedback(loop, 1).poles())) >= 1.0:
        return math.inf
    w = np.logspace(-5, 0, 4000) * math.pi / H
    return float(np.max(np.abs(1.0 / (1.0 + loop(np.exp(1j * w * H))))))


@pytest.mark.parametrize("gains", [{"kp": 0.1, "kd": 0.1}, {"kp": 0.3, "kd": 0.5}, {"kp": 0.03, "ki": 0.002}])
def test_the_single_depth_loop_is_python_controls(gains):
    """Table 3's one depth loop (stern planes to depth, positive gain: deeper on −δs·sign) against
    python-control's dive model behind the servo."""
    from auv_rnf_controller.linear_loop import peak_sensitivity
    from auv_vehicles.models import dive_model
    from auv_vehicles.params import load_params

    p = load_params("paper")
    m = dive_model(p)
    plant = control.ss(m.A, m.B.reshape(-1, 1), [[0.0, 0.0, 1.0]], 0.0)
    servo = control.tf([1.0], [p.fins.time_constant, 1.0])
    g = control.c2d(control.ss2tf(channel_sign(p, "depth") * plant * servo), H, "zoh")
    kp, ki, kd = gains["kp"], gains.get("ki", 0.0), gains.get("kd", 0.0)
    expected = _closed_ms(g, kp, ki, kd, kd / kp / 10.0)
    got = peak_sensitivity(p, "depth", H, gains)
    assert math.isfinite(expected) and got == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize("gains", [{"kp": 1.0, "ki": 0.5}, {"kp": 3.0, "ki": 2.0, "kd": 0.05}])
def test_the_rudder_loop_is_the_servo_in_python_control(gains):
    from auv_rnf_controller.linear_loop import peak_sensitivity
    from auv_vehicles.params import load_params

    p = load_params("paper")
    servo = control.c2d(control.tf([1.0], [p.fins.time_constant, 1.0]), H, "zoh")
    kp, ki, kd = gains["kp"], gains.get("ki", 0.0), gains.get("kd", 0.0)
    expected = _closed_ms(servo, kp, ki, kd, kd / kp / 10.0)
    assert peak_sensitivity(p, "rudder", H, gains) == pytest.approx(expected, rel=0.02)


def test_pid_terms_read_a_pid_and_a_pd_by_hand():
    from auv_rnf_controller.linear_loop import pid_terms

    assert pid_terms({"kp": 2.0, "kd": 1.0}) == (2.0, 0.0, 1.0, 0.05)  # τ = Kd/Kp/N, N = 10 by default
    assert pid_terms({"kp": 2.0, "kd": 1.0, "derivative_filter": 5.0}) == (2.0, 0.0, 1.0, 0.1)
    assert pid_terms({"kp": 2.0, "ki": 0.3}) == (2.0, 0.3, 0.0, 0.0)
    assert pid_terms({"kp": 0.0, "kd": 1.0}) == (0.0, 0.0, 1.0, 0.0)  # no Kp: no Td to filter
    assert pid_terms({"kp": 2.0, "kd": 1.0, "d_filter_tau": 0.02}) == (2.0, 0.0, 1.0, 0.02)


def test_the_outer_loops_fin_path_holds_the_restoring_moment_at_steady_state():
    """With an integrating inner pitch loop the pitch settles at its reference, and the stern planes
    then hold the hydrostatic restoring moment: |δs/θ_ref| = W (z_G − z_B) / |M_δ| at z = 1."""
    from auv_rnf_controller.designs import load_tuned_gains
    from auv_rnf_controller.linear_loop import outer_plant
    from auv_vehicles.params import load_params

    p = load_params("paper")
    inner = load_tuned_gains(p)["gains"]["plain"]["pitch"]
    op = outer_plant(p, H, inner)
    near_dc = np.exp(1j * 1e-5)  # at z = 1 itself the depth integrator's pole and zero cancel as 0/0
    dc = np.polyval(op.fin_num, near_dc) / np.polyval(op.fin_den, near_dc)
    restoring = p["W"] * (p["z_G"] - p["z_B"]) / abs(p["M_delta"])
    assert abs(dc) == pytest.approx(restoring, rel=1e-4)


def test_the_cascades_settings_say_which_loop_they_tune():
    _, _, live = _live("depth-random-pid-tuned")
    assert live.settings["depth.kp"].text() == ("the depth cascade's inner pitch loop: proportional gain [rad/rad]; "
                                                "live: takes effect at the next step")
    assert live.settings["depth.outer.kp"].text() == ("the depth cascade's outer depth loop: proportional gain "
                                                      "[rad/m]; live: takes effect at the next step")


def test_a_controller_without_live_parts_and_an_unlisted_kind_declares_only_its_kind():
    """A kind not in the table (here ''), of a controller that is neither a PID nor an RNF: no note to give,
    so the kind's description is the plain one, and nothing else is declared; no margin to check."""
    from auv_rnf_controller.live_settings import ChannelSettings
    from auv_vehicles.params import load_params

    cs = ChannelSettings("yaw", object(), "", load_params("paper"), H)
    assert [(s.name, s.description) for s in cs.settings()] == [("yaw.kind", "the yaw controller's kind")]
    assert math.isnan(cs.margin({})) and cs.problem({"yaw.kp": 1.0}) is None


def test_a_peak_sensitivity_of_exactly_the_bound_may_fly():
    """The refusal is for a peak *above* LIVE_MS_MAX (and above the current one): exactly 3.0 is taken."""
    _, _, live = _live("yaw-random-pid-tuned")
    cs = live.channels["yaw"]
    cs.now = 2.0
    cs.margin = lambda values: LIVE_MS_MAX
    assert cs.problem({"yaw.kp": 1.0}) is None
    cs.margin = lambda values: math.nextafter(LIVE_MS_MAX, 4.0)
    assert "peak sensitivity would be 3.00 (now 2.00)" in cs.problem({"yaw.kp": 1.0})


def test_settings_without_a_loop_to_count_them_still_change():
    """A ChannelSettings made without a loop (loop=None) applies a change and counts nothing."""
    from auv_rnf_controller.live_settings import ChannelSettings, LiveSettings

    scn, loop, _ = _live("yaw-random-pid-tuned")
    live = LiveSettings({"yaw": ChannelSettings("yaw", loop.ctrl, "pid-tuned", scn.design_params(), H)})
    kp = loop.ctrl.gains.kp
    why, changed = live.change({"yaw.kp": 0.9 * kp})
    assert why is None and changed == [f"yaw.kp {kp!r} -> {0.9 * kp!r}"] and loop.ctrl.gains.kp == 0.9 * kp
    assert loop.status()["setting_changes"] == 0.0


def test_a_refusal_of_a_name_no_channel_owns_is_counted_on_every_channel():
    """use_sim_time (a node parameter) refused: counted by both loops of a vehicle."""
    _, vloop, vlive = _live("vehicle-lawnmower-rnf")
    vlive.refuse(["use_sim_time"], "not a controller setting: use_sim_time")
    st = vloop.status()
    assert st["yaw.rejected_settings"] == 1.0 and st["depth.rejected_settings"] == 1.0


def test_refusals_name_every_unknown_key_and_the_range_exactly():
    _, _, live = _live("yaw-random-rnf")
    assert live.change({"yaw.zz": 1.0, "yaw.aa": 2.0})[0] == "not a controller setting: yaw.aa, yaw.zz"
    assert live.change({"yaw.rnf.rho": 2.0})[0] == "yaw.rnf.rho: must be in [0, 1], got 2.0"
    assert live.change({"yaw.kp": 2000.0})[0] == "yaw.kp: must be in [0, 1000] rad/rad, got 2000.0"


def test_a_value_the_controller_refuses_is_refused_with_its_reason(monkeypatch):
    """ChannelSettings.prepare raises ValueError when a controller refuses the values: the change is refused
    with that message, and nothing changes."""
    _, loop, live = _live("yaw-random-rnf")
    before = loop.ctrl.config

    def refuse(values):
        raise ValueError("rnf.kp: refused by the controller")

    monkeypatch.setattr(live.channels["yaw"], "prepare", refuse)
    assert live.change({"yaw.kp": 4.0}) == ("rnf.kp: refused by the controller", [])
    assert loop.ctrl.config == before and loop.status()["rejected_settings"] == 1.0


_THETAS = np.array([1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 3.0])
"""Frequencies (rad/sample) at which the linear loop's transfer functions are compared."""


def _at(num, den, theta=_THETAS) -> np.ndarray:
    z = np.exp(1j * theta)
    return np.polyval(num, z) / np.polyval(den, z)


def test_freq_is_the_polynomial_on_the_unit_circle():
    from auv_rnf_controller.linear_loop import freq

    z = np.exp(1j * _THETAS)
    np.testing.assert_allclose(freq(np.array([1.0, 0.0]), _THETAS), z, rtol=1e-15)
    np.testing.assert_allclose(freq(np.array([2.0, 0.0, 1.0]), _THETAS), 2.0 * z**2 + 1.0, rtol=1e-14)


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_the_fin_angle_per_command_is_the_zero_order_hold_servo(channel):
    """Fin per command, every channel: the first-order servo 1/(τs + 1) held over h, (1 − a)/(z − a),
    a = e^{−h/τ}, whatever the rest of the plant's denominator."""
    from auv_rnf_controller.linear_loop import plant
    from auv_vehicles.params import load_params

    p = load_params("paper")
    a = math.exp(-H / p.fins.time_constant)
    pl = plant(p, channel, H)
    np.testing.assert_allclose(_at(pl.fin_num, pl.den), _at([1.0 - a], [1.0, -a]), rtol=1e-8)


@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_the_loops_plant_is_python_controls(channel):
    """Fin command to output, positive-gain sign folded in: python-control's ZOH of sign · plant · servo."""
    from auv_rnf_controller.linear_loop import plant
    from auv_vehicles.models import dive_model
    from auv_vehicles.params import load_params

    p = load_params("paper")
    servo = control.tf([1.0], [p.fins.time_constant, 1.0])
    if channel == "yaw":
        m, row = steering_model(p), [[0.0, 0.0, 1.0]]
        sys = control.ss(m.A, m.B.reshape(-1, 1), row, 0.0)
    elif channel == "depth":
        m = dive_model(p)
        sys = control.ss(m.A, m.B.reshape(-1, 1), [[0.0, 0.0, 1.0]], 0.0)
    else:
        m = dive_model(p)
        sys = control.ss(m.A[:2, :2], m.B[:2].reshape(-1, 1), [[0.0, 1.0]], 0.0)
    g = control.c2d(control.ss2tf(channel_sign(p, channel) * sys * servo), H, "zoh")
    pl = plant(p, channel, H)
    want = g(np.exp(1j * _THETAS))
    np.testing.assert_allclose(_at(pl.num, pl.den), want, rtol=1e-7)


def test_the_cascades_fin_per_pitch_reference_is_python_controls():
    """The outer plant's fin per pitch reference: servo · C_r / (1 + C · P_θ), the inner PID's reference
    path C_r (no derivative) over the pitch loop closed by C, P_θ the stern command to pitch (servo in
    front), by python-control."""
    from auv_rnf_controller.linear_loop import outer_plant
    from auv_vehicles.models import dive_model
    from auv_vehicles.params import load_params

    p = load_params("paper")
    inner = {"kp": 2.0, "ki": 0.5, "kd": 0.8, "derivative_filter": 10.0}
    tc = p.fins.time_constant
    servo = control.tf([1.0], [tc, 1.0])
    m = dive_model(p)
    pitch = control.ss(m.A[:2, :2], m.B[:2].reshape(-1, 1), [[0.0, 1.0]], 0.0)
    p_theta = control.c2d(control.ss2tf(channel_sign(p, "pitch") * pitch * servo), H, "zoh")
    servo_d = control.c2d(servo, H, "zoh")
    z = control.tf([1.0, 0.0], [1.0], H)
    tau = inner["kd"] / inner["kp"] / inner["derivative_filter"]
    a = H / (tau + H)
    c_r = inner["kp"] + inner["ki"] * H / (z - 1)
    c = c_r + inner["kd"] * a / H * (z - 1) / (z - (1 - a))
    want = servo_d * c_r / (1 + c * p_theta)
    op = outer_plant(p, H, inner)
    np.testing.assert_allclose(_at(op.fin_num, op.fin_den), want(np.exp(1j * _THETAS)), rtol=1e-6)


def test_an_integrator_left_on_the_unit_circle_is_not_a_stable_loop():
    """The rudder loop with a PI whose gains are all but zero: the integrator's pole stays at z = 1
    exactly; marginal is not stable, so no peak sensitivity (inf). Without the integrator the servo's
    pole e^{−h/τ} alone: stable, |S| = 1."""
    from auv_rnf_controller.linear_loop import plant, sensitivity_peak
    from auv_vehicles.params import load_params

    pl = plant(load_params("paper"), "rudder", H)
    assert sensitivity_peak(pl.num, pl.den, {"kp": 0.0, "ki": 1e-300}, H) == math.inf
    assert sensitivity_peak(pl.num, pl.den, {"kp": 0.0}, H) == pytest.approx(1.0, rel=1e-12)
