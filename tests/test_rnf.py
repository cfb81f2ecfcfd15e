"""RNF controller: settings validation, the PD part, pre-training, online NN, fallback, save/load.

The closed-loop tests use a self-contained copy of the ``paper`` steering model (open-loop
unstable, pole near +0.48 s⁻¹) with a fin servo, so they do not depend on the simulator.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from auv_rnf_controller.base import ControlOutput, Measurements, Observation
from auv_rnf_controller.narma_l2 import NarmaL2
from auv_rnf_controller.rnf import Recorder, RnfConfig, RnfController, _Rows, pretrain

# Steering model of the `paper` set: x = [v, r, ψ], input rudder, disturbance yaw moment.
A = np.array([[-0.3776720296, -0.9509781706, 0.0], [-1.8702318906, -1.5892439006, 0.0], [0.0, 1.0, 0.0]])
B = np.array([0.1216998263, -0.4130544603, 0.0])
E = np.array([0.0005740615, 0.0060427525, 0.0])
SIGN = -1.0  # a positive rudder turns the bow to port
FIN_MAX, FIN_RATE, FIN_TAU = math.radians(25.0), math.radians(30.0), 0.1
DT, SUB = 0.05, 5


class YawPlant:
    """Exact ZOH steering model at 0.01 s, fin servo (lag, rate limit, saturation), Gauss–Markov moment."""

    def __init__(self, seed: int, moment_sigma: float = 10.0, psi0: float = 0.0, r0: float = 0.0) -> None:
        # Note: the fins saturate for any heading error above ~2.5°, and from about 5° the
        # saturated, rate-limited loop runs away (the plant is open-loop unstable).
        h = DT / SUB
        aug = np.zeros((5, 5))
        aug[:3, :3], aug[:3, 3], aug[:3, 4] = A, B, E
        phi = expm(aug * h)
        self.Ad, self.Bd, self.Ed = phi[:3, :3], phi[:3, 3], phi[:3, 4]
        self.h, self.rng, self.sigma = h, np.random.default_rng(seed), moment_sigma
        self.x = np.array([0.0, r0, psi0])
        self.fin, self.moment = 0.0, 0.0

    def step(self, cmd: float) -> None:
        a = math.exp(-self.h / 5.0)
        for _ in range(SUB):
            cmd_c = min(max(cmd, -FIN_MAX), FIN_MAX)
            change = (1.0 - math.exp(-self.h / FIN_TAU)) * (cmd_c - self.fin)
            self.fin = min(max(self.fin + min(max(change, -FIN_RATE * self.h), FIN_RATE * self.h), -FIN_MAX),
                           FIN_MAX)
            self.moment = a * self.moment + self.sigma * math.sqrt(1 - a * a) * self.rng.standard_normal()
            self.x = self.Ad @ self.x + self.Bd * self.fin + self.Ed * self.moment


def run(ctrl: RnfController | None, ref, seconds: float, seed: int, psi0: float = 0.0,
        preview: int = 10, moment_sigma: float = 10.0, r0: float = 0.0) -> dict[str, np.ndarray | list]:
    plant = YawPlant(seed, moment_sigma, psi0, r0)
    n = int(round(seconds / DT))
    refs = np.array([ref(k * DT) for k in range(n + preview + 1)])
    out: dict = {"y": np.zeros(n), "ref": refs[:n], "u": np.zeros(n), "status": []}
    for k in range(n):
        y = float(plant.x[2])
        obs = Observation(k=k, t=k * DT, ref=float(refs[k]), meas=Measurements(yaw=y),
                          ref_preview=tuple(refs[k + 1:k + 1 + preview]))
        res = ctrl.step(obs) if ctrl is not None else ControlOutput(0.0)
        out["y"][k], out["u"][k] = y, res.u
        out["status"].append(res.status)
        plant.step(res.u)
    return out


def rmse(res: dict, start: int = 400) -> float:
    return float(np.sqrt(np.mean((res["ref"][start:] - res["y"][start:]) ** 2)))


def sine(t: float) -> float:
    return math.radians(15.0) * math.sin(2 * math.pi * t / 40.0)


def excitation(t: float) -> float:
    return math.radians(4.0) * (math.sin(0.21 * t) + 0.5 * math.sin(0.53 * t + 1.0))


# ----- settings ---------------------------------------------------------------------


def test_config_from_dict_round_trip_and_int_for_float():
    cfg = RnfConfig.from_dict({"kp": 12, "nn_period": 4, "alpha": None, "y_level": True, "channel": "pitch"})
    assert cfg.kp == 12.0 and isinstance(cfg.kp, float) and cfg.nn_period == 4
    assert RnfConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.nn_dt == pytest.approx(4 * cfg.dt)


@pytest.mark.parametrize("d, key", [
    ({"kpp": 1.0}, "kpp"), ({"kp": -1.0}, "kp"), ({"nn_period": 0}, "nn_period"),
    ({"nn_period": 2.0}, "nn_period"), ({"mode": "auto"}, "mode"), ({"channel": "roll"}, "channel"),
    ({"rho": 1.5}, "rho"), ({"window": 5}, "window"), ({"y_level": "yes"}, "y_level"),
    ({"online": 1}, "online"), ({"dt": 0.0}, "dt"), ({"kd": float("inf")}, "kd"),
    ({"online_delta0": 0.01, "online_delta_max": 0.005}, "online_delta0"), ({"g_max": 0.01}, "g_max"),
    ({"derivative": "reference"}, "derivative"), ({"sat_max": 0.0}, "sat_max"),
])
def test_config_rejects_bad_keys_and_values_naming_them(d, key):
    with pytest.raises(ValueError, match=rf"\b{key}\b"):
        RnfConfig.from_dict(d)


def test_unknown_key_message_lists_allowed_keys():
    with pytest.raises(ValueError, match="rnf.gain: unknown key; known: .*kp.*kd"):
        RnfConfig.from_dict({"gain": 1.0})


def test_network_structure_must_match_the_settings():
    other = NarmaL2(RnfConfig(n_y=2).network_config())
    with pytest.raises(ValueError, match="structure"):
        RnfController(RnfConfig(), SIGN, other)


# ----- the PD part ------------------------------------------------------------------


def obs(k: int, y: float, ref: float = 0.0, preview: tuple = ()) -> Observation:
    return Observation(k=k, t=k * DT, ref=ref, meas=Measurements(yaw=y), ref_preview=preview)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_pd_part_follows_eq6_with_the_plant_sign(sign):
    cfg = RnfConfig(mode="pd", kp=10.0, kd=7.0, r_decay=0.01, d_filter_tau=0.1)
    ctrl = RnfController(cfg, sign)
    first = ctrl.step(obs(0, 0.01, ref=0.03))
    assert first.u == pytest.approx(sign * 10.0 * 0.02)
    second = ctrl.step(obs(1, 0.012, ref=0.03))
    rate = (DT / (0.1 + DT)) * (-(0.002) / DT)  # filtered derivative on the measurement
    expected = (10.0 * 0.018 + 7.0 * rate) * math.exp(-0.01 * DT)
    assert second.u == pytest.approx(sign * expected)
    assert second.status["u_r"] == pytest.approx(second.u) and second.status["u_nn"] == 0.0


def test_yaw_error_is_wrapped():
    ctrl = RnfController(RnfConfig(mode="pd", u_max=100.0), 1.0)
    out = ctrl.step(obs(0, math.pi - 0.01, ref=-math.pi + 0.01))
    assert out.u == pytest.approx(10.0 * 0.02)


def test_open_loop_yaw_plant_is_unstable_and_the_pd_part_stabilises_it():
    open_loop = run(None, lambda t: 0.0, 20.0, seed=0, moment_sigma=0.0, r0=0.005)
    assert abs(open_loop["y"][-1]) > 1.0  # the heading runs away with the fins at zero
    pd = run(RnfController(RnfConfig(mode="pd"), SIGN), lambda t: 0.0, 30.0, seed=0, psi0=0.03,
             moment_sigma=0.0, r0=0.005)
    assert np.max(np.abs(pd["y"][-200:])) < math.radians(0.05)


# ----- pre-training and the NN ------------------------------------------------------


@pytest.fixture(scope="module")
def trained() -> NarmaL2:
    cfg = RnfConfig(mode="excite")
    rec = run(RnfController(cfg, SIGN), excitation, 300.0, seed=11)
    u_r = np.array([s["u_r"] for s in rec["status"]])
    return pretrain(RnfConfig(), rec["y"], u_r, rec["u"], SIGN, n_iter=400)


def test_excite_mode_adds_a_held_bounded_dither():
    cfg = RnfConfig(mode="excite", dither_hold=3, nn_period=2)
    rec = run(RnfController(cfg, SIGN), lambda t: 0.0, 6.0, seed=0)
    u_nn = np.array([s["u_nn"] for s in rec["status"]])
    assert np.max(np.abs(u_nn)) <= cfg.dither_amplitude + 1e-12
    np.testing.assert_allclose(u_nn[:6], u_nn[0], rtol=0, atol=1e-15)
    assert abs(u_nn[6] - u_nn[0]) > 1e-6
    assert np.std(u_nn) > 0.3 * cfg.dither_amplitude


def test_pretrained_network_predicts_held_out_closed_loop_data(trained):
    cfg = RnfConfig(mode="pd")
    rec = run(RnfController(cfg, SIGN, trained), sine, 120.0, seed=12)
    errs = np.array([s["nn_pred_err"] for s in rec["status"]])
    errs = errs[np.isfinite(errs)]
    assert errs.size > 1000
    assert np.sqrt(np.mean(errs**2)) < 0.003  # rad over d·Ts = 0.3 s


def test_bias_correction_predicts_the_models_error_under_a_slow_disturbance(trained):
    """bias_tau > 0: the filtered d-step prediction error, subtracted from the aim. Under a
    slowly varying moment the model's error is correlated, so the bias held before each new
    error explains part of it; with bias_tau = 0 the bias stays exactly zero."""
    cfg = RnfConfig(online=False, bias_tau=1.0)
    rec = run(RnfController(cfg, SIGN, trained), sine, 200.0, seed=14)
    err = np.array([s["nn_pred_err"] for s in rec["status"]])
    bias = np.array([s["nn_bias"] for s in rec["status"]])
    new = np.flatnonzero(np.isfinite(err[1:]) & (np.diff(err) != 0)) + 1
    before = bias[new - 1]
    assert new.size > 500 and np.any(before != 0) and rmse(rec) < math.radians(1.0)
    assert np.mean((err[new] - before) ** 2) < 0.75 * np.mean(err[new] ** 2)
    off = run(RnfController(RnfConfig(online=False), SIGN, trained), sine, 20.0, seed=14)
    assert all(s["nn_bias"] == 0.0 for s in off["status"])


def test_rnf_beats_its_pd_part_on_a_sine_and_stays_engaged(trained):
    pd = run(RnfController(RnfConfig(mode="pd"), SIGN), sine, 160.0, seed=13)
    rnf = run(RnfController(RnfConfig(), SIGN, trained), sine, 160.0, seed=13)
    assert rmse(rnf) < 0.7 * rmse(pd)
    assert rnf["status"][-1]["fallback_count"] == 0
    assert np.max(np.abs(rnf["u"])) <= RnfConfig().u_max + 1e-12
    keys = {"u_r", "u_nn", "nn_pred_err", "g", "fallback", "fallback_count", "saturated"}
    assert keys <= set(rnf["status"][-1])
    s = rnf["status"][-1]
    assert s["u_r"] + s["u_nn"] == pytest.approx(rnf["u"][-1])


def test_a_bad_network_trips_the_guard_and_the_pd_part_carries_on(trained):
    bad = trained.copy()
    bad._views(bad.w)["bf"][...] = 40.0  # predicts a huge increment every step
    ctrl = RnfController(RnfConfig(online=False), SIGN, bad)
    rec = run(ctrl, lambda t: 0.0, 60.0, seed=14, psi0=0.02)
    last = rec["status"][-1]
    assert last["fallback"] == 1.0 and last["fallback_count"] >= 1 and last["nn_active"] == 0.0
    assert abs(last["u_nn"]) < 1e-15 and rec["u"][-1] == pytest.approx(last["u_r"])
    assert np.max(np.abs(rec["y"][-200:])) < math.radians(2.0)


def test_aim_uses_the_preview_d_nn_steps_ahead(trained):
    cfg = RnfConfig(online=False)
    i = cfg.d * cfg.nn_period - 1

    def u_nn_after(preview: tuple) -> float:
        ctrl = RnfController(cfg, SIGN, trained)
        for k in range(10):
            ctrl.step(obs(k, 0.0, 0.0, (0.0,) * 10))
        return ctrl.step(obs(10, 0.0, 0.0, preview)).status["u_nn"]

    base = u_nn_after((0.0,) * 10)
    far = list((0.0,) * 10)
    far[i] = 0.01
    near = list((0.0,) * 10)
    near[i - 1] = 0.01
    assert u_nn_after(tuple(far)) != pytest.approx(base)
    assert u_nn_after(tuple(near)) == pytest.approx(base)


def test_reset_makes_runs_repeatable_and_online_learning_changes_the_weights(trained):
    ctrl = RnfController(RnfConfig(), SIGN, trained)
    a = run(ctrl, sine, 30.0, seed=15)
    assert np.any(ctrl.network.get_params() != trained.get_params())
    ctrl.reset()
    b = run(ctrl, sine, 30.0, seed=15)
    np.testing.assert_array_equal(a["u"], b["u"])


def test_network_saved_and_loaded_by_path_gives_the_same_run(trained, tmp_path):
    path = tmp_path / "yaw.npz"
    RnfController(RnfConfig(), SIGN, trained).save_network(path)
    a = run(RnfController(RnfConfig(), SIGN, trained), sine, 20.0, seed=16)
    b = run(RnfController(RnfConfig(), SIGN, str(path)), sine, 20.0, seed=16)
    np.testing.assert_array_equal(a["u"], b["u"])


def test_recorder_keeps_what_pretrain_needs(trained):
    rec = Recorder(RnfController(RnfConfig(mode="excite"), SIGN))
    res = run(rec, excitation, 5.0, seed=17)
    y, u_r, u = rec.record()
    np.testing.assert_array_equal(y, res["y"])
    np.testing.assert_array_equal(u, res["u"])
    np.testing.assert_array_equal(u_r, [s["u_r"] for s in res["status"]])
    rec.reset()
    assert rec.record()[0].size == 0


def test_the_record_is_float64_whatever_the_readings_float_type():
    """float32 readings of pitch (small errors, so no command is clamped to a Python-float limit)
    make every status u_r and command float32; the record still holds them as float64, their exact
    values."""
    rec = Recorder(RnfController(RnfConfig(channel="pitch", mode="pd")))
    pitch = np.float32([0.0, 0.001, 0.003, 0.002])
    outs = [rec.step(Observation(k, k * DT, 0.01, Measurements(pitch=p))) for k, p in enumerate(pitch)]
    assert all(isinstance(o.u, np.float32) and isinstance(o.status["u_r"], np.float32) for o in outs)
    y, u_r, u = rec.record()
    assert y.dtype == u_r.dtype == u.dtype == np.float64
    assert y.tolist() == pitch.tolist() and u.tolist() == [float(o.u) for o in outs]
    assert u_r.tolist() == [float(o.status["u_r"]) for o in outs]


def test_pretrain_rejects_bad_records():
    with pytest.raises(ValueError, match="equal length"):
        pretrain(RnfConfig(), np.zeros(100), np.zeros(99), np.zeros(100), SIGN)
    with pytest.raises(ValueError, match=r"^pretrain: the record has non-finite samples$"):
        pretrain(RnfConfig(), np.full(100, np.nan), np.zeros(100), np.zeros(100), SIGN)


def test_training_window_keeps_the_last_rows_in_order():
    rows = _Rows(4, 2)
    for i in range(11):
        rows.append(np.array([i, -i]), float(i), float(10 * i))
    view = rows.view()
    np.testing.assert_array_equal(view.u, [7.0, 8.0, 9.0, 10.0])
    np.testing.assert_array_equal(view.phi[:, 1], [-7.0, -8.0, -9.0, -10.0])
    np.testing.assert_array_equal(view.target, [70.0, 80.0, 90.0, 100.0])


def test_a_training_window_of_one_row_keeps_the_newest():
    """n = 1: the buffer holds 2 rows and compacts to none kept; the view is always the last row."""
    rows = _Rows(1, 2)
    for i in range(5):
        rows.append(np.array([i, -i]), float(i), float(10 * i))
        view = rows.view()
        assert view.u.tolist() == [float(i)] and view.phi.tolist() == [[i, -i]] and view.target.tolist() == [10.0 * i]


def test_the_fin_rate_guard_falls_back_while_the_fin_runs_at_its_rate_limit(trained):
    step = 0.95 * FIN_RATE * DT  # the measured rudder moves at its rate limit every step

    def observation(k: int, fin: float) -> Observation:
        return Observation(k=k, t=k * DT, ref=0.0, meas=Measurements(yaw=0.0, rudder=fin), ref_preview=(0.0,) * 10)

    status = {}
    for guard in (0.4, 1.0):
        ctrl = RnfController(RnfConfig(online=False, rate_sat_max=guard), SIGN, trained)
        fin = 0.0
        for k in range(200):
            fin += step if k % 20 < 10 else -step
            status[guard] = ctrl.step(observation(k, fin)).status
    assert status[0.4]["rate_frac"] > 0.9 and status[1.0]["rate_frac"] > 0.9
    assert status[0.4]["fallback"] == 1.0 and status[1.0]["fallback"] == 0.0
    with pytest.raises(ValueError, match="rate_sat_max"):
        RnfConfig(rate_sat_max=1.5)


@pytest.mark.parametrize(("variant", "online_g"), [("rprop+", True), ("irprop+", True), ("rprop+", False)])
def test_online_rprop_compares_errors_on_the_same_window(trained, variant, online_g):
    """iRprop+'s revert test needs E(t−1) and E(t) on the same data: the previous weights are
    scored again on the current window, by an independent pass of the loss. Every step gets the
    window's error and gradient (with the online decay; the g part zeroed without ``online_g``),
    starts once the window holds ``online_min_rows`` rows, and moves no weight by more than
    ``online_delta_max``."""
    from auv_rnf_controller.narma_l2 import Dataset

    ctrl = RnfController(RnfConfig(online_rprop=variant, online_g=online_g), SIGN, trained)
    seen: list[tuple] = []
    step = ctrl.opt.step

    def spy(w, grad, error=None):
        data = ctrl.rows.view()
        seen.append((ctrl.opt.prev_error, np.array(w), (data.phi.copy(), data.u.copy(), data.target.copy()),
                     np.array(grad), error))
        return step(w, grad, error)

    ctrl.opt.step = spy
    run(ctrl, sine, 30.0, seed=15)
    assert ctrl.opt.variant == variant and len(seen) > 100
    net, alpha, cfg = ctrl.network, ctrl.config.online_alpha, ctrl.config
    assert len(seen[0][2][2]) == cfg.online_min_rows
    steps = np.array([b[1] - a[1] for a, b in zip(seen[:-1], seen[1:], strict=True)])
    assert np.abs(steps).max() <= cfg.online_delta_max + 1e-15
    g_part = net.subnet_mask("g")
    if not online_g:
        assert np.all(steps[:, g_part] == 0.0) and np.any(steps[:, ~g_part] != 0.0)

    def loss(w, phi, u, target):
        f, g = net.fg_norm(phi, w)
        r = np.ravel(f) + np.ravel(g) * u - target
        return (0.5 * float(r @ r) + 10.0 ** -alpha * float(w @ w)) / len(target)

    for _, w, window, grad, error in seen[-20:]:
        assert error == pytest.approx(loss(w, *window), rel=1e-9)
        full = net.loss_grad(w, Dataset(*window), alpha)[1]
        np.testing.assert_allclose(grad, full if online_g else np.where(g_part, 0.0, full), rtol=1e-12, atol=0)
    if variant == "rprop+":
        return
    for (_, w_prev, _, _, _), (prev_error, _, window, _, _) in zip(seen[-40:-1], seen[-39:], strict=True):
        assert prev_error == pytest.approx(loss(w_prev, *window), rel=1e-9)


# ----- settings, state and status, piece by piece ----------------------------------


def test_network_structure_follows_the_settings():
    from auv_rnf_controller.narma_l2 import NarmaConfig

    cfg = RnfConfig(channel="pitch", n_y=4, n_u=2, n_r=3, n_hidden=7, d=2, increments=False, g_min=0.1)
    assert cfg.network_config() == NarmaConfig(n_y=4, n_u=2, n_exo=1, n_x=3, n_hidden=7, d=2, increments=False,
                                               y_level=True, g_sign=1.0, g_min=0.1)
    assert RnfConfig().network_config().y_level is False  # yaw: no heading level in φ
    assert RnfConfig(y_level=True).network_config().y_level is True
    assert RnfConfig(channel="depth", y_level=False).network_config().y_level is False
    assert RnfConfig(online_delta0=0.005, online_delta_max=0.005).online_delta0 == 0.005  # equal is allowed
    with pytest.raises(ValueError, match="g_max"):
        RnfConfig(g_min=1.0, g_max=1.0)


def test_plant_sign_defaults_to_plus_one_and_must_be_a_unit(tmp_path):
    assert RnfController(RnfConfig(mode="pd")).sign == 1.0
    with pytest.raises(ValueError, match=r"^rnf: plant_sign must be \+1 or -1, got 0\.5$"):
        RnfController(RnfConfig(), 0.5)
    with pytest.raises(ValueError, match=r"^rnf: no network to save$"):
        RnfController(RnfConfig(mode="pd")).save_network(tmp_path / "none.npz")


def test_training_window_is_full_right_after_it_compacts():
    rows = _Rows(4, 1)
    for i in range(12):
        rows.append(np.array([float(i)]), float(i), 0.0)
        assert rows.view().u.tolist() == [float(j) for j in range(max(0, i - 3), i + 1)]


def test_status_before_the_network_has_acted(trained):
    s = RnfController(RnfConfig(online=False), SIGN, trained).step(obs(0, 0.0, ref=0.01)).status
    assert s["e"] == pytest.approx(0.01, rel=1e-12) and s["u_nn"] == 0.0 and s["nn_bias"] == 0.0
    assert (s["fallback"], s["fallback_count"], s["nn_active"], s["saturated"], s["rate_frac"]) == (0, 0, 1, 0, 0)
    assert all(math.isnan(s[k]) for k in ("nn_pred_err", "nn_pred_rms", "g", "g_norm"))
    assert RnfController(RnfConfig(), SIGN).step(obs(0, 0.0)).status["nn_active"] == 0.0  # no network
    assert RnfController(RnfConfig(mode="pd"), SIGN, trained).step(obs(0, 0.0)).status["nn_active"] == 0.0


# (fallback before, pred_n, RMS prediction error, saturated share, fin-rate share, g_norm, finite, rate_sat_max, bad)
GUARD_CASES = [
    (False, 1, 0.0095, 0.0, 0.0, 1.0, True, 0.5, False),
    (True, 1, 0.0095, 0.0, 0.0, 1.0, True, 0.5, True),  # once tripped, 0.7·0.01 to let go
    (True, 1, 0.0069, 0.0, 0.0, 1.0, True, 0.5, False),
    (False, 1, 0.0101, 0.0, 0.0, 1.0, True, 0.5, True),
    (False, 1, 0.01, 0.0, 0.0, 1.0, True, 0.5, False),  # exactly at the limit
    (False, 0, 1.0, 0.0, 0.0, 1.0, True, 0.5, False),  # no prediction error yet
    (False, 1, 0.0, 0.0, 0.0, 0.05, True, 0.5, False),  # g at g_min ...
    (False, 1, 0.0, 0.0, 0.0, 50.0, True, 0.5, False),  # ... and at g_max: inside
    (False, 1, 0.0, 0.0, 0.0, 0.0499, True, 0.5, True),
    (False, 1, 0.0, 0.0, 0.0, 50.01, True, 0.5, True),
    (False, 1, 0.0, 0.0, 0.0, 1.0, False, 0.5, True),  # non-finite answer
    (False, 1, 0.0, 0.05, 0.0, 1.0, True, 0.5, False),
    (False, 1, 0.0, 0.051, 0.0, 1.0, True, 0.5, True),
    (True, 1, 0.0, 0.04, 0.0, 1.0, True, 0.5, True),
    (False, 1, 0.0, 0.0, 0.5, 1.0, True, 0.5, False),
    (False, 1, 0.0, 0.0, 0.51, 1.0, True, 0.5, True),
    (True, 1, 0.0, 0.0, 0.4, 1.0, True, 0.5, True),
    (True, 1, 0.0, 0.0, 0.8, 1.0, True, 1.0, False),  # rate_sat_max 1.0: that check is off
    (False, 1, 0.0, 0.0, 1.0, 1.0, True, 1.0, False),
]


@pytest.mark.parametrize(("fallback", "pred_n", "rms", "sat", "rate", "g", "ok", "rate_sat_max", "bad"), GUARD_CASES)
def test_the_guard_thresholds_and_their_hysteresis(fallback, pred_n, rms, sat, rate, g, ok, rate_sat_max, bad):
    """pred_err_max 0.01, sat_max 0.05, g in [0.05, 50]; each limit times 0.7 while in fallback."""
    ctrl = RnfController(RnfConfig(rate_sat_max=rate_sat_max), SIGN)
    ctrl.fallback, ctrl.pred_n, ctrl.pred_ms, ctrl.sat_frac, ctrl.rate_frac = fallback, pred_n, rms**2, sat, rate
    assert math.sqrt(rms**2) == rms
    assert ctrl._guard(g, ok) is (not bad) and ctrl.fallback is bad


def test_the_guard_counts_entries_into_fallback():
    ctrl = RnfController(RnfConfig(), SIGN)
    counts = []
    for g in (1.0, 0.0, 0.0, 1.0, 0.0):
        ctrl._guard(g, True)
        counts.append(ctrl.fallback_count)
    assert counts == [0, 1, 1, 1, 2]


class _Script:
    """Stands in for NarmaL2.control: answers u, f, g as told, records what it was asked."""

    def __init__(self, answers) -> None:
        self.answers, self.calls = list(answers), []

    def __call__(self, phi, target, u_prev, lam, u_min, u_max, du_max):
        from auv_rnf_controller.narma_l2 import ControlResult

        self.calls.append({"target": target, "u_prev": u_prev, "lam": lam, "u_min": u_min, "u_max": u_max,
                           "du_max": du_max})
        u, f, g = self.answers[min(len(self.calls) - 1, len(self.answers) - 1)]
        return ControlResult(u, f, g, 1.0, saturated=False)


def _scripted(answers, **kw) -> tuple[RnfController, _Script]:
    """A one-lag controller (φ complete from the first NN step) whose network answers a script."""
    cfg = RnfConfig(online=False, n_y=1, n_u=1, n_r=1, **kw)
    ctrl = RnfController(cfg, 1.0, NarmaL2(cfg.network_config(), seed=0))
    script = _Script(answers)
    ctrl.network.control = script
    return ctrl, script


@pytest.mark.parametrize(("preview", "ref", "y", "want"), [
    ((0.0, 0.01, 0.02, 0.03, 0.04, 0.05), 0.0, 0.0, 0.03),  # y_r(k+d): preview index d·nn_period − 1 = 5 ... 3
    ((0.0, 0.02), 0.01, 0.0, 0.02 - 0.8 * 0.01),  # shorter preview: its last sample
    ((), 0.01, 0.0, 0.01 - 0.8 * 0.01),  # none: the reference now
    ((math.pi - 0.01,) * 6, math.pi - 0.01, -math.pi + 0.01, -0.02 * (1 - 0.8)),  # both errors wrapped
])
def test_the_network_aims_at_the_previewed_reference_model(preview, ref, y, want):
    """The first NN step asks for y*(k+d) − y(k) = (y_r(k+d) − y(k)) − ρ e(k), with d = 2,
    nn_period 2 (preview index 3), ρ = 0.8; u_NN within ±u_nn_max, moving ≤ du_nn_max from 0."""
    ctrl, script = _scripted([(0.0, 0.0, 1.0)], d=2)
    ctrl.step(Observation(0, 0.0, ref, Measurements(yaw=y), preview))
    call = script.calls[0]
    assert call["target"] == pytest.approx(want, abs=1e-12)
    c = ctrl.config
    assert (call["u_prev"], call["lam"], call["u_min"], call["u_max"], call["du_max"]) == \
        (0.0, c.lam_du, -c.u_nn_max, c.u_nn_max, c.du_nn_max)


def test_level_models_aim_at_the_level():
    ctrl, script = _scripted([(0.0, 0.0, 1.0)], channel="pitch", increments=False, d=2)
    ctrl.step(Observation(0, 0.0, 0.1, Measurements(pitch=0.04), (0.1,) * 6))
    assert script.calls[0]["target"] == pytest.approx(0.04 + 0.06 - 0.8 * 0.06)


@pytest.mark.parametrize("increments", [True, False])
def test_prediction_error_bias_and_training_rows_from_a_scripted_network(increments):
    """The network predicts ŷ = f + g·u_NN = 0.002 + 0.5·0.001 at every NN step; two NN steps
    later the error is y(k+d)[− y(k)] − ŷ. Its running mean square starts at (1 − a)·err²,
    a = e^{−nn_dt/τ}; the bias at nn_dt/(τ_b + nn_dt)·err, and the next aim subtracts it. The
    training row holds (φ − mean)/scale, u_NN/u_scale and (target − t_mean)/t_scale."""
    ctrl, script = _scripted([(0.001, 0.002, 0.5)], channel="pitch", d=2, bias_tau=0.5, increments=increments,
                             y_level=True)
    net = ctrl.network
    p = net.config.n_features
    net.phi_now = lambda *a: np.full(p, 0.3)
    net.phi_mean, net.phi_scale = np.full(p, 0.1), np.full(p, 2.0)
    net.t_mean, net.t_scale, net.u_scale = 0.01, 2.0, 0.5
    ys = [0.01 + 0.001 * k * k for k in range(5)]
    statuses = [ctrl.step(Observation(k, k * DT, 0.0, Measurements(pitch=ys[k]), (0.0,) * 6)).status
                for k in range(5)]
    target = ys[4] - (ys[0] if increments else 0.0)
    err = target - (0.002 + 0.5 * 0.001)
    s = statuses[4]
    assert math.isnan(statuses[3]["nn_pred_err"]) and s["nn_pred_err"] == pytest.approx(err, rel=1e-12)
    a = math.exp(-ctrl.config.nn_dt / ctrl.config.pred_err_tau)
    assert s["nn_pred_rms"] == pytest.approx(math.sqrt(1 - a) * abs(err), rel=1e-12)
    bias = ctrl.config.nn_dt / (0.5 + ctrl.config.nn_dt) * err
    assert s["nn_bias"] == pytest.approx(bias, rel=1e-12)
    rows = ctrl.rows.view()
    assert len(rows.u) == 1 and rows.u[0] == pytest.approx(0.001 / 0.5) and rows.phi[0] == pytest.approx([0.1] * p)
    assert rows.target[0] == pytest.approx((target - 0.01) / 2.0, rel=1e-12)
    # This NN step's aim (y_r(k+d) − y(k)) − ρ e(k) [+ y(k)], less the bias just updated.
    aim = -ys[4] + 0.8 * ys[4] + (0.0 if increments else ys[4])
    assert len(script.calls) == 3 and script.calls[2]["target"] == pytest.approx(aim - bias, abs=1e-12)


def test_a_non_finite_answer_trips_the_guard_and_u_nn_returns_at_its_rate_limit():
    """0.05 from the network, then NaN in f (or u): fall back, u_NN back to zero by du_nn_max per NN
    step, no saturation reported, and no NaN prediction error left behind once the answers are finite."""
    du = RnfConfig().du_nn_max
    for bad in ((0.01, math.nan, 1.0), (math.nan, 0.0, 1.0)):
        ctrl, _ = _scripted([(0.05, 0.0, 1.0)] + [bad] * 3 + [(0.0, 0.0, 1.0)])
        u_nn, status = [], []
        for k in range(20):
            status.append(ctrl.step(Observation(k, k * DT, 0.0, Measurements(yaw=0.0), (0.0,) * 6)).status)
            u_nn.append(ctrl.v_nn)
        assert u_nn[0] == 0.05 and status[2]["fallback"] == 1.0 and status[2]["saturated"] == 0.0
        assert u_nn[2] == pytest.approx(0.05 - du) and u_nn[4] == pytest.approx(0.05 - 2 * du)
        assert u_nn[6] == 0.0
        assert math.isfinite(status[-1]["nn_pred_rms"])


@pytest.mark.parametrize(("n_y", "n_u", "n_r"), [(4, 2, 2), (1, 4, 1), (1, 1, 3)])
def test_the_network_acts_once_every_lag_of_phi_is_there(n_y, n_u, n_r):
    """φ needs n_y outputs, n_u − 1 past u_NN and n_r values of u_r: the first NN step with
    all of them is number max(n_y, n_u, n_r)."""
    cfg = RnfConfig(mode="pd", n_y=n_y, n_u=n_u, n_r=n_r)
    ctrl = RnfController(cfg, SIGN, NarmaL2(cfg.network_config(), seed=0))
    g = [ctrl.step(obs(k, 0.001 * k, 0.0, (0.0,) * 10)).status["g"] for k in range(16)]
    first = next(k for k, v in enumerate(g) if math.isfinite(v))
    assert first == cfg.nn_period * (max(n_y, n_u, n_r) - 1)


def test_switched_to_pd_mode_u_nn_is_zero_at_the_next_nn_step():
    """"pd" means u_NN = 0: a controller whose network gave 0.05 and whose config is then replaced
    by one in pd mode (as live settings replace it) commands u_NN = 0 at its next NN step, not a
    ramp back at du_nn_max as a fallback in rnf mode would."""
    ctrl, _ = _scripted([(0.05, 0.0, 1.0)])
    ctrl.step(Observation(0, 0.0, 0.0, Measurements(yaw=0.0), (0.0,) * 6))
    assert ctrl.v_nn == 0.05
    ctrl.config = replace(ctrl.config, mode="pd")
    for k in (1, 2):
        s = ctrl.step(Observation(k, k * DT, 0.0, Measurements(yaw=0.0), (0.0,) * 6)).status
    assert ctrl.v_nn == 0.0 and s["u_nn"] == 0.0 and s["nn_active"] == 0.0


def test_the_histories_do_not_grow_with_the_run():
    """φ needs a fixed number of past samples, so the memory of a long run is that of a short one:
    the output, u_r and u_NN histories are as long after 400 steps as after 40."""
    ctrl = RnfController(RnfConfig(mode="pd"), SIGN)

    def lengths(steps: range) -> tuple[int, int, int]:
        for k in steps:
            ctrl.step(obs(k, 0.001 * k))
        return len(ctrl.y_hist), len(ctrl.r_hist), len(ctrl.n_hist)

    assert lengths(range(40)) == lengths(range(40, 400))


def test_the_pd_part_wraps_heading_steps_and_unwraps_the_heading():
    """Heading crosses ±π by +0.02 rad: the measured rate is 0.02/dt (not 2π), filtered; the internal
    heading continues past π. On pitch a 6 rad step is a 6 rad step."""
    cfg = RnfConfig(mode="pd", r_decay=0.0, d_filter_tau=0.1, u_max=1000.0)
    a = DT / (0.1 + DT)
    yaw = RnfController(cfg, 1.0)
    yaw.step(obs(0, math.pi - 0.01, ref=math.pi - 0.01))
    out = yaw.step(obs(1, -math.pi + 0.01, ref=math.pi - 0.01))
    assert out.u == pytest.approx(10.0 * (-0.02) + 7.0 * a * (-0.02 / DT), rel=1e-9)
    assert yaw.y_unwrapped == pytest.approx(math.pi + 0.01, rel=1e-12)
    pitch = RnfController(replace_cfg(cfg, channel="pitch"), 1.0)
    pitch.step(Observation(0, 0.0, 0.0, Measurements(pitch=3.0)))
    out = pitch.step(Observation(1, DT, 0.0, Measurements(pitch=-3.0)))
    assert out.u == pytest.approx(10.0 * 3.0 + 7.0 * a * (6.0 / DT), rel=1e-9) and pitch.y_unwrapped == -3.0
    pitch.step(Observation(2, 2 * DT, 0.0, Measurements(pitch=0.1)))
    pitch.step(Observation(3, 3 * DT, 0.0, Measurements(pitch=0.45)))
    assert pitch.y_unwrapped == 0.45  # the measurement itself, not 0.1 + (0.45 − 0.1)


def replace_cfg(cfg: RnfConfig, **kw) -> RnfConfig:
    from dataclasses import replace

    return replace(cfg, **kw)


def test_the_derivative_on_the_error_kicks_at_a_reference_step_and_wraps():
    cfg = RnfConfig(mode="pd", r_decay=0.0, derivative="error", d_filter_tau=0.1, u_max=1000.0, channel="pitch")
    a = DT / (0.1 + DT)
    pitch = RnfController(cfg, 1.0)
    pitch.step(Observation(0, 0.0, 0.0, Measurements(pitch=0.0)))
    out = pitch.step(Observation(1, DT, 0.1, Measurements(pitch=0.02)))  # e: 0 → 0.08
    assert out.u == pytest.approx(10.0 * 0.08 + 7.0 * a * (0.08 / DT), rel=1e-9)
    depth = RnfController(replace_cfg(cfg, channel="depth"), 1.0)
    depth.step(Observation(0, 0.0, 1.0, Measurements(depth=0.0)))
    out = depth.step(Observation(1, DT, 6.0, Measurements(depth=0.0)))  # e: 1 → 6 m, not wrapped
    assert out.u == pytest.approx(10.0 * 6.0 + 7.0 * a * (5.0 / DT), rel=1e-9)
    yaw = RnfController(replace_cfg(cfg, channel="yaw"), 1.0)
    yaw.step(obs(0, 0.0, ref=math.pi - 0.01))
    out = yaw.step(obs(1, 0.0, ref=-math.pi + 0.01))  # e crosses ±π by +0.02
    assert out.u == pytest.approx(10.0 * (-math.pi + 0.01) + 7.0 * a * (0.02 / DT), rel=1e-9)


def test_the_pd_decay_counts_from_the_first_step():
    cfg = RnfConfig(mode="pd", r_decay=0.01, kd=0.0)
    ctrl = RnfController(cfg, 1.0)
    first = ctrl.step(Observation(0, 10.0, 0.01, Measurements(yaw=0.0)))
    later = ctrl.step(Observation(1, 12.0, 0.01, Measurements(yaw=0.0)))
    assert first.u == pytest.approx(0.1, rel=1e-12) and later.u == pytest.approx(0.1 * math.exp(-0.02), rel=1e-12)


@pytest.mark.parametrize(("channel", "moving"), [("yaw", "rudder"), ("pitch", "stern"), ("depth", "stern")])
def test_saturation_and_fin_rate_shares_are_first_order_averages(channel, moving):
    """Every command clamped (u_max tiny) and the channel's own fin moving by exactly 0.9·rate_max·dt
    (which counts): both shares are 1 − a^k, a = e^{−dt/τ}, the rate share one step behind; the
    other fin, parked at 0.3, does not count. The u_NN history holds the clamp's share."""
    cfg = RnfConfig(channel=channel, mode="pd", u_max=1e-6)
    ctrl = RnfController(cfg, SIGN)
    step = 0.9 * cfg.rate_max * cfg.dt
    a = math.exp(-cfg.dt / cfg.pred_err_tau)
    for k in range(5):  # ending on an NN step (nn_period 2)
        fins = {"rudder": 0.3, "stern": 0.3, moving: step if k % 2 else 0.0}  # |Δ| exactly the threshold
        meas = Measurements(**{"yaw" if channel == "yaw" else channel: 0.0}, **fins)
        s = ctrl.step(Observation(k, k * DT, 0.01, meas)).status
        assert ctrl.sat_frac == pytest.approx(1 - a ** (k + 1), rel=1e-12) and s["saturated"] == 1.0
        assert s["rate_frac"] == pytest.approx(1 - a**k, rel=1e-12, abs=1e-15)
    assert ctrl.n_hist[-1] == pytest.approx(SIGN * s["u_nn"]) and abs(s["u_nn"]) > 0.01
    calm = RnfController(RnfConfig(channel=channel, mode="pd"), SIGN)
    for k in range(3):
        s = calm.step(Observation(k, k * DT, 0.0, Measurements(rudder=0.3, stern=0.3))).status
    assert s["rate_frac"] == 0.0 and s["saturated"] == 0.0


