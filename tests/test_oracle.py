"""The MPC oracle against independent references.

* Its prediction is python-control's: the plant step built here from ``control.c2d`` of
  the channel's model with the servo's exact lag first, run with ``forced_response``;
  and it is the simulator's own next state (the real Vehicle, no disturbance).
* Its QP answer is the optimum that SciPy's SLSQP finds for the same cost, written here
  from the predicted outputs and a fin recursion of its own.
* In closed loop with the real Vehicle: the servo's rate limit and saturation never act,
  a step is reached, a constant moment leaves no offset, and on a short suite run it
  beats the LQI on every channel.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy.optimize import minimize

from auv_graph.contract import fin_command, fin_index, measurement_parts
from auv_graph.schema import ConfigError
from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.vehicle import Vehicle
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.factory import make_controller
from auv_rnf_controller.oracle import DEFAULT_SETTINGS, Oracle
from auv_rnf_controller.settings import check_controller
from auv_vehicles.models import dive_model, steering_model
from auv_vehicles.params import load_params

DT, H = 0.05, 0.01
S = 5
P = load_params("paper")
TRUE_INDEX = {"yaw": [0, 1, 2], "pitch": [3, 4], "depth": [3, 4, 5]}
W_COLS = {"yaw": [0, 1], "pitch": [0], "depth": [0, 1]}


def substep_system(channel: str) -> control.StateSpace:
    """One plant step h, built here: servo δ⁺ = δ + α(c − δ), then x⁺ = A_d x + B_d δ⁺ + E_d w."""
    m = steering_model(P) if channel == "yaw" else dive_model(P)
    idx = {"yaw": [0, 1, 2], "pitch": [0, 1], "depth": [0, 1, 2]}[channel]
    Bc = np.column_stack((m.B[idx], m.E[np.ix_(idx, W_COLS[channel])]))
    d = control.c2d(control.ss(m.A[np.ix_(idx, idx)], Bc, np.eye(len(idx)), 0), H, "zoh")
    Ad, Bd = np.asarray(d.A), np.asarray(d.B)
    alpha = 1.0 - math.exp(-H / P.fins.time_constant)
    n, nw = len(idx), len(W_COLS[channel])
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[:n, n], A[n, n] = Ad, Bd[:, 0] * (1 - alpha), 1 - alpha
    B = np.zeros((n + 1, 1 + nw))
    B[:n, 0], B[n, 0], B[:n, 1:] = Bd[:, 0] * alpha, alpha, Bd[:, 1:]
    out = {"yaw": 2, "pitch": 1, "depth": 2}[channel]
    return control.ss(A, B, np.eye(n + 1)[[out]], np.zeros((1, 1 + nw)), H)


@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_prediction_is_python_controls_forced_response(channel):
    oracle = Oracle(channel, P, DT)
    rng = np.random.default_rng(3)
    n, N = oracle.n, oracle.s.horizon
    z0 = 0.05 * rng.standard_normal(n)
    w = 5.0 * rng.standard_normal(oracle.nw)
    v = 0.2 * rng.standard_normal(oracle.starts.size)
    y = oracle.predict(z0, v, w)
    cmd = np.repeat(oracle.T @ v, S)
    U = np.vstack((cmd, np.tile(w.reshape(-1, 1), (1, cmd.size))))
    resp = control.forced_response(substep_system(channel), T=np.arange(cmd.size + 1) * H,
                                   U=np.hstack((U, U[:, -1:])), X0=z0)
    ref = np.asarray(resp.outputs).ravel()[S::S][:N]
    np.testing.assert_allclose(y, ref, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_one_step_prediction_is_the_simulators_next_state(channel):
    """No disturbance: Φ z + Γ u is the Vehicle's true state one control step later."""
    veh = Vehicle(P, DisturbanceConfig(), seed=0, dt=H)
    oracle = Oracle(channel, P, DT)
    rng = np.random.default_rng(5)
    for k in range(40):
        ts = veh.true_state()
        z = oracle.state(Observation(k, k * DT, 0.0, Measurements(), (), ts))
        u = float(np.clip(z[-1] + 0.9 * oracle.rate_bound * rng.uniform(-1, 1), -oracle.u_max, oracle.u_max))
        for _ in range(S):
            veh.step(fin_command(channel, u))
        nxt = oracle.state(Observation(k + 1, 0.0, 0.0, Measurements(), (), veh.true_state()))
        np.testing.assert_allclose(nxt, oracle.Phi @ z + oracle.Gam * u, rtol=1e-9, atol=1e-12)


