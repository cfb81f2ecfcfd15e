"""RNF controller: settings validation, the PD part, pre-training, online NN, fallback, save/load.

The closed-loop tests use a self-contained copy of the ``paper`` steering model (open-loop
unstable, pole near +0.48 s⁻¹) with a fin servo, so they do not depend on the simulator.
"""

from __future__ import annotations

import math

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
    assert last["fallback"] == 1.0 and last["fallback_count"] >= 1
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


def test_pretrain_rejects_bad_records():
    with pytest.raises(ValueError, match="equal length"):
        pretrain(RnfConfig(), np.zeros(100), np.zeros(99), np.zeros(100), SIGN)
    with pytest.raises(ValueError, match="non-finite"):
        pretrain(RnfConfig(), np.full(100, np.nan), np.zeros(100), np.zeros(100), SIGN)


def test_training_window_keeps_the_last_rows_in_order():
    rows = _Rows(4, 2)
    for i in range(11):
        rows.append(np.array([i, -i]), float(i), float(10 * i))
    view = rows.view()
    np.testing.assert_array_equal(view.u, [7.0, 8.0, 9.0, 10.0])
    np.testing.assert_array_equal(view.phi[:, 1], [-7.0, -8.0, -9.0, -10.0])
    np.testing.assert_array_equal(view.target, [70.0, 80.0, 90.0, 100.0])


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


@pytest.mark.parametrize("variant", ["rprop+", "irprop+"])
def test_online_rprop_compares_errors_on_the_same_window(trained, variant):
    """iRprop+'s revert test needs E(t−1) and E(t) on the same data: the previous weights are
    scored again on the current window, by an independent pass of the loss. Rprop+ needs no
    error and the optimiser is built as that variant."""
    ctrl = RnfController(RnfConfig(online_rprop=variant), SIGN, trained)
    seen: list[tuple[float, np.ndarray, np.ndarray]] = []
    step = ctrl.opt.step

    def spy(w, grad, error=None):
        data = ctrl.rows.view()
        seen.append((ctrl.opt.prev_error, np.array(w), (data.phi.copy(), data.u.copy(), data.target.copy())))
        return step(w, grad, error)

    ctrl.opt.step = spy
    run(ctrl, sine, 30.0, seed=15)
    assert ctrl.opt.variant == variant and len(seen) > 100
    if variant == "rprop+":
        return
    net, alpha = ctrl.network, ctrl.config.online_alpha
    for (_, w_prev, _), (prev_error, _, (phi, u, target)) in zip(seen[-40:-1], seen[-39:], strict=True):
        f, g = net.fg_norm(phi, w_prev)
        r = np.ravel(f) + np.ravel(g) * u - target
        decay = 10.0 ** -alpha * float(w_prev @ w_prev)
        assert prev_error == pytest.approx((0.5 * float(r @ r) + decay) / len(target), rel=1e-9)