def test_the_dither_is_seeded_and_held_for_dither_hold_nn_steps(trained):
    def u_nn(seed: int) -> list[float]:
        ctrl = RnfController(RnfConfig(mode="excite", dither_hold=2, seed=seed), SIGN, trained)
        st = [ctrl.step(obs(k, 0.0, 0.0, (0.0,) * 10)).status for k in range(16)]
        assert math.isfinite(st[-1]["nn_pred_err"])  # the network predicts in excite mode too
        return [s["u_nn"] for s in st]

    a = u_nn(5)
    assert a == u_nn(5) and a != u_nn(6) and all(v != 0.0 for v in a)
    assert a[0] == a[3] != a[4] and a[4] == a[7] and abs(a[0]) > 0


def _built_rows(monkeypatch) -> dict:
    """The rows pretrain hands NarmaL2.build (y, u, x), recorded in the dict returned."""
    seen = {}
    build = NarmaL2.build

    def spy(self, y, u, x=None):
        seen.update(y=np.array(y), u=np.array(u), x=np.array(x))
        return build(self, y, u, x)

    monkeypatch.setattr(NarmaL2, "build", spy)
    return seen


def test_pretrain_samples_the_nn_instants_in_positive_coordinates(monkeypatch):
    """Every nn_period-th sample from the first; v_r = sign·u_r, v_NN = sign·(u − u_r); a
    heading is unwrapped, a depth (whose steps pass π) is not."""
    seen = _built_rows(monkeypatch)
    k = np.arange(200)
    depth = np.where(k < 100, 0.0, 10.0) + 0.01 * np.sin(0.1 * k)
    u_r, u = 0.1 * np.cos(0.07 * k), 0.1 * np.cos(0.07 * k) + 0.02 * np.sign(np.sin(0.3 * k))
    pretrain(RnfConfig(channel="depth", nn_period=2), depth, u_r, u, -1.0, n_iter=0)
    np.testing.assert_array_equal(seen["y"], depth[::2])
    np.testing.assert_array_equal(seen["x"], -u_r[::2])
    np.testing.assert_array_equal(seen["u"], -(u - u_r)[::2])
    heading = 0.05 * k + 3.0
    pretrain(RnfConfig(nn_period=2), (heading + math.pi) % (2 * math.pi) - math.pi, u_r, u, 1.0, n_iter=0)
    np.testing.assert_allclose(seen["y"], heading[::2], atol=1e-9)