def _independent_cost(oracle: Oracle, z0: np.ndarray, r: np.ndarray, v: np.ndarray) -> float:
    s = oracle.s
    u = oracle.T @ v
    y = oracle.predict(z0, v)
    du = np.diff(np.concatenate(([oracle.u_prev], u)))
    return float(s.q_output * np.sum((y - r) ** 2) + s.r_input * np.sum(u**2) + s.r_move * np.sum(du**2))


def _fin_margins(oracle: Oracle, delta0: float, v: np.ndarray) -> np.ndarray:
    """ρ − |u_k − δ_k| at every step and u_max − |u_k|, with the fin's own recursion (≥ 0: feasible)."""
    a = math.exp(-DT / P.fins.time_constant)  # S servo steps of (1 − α) each
    u, delta, out = oracle.T @ v, delta0, []
    for uk in u:
        out += [oracle.rate_bound - abs(uk - delta), oracle.u_max - abs(uk)]
        delta = a * delta + (1 - a) * uk
    return np.array(out)


@pytest.mark.parametrize("channel, step", [("pitch", math.radians(10)), ("yaw", math.radians(20)),
                                           ("depth", 3.0)])
def test_qp_answer_is_the_constrained_optimum(channel, step):
    from dataclasses import replace

    oracle = Oracle(channel, P, DT, replace(DEFAULT_SETTINGS[channel], eps=1e-7, max_iter=20000))
    z0 = np.zeros(oracle.n)
    z0[-1] = -0.1
    r = np.full(oracle.s.horizon, step)
    v, constrained, _ = oracle.plan(z0, r)
    assert constrained  # the unconstrained optimum breaks a bound here: the QP is exercised
    j0 = _independent_cost(oracle, z0, r, np.zeros(v.size))
    best = minimize(lambda x: _independent_cost(oracle, z0, r, x) / j0, np.zeros(v.size), method="SLSQP",
                    constraints=[{"type": "ineq", "fun": lambda x: _fin_margins(oracle, z0[-1], x)}],
                    options={"maxiter": 2000, "ftol": 1e-14})
    assert best.success
    assert np.all(_fin_margins(oracle, z0[-1], v) >= -1e-5)
    j_qp, j_ref = _independent_cost(oracle, z0, r, v), _independent_cost(oracle, z0, r, best.x)
    assert j_qp <= j_ref * (1 + 1e-4) + 1e-12
    unconstrained = oracle.K @ np.concatenate((z0, oracle.w_hat, [oracle.u_prev], r))
    assert _independent_cost(oracle, z0, r, unconstrained) < j_qp  # the bounds cost something


@pytest.mark.parametrize("q_terminal", [0.0, 1.0])
def test_a_held_pitch_at_its_balance_is_kept(q_terminal):
    """At the steady state of a held pitch (fin against the restoring moment, from the parameter
    table) the optimal plan is that fin held, with or without the cost beyond the horizon."""
    from dataclasses import replace

    theta = 0.08
    delta = P["W"] * (P["z_G"] - P["z_B"]) * theta / P["M_delta"]
    oracle = Oracle("pitch", P, DT, replace(DEFAULT_SETTINGS["pitch"], r_input=0.0, q_terminal=q_terminal))
    oracle.u_prev = delta
    v, constrained, _ = oracle.plan(np.array([0.0, theta, delta]), np.full(oracle.s.horizon, theta))
    assert not constrained
    np.testing.assert_allclose(v, delta, rtol=1e-7)


def _loop(channel: str, ref, seconds: float, cfg: DisturbanceConfig | None = None, seed: int = 0) -> dict:
    """The oracle on the real Vehicle; per control step the command, fin and output, per plant step the fin."""
    veh = Vehicle(P, cfg or DisturbanceConfig(), seed=seed, dt=H)
    oracle = Oracle(channel, P, DT)
    lim, fin = P.fins, fin_index(channel)
    alpha = 1.0 - math.exp(-H / lim.time_constant)
    rec: dict[str, list] = {"u": [], "delta": [], "y": [], "r": [], "lag_gap": [], "constrained": []}
    for k in range(int(round(seconds / DT))):
        ts = veh.true_state()
        obs = Observation(k, k * DT, ref(k), Measurements(), tuple(ref(k + i + 1) for i in range(oracle.s.horizon)),
                          ts)
        out = oracle.step(obs)
        z = oracle.state(obs)
        rec["u"].append(out.u)
        rec["delta"].append(z[-1])
        rec["y"].append(z[oracle.step_model.out])
        rec["r"].append(ref(k))
        rec["constrained"].append(out.status["constrained"])
        for _ in range(S):
            before = float(veh.fins[fin])
            veh.step(fin_command(channel, out.u))
            linear = before + alpha * (out.u - before)  # the servo's lag, neither limit acting
            rec["lag_gap"].append(abs(float(veh.fins[fin]) - linear))
    rec["oracle"] = oracle
    return {k: (np.array(v) if isinstance(v, list) else v) for k, v in rec.items()}


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_no_constraint_is_ever_violated_on_a_known_reference(channel):
    """A demanding reference, no disturbance: the command keeps every bound and the servo stays linear."""
    amp = {"rudder": math.radians(20), "yaw": math.radians(30), "pitch": math.radians(12), "depth": 4.0}[channel]
    period = {"rudder": 4.0, "yaw": 40.0, "pitch": 12.0, "depth": 60.0}[channel]

    def ref(k: int) -> float:
        t = k * DT
        return amp * (math.sin(2 * math.pi * t / period) + (0.5 if (t // (period / 2)) % 2 else -0.5))

    rec = _loop(channel, ref, 2 * period)
    o = rec["oracle"]
    assert np.all(np.abs(rec["u"]) <= o.u_max + 1e-12)
    assert np.all(np.abs(rec["u"] - rec["delta"]) <= o.rate_bound * (1 + 1e-12))
    assert np.max(rec["lag_gap"]) < 1e-12  # neither the servo's rate limit nor its saturation acted
    assert rec["constrained"].any()  # the bounds were reached, so this checked something
    assert np.max(np.abs(rec["u"] - rec["delta"])) > 0.99 * o.rate_bound


def test_pitch_step_is_reached_at_the_rate_limit():
    step = math.radians(8.0)
    rec = _loop("pitch", lambda k: step if k >= 20 else 0.0, 20.0)
    o = rec["oracle"]
    fin_rate = np.abs(np.diff(rec["delta"])) / DT
    assert np.max(fin_rate) <= P.fins.max_rate * (1 + 1e-9)
    assert np.max(np.abs(rec["u"] - rec["delta"])) == pytest.approx(o.rate_bound, rel=1e-6)  # it pushed the limit
    after = rec["y"][20:]
    settled = np.nonzero(np.abs(after - step) > 0.02 * step)[0]
    assert settled.size and settled[-1] * DT < 3.0  # within 2 % in under 3 s
    assert abs(rec["y"][-1] - step) < 1e-6
    assert np.max(after) < step * 1.05


@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_a_constant_moment_leaves_no_offset(channel):
    """The disturbance estimate makes it offset-free: a (nearly) constant moment, a held reference."""
    cfg = DisturbanceConfig(yaw_moment_sigma=8.0, yaw_moment_tau=1e9, pitch_moment_sigma=8.0,
                            pitch_moment_tau=1e9, vertical_current_sigma=0.02, vertical_current_tau=1e9)
    target = {"yaw": 0.1, "pitch": 0.05, "depth": 1.0}[channel]
    rec = _loop(channel, lambda k: target, 40.0, cfg, seed=4)
    assert abs(rec["y"][-1] - target) < 1e-5 * max(1.0, target)
    assert np.max(np.abs(rec["oracle"].w_hat)) > 1.0  # it did have a disturbance to estimate


def _suite_rmse(kind: str, channel: str) -> float:
    from auv_experiments.closed_loop import run
    from auv_experiments.suite import scenario_for

    return run(scenario_for(channel, "sine", {"kind": kind}, 101, duration=90.0)).metrics["rmse"]


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_beats_the_lqi_on_a_short_nominal_run(channel):
    assert _suite_rmse("oracle", channel) < 0.8 * _suite_rmse("lqi", channel)


def test_it_reads_the_true_state_and_previews_its_horizon():
    from auv_experiments.suite import scenario_for

    assert "true_state" in measurement_parts("yaw", "oracle")
    assert scenario_for("yaw", "sine", {"kind": "oracle"}, 1).preview_steps == DEFAULT_SETTINGS["yaw"].horizon
    assert scenario_for("yaw", "sine", {"kind": "oracle", "horizon": 25}, 1).preview_steps == 25
    assert scenario_for("yaw", "sine", {"kind": "lqi"}, 1).preview_steps == 10
    with pytest.raises(ValueError, match="true state"):
        Oracle("pitch", P, DT).step(Observation(0, 0.0, 0.0, Measurements(), (0.0,) * 60))


def test_a_short_preview_holds_its_last_sample():
    oracle = Oracle("pitch", P, DT)
    r = oracle.references(Observation(0, 0.0, 0.0, Measurements(), (0.1, 0.2)), 0.0)
    assert r.size == oracle.s.horizon and r[0] == 0.1 and np.all(r[1:] == 0.2)


def test_yaw_references_are_unwrapped_next_to_the_heading():
    oracle = Oracle("yaw", P, DT)
    y = math.pi - 0.01
    r = oracle.references(Observation(0, 0.0, -math.pi + 0.01, Measurements(), (-math.pi + 0.02,) * 60), y)
    np.testing.assert_allclose(r, math.pi + 0.02)


@pytest.mark.parametrize("section, path", [
    ({"horizon": 0}, "controller.horizon"),
    ({"horizon": 2.5}, "controller.horizon"),
    ({"moves": 0}, "controller.moves"),
    ({"disturbance_tau": 0.0}, "controller.disturbance_tau"),
    ({"weights": {"q_output": 0.0}}, "controller.weights.q_output"),
    ({"weights": {"r_move": -1.0}}, "controller.weights.r_move"),
    ({"weights": {"q_outptu": 1.0}}, "controller.weights.q_outptu"),
    ({"solver": {"eps": 0.0}}, "controller.solver.eps"),
    ({"solver": {"max_iter": 0}}, "controller.solver.max_iter"),
    ({"horizn": 30}, "controller.horizn"),
])
def test_a_bad_setting_is_a_config_error_naming_its_key(section, path):
    spec = {"kind": "oracle", **section}
    with pytest.raises(ConfigError, match=f"^{path.replace('.', '[.]')}:"):
        check_controller(spec)
    with pytest.raises(ConfigError, match=f"^{path.replace('.', '[.]')}:"):
        make_controller(spec, "pitch", P, DT)


def test_settings_reach_the_controller():
    spec = {"kind": "oracle", "horizon": 30, "moves": 8, "weights": {"r_move": 0.5}, "solver": {"eps": 1e-3}}
    ctrl = make_controller(check_controller(spec), "depth", P, DT)
    assert isinstance(ctrl, Oracle)
    assert (ctrl.s.horizon, ctrl.starts.size, ctrl.s.r_move, ctrl.s.eps) == (30, 8, 0.5, 1e-3)
    assert ctrl.s.q_output == DEFAULT_SETTINGS["depth"].q_output  # a key left out keeps the channel's default