def test_pretrain_reads_a_float32_record_as_float64(monkeypatch):
    """A float32 record is taken as its float64 values before any arithmetic: the heading is
    unwrapped and u − u_r formed in float64, so the rows equal np.unwrap and the difference of the
    record converted to float64 first."""
    seen = _built_rows(monkeypatch)
    k = np.arange(200)
    heading = ((0.05 * k + 3.0 + math.pi) % (2 * math.pi) - math.pi).astype(np.float32)
    u_r, u = (0.1 * np.cos(0.07 * k)).astype(np.float32), (0.3 * np.sin(0.11 * k)).astype(np.float32)
    pretrain(RnfConfig(nn_period=2), heading, u_r, u, -1.0, n_iter=0)
    y64, ur64, u64 = (a.astype(np.float64) for a in (heading, u_r, u))
    np.testing.assert_array_equal(seen["y"], np.unwrap(y64[::2]))
    np.testing.assert_array_equal(seen["x"], -ur64[::2])
    np.testing.assert_array_equal(seen["u"], -(u64 - ur64)[::2])


def test_pretrain_seed_iterations_and_decay_come_from_the_settings_unless_given():
    k = np.arange(400)
    y = 0.02 * np.sin(0.05 * k)
    u_r, u = 0.1 * np.cos(0.07 * k), 0.1 * np.cos(0.07 * k) + 0.02 * np.sign(np.sin(0.3 * k))
    a = pretrain(RnfConfig(seed=3, pretrain_iters=4), y, u_r, u, SIGN)
    b = pretrain(RnfConfig(seed=0, pretrain_iters=50), y, u_r, u, SIGN, n_iter=4, seed=3)
    np.testing.assert_array_equal(a.w, b.w)
    init = pretrain(RnfConfig(seed=3), y, u_r, u, SIGN, n_iter=0)
    np.testing.assert_array_equal(init.w, NarmaL2(RnfConfig().network_config(), seed=3).w)
    decayed = pretrain(RnfConfig(seed=3, pretrain_iters=4, alpha=-2.0), y, u_r, u, SIGN)
    assert not np.array_equal(decayed.w, a.w)
