"""The MPC oracle against independent references.

* Its prediction is python-control's: the plant step built here from ``control.c2d`` of
  the channel's model with the servo's exact lag first, run with ``forced_response``;
  and it is the simulator's own next state (the real Vehicle, no disturbance).
* Its QP answer is the optimum that SciPy's SLSQP finds for the same cost, written here
  from the predicted outputs and a fin recursion of its own; its unconstrained answer is
  the least-squares optimum of that cost built on python-control's response, with the
  cost beyond the horizon from python-control's DARE and the continuous model's
  equilibrium.
* Its disturbance estimate is the closed form of a first-order low-pass of the exact
  residual; the fin path it predicts is the simulator's servo; the move blocking is
  the hand-computed one of docs/oracle.md.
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

from auv_graph.contract import fin_command, fin_index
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


def plant_response(channel: str, z0: np.ndarray, cmd: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """python-control's outputs and states of the plant steps for the commands ``cmd`` (one per plant step)."""
    U = np.vstack((cmd, np.tile(np.reshape(w, (-1, 1)), (1, cmd.size))))
    resp = control.forced_response(substep_system(channel), T=np.arange(cmd.size + 1) * H,
                                   U=np.hstack((U, U[:, -1:])), X0=z0, return_x=True)
    return np.asarray(resp.outputs).ravel(), np.asarray(resp.states)


@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_prediction_is_python_controls_forced_response(channel):
    oracle = Oracle(channel, P, DT)
    rng = np.random.default_rng(3)
    n, N = oracle.n, oracle.s.horizon
    z0 = 0.05 * rng.standard_normal(n)
    w = 5.0 * rng.standard_normal(oracle.nw)
    v = 0.2 * rng.standard_normal(oracle.starts.size)
    y = oracle.predict(z0, v, w)
    ref = plant_response(channel, z0, np.repeat(oracle.T @ v, S), w)[0][S::S][:N]
    np.testing.assert_allclose(y, ref, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("dt", [DT, H])
@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_one_step_prediction_is_the_simulators_next_state(channel, dt):
    """No disturbance: Φ z + Γ u is the Vehicle's true state one control step later (also at the plant rate)."""
    veh = Vehicle(P, DisturbanceConfig(), seed=0, dt=H)
    oracle = Oracle(channel, P, dt)
    rng = np.random.default_rng(5)
    for k in range(40):
        ts = veh.true_state()
        z = oracle.state(Observation(k, k * dt, 0.0, Measurements(), (), ts))
        u = float(np.clip(z[-1] + 0.9 * oracle.rate_bound * rng.uniform(-1, 1), -oracle.u_max, oracle.u_max))
        for _ in range(round(dt / H)):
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


MODEL_INDEX = {"yaw": [0, 1, 2], "pitch": [0, 1], "depth": [0, 1, 2]}
OUT = {"yaw": 2, "pitch": 1, "depth": 2}


def _equilibrium(channel: str, r: float, w: np.ndarray) -> np.ndarray:
    """z_ss = [x, δ] at rest with y = r against the disturbance w, from the continuous model: A x + b δ + E w = 0."""
    m = steering_model(P) if channel == "yaw" else dive_model(P)
    idx = MODEL_INDEX[channel]
    n = len(idx)
    K = np.zeros((n + 1, n + 1))
    K[:n, :n], K[:n, n], K[n, OUT[channel]] = m.A[np.ix_(idx, idx)], m.B[idx], 1.0
    return np.linalg.solve(K, np.concatenate((-m.E[np.ix_(idx, W_COLS[channel])] @ w, [r])))


def _dare(channel: str, s) -> np.ndarray:
    """python-control's DARE of one control step (the plant step composed S times), q CᵀC and r_u + r_Δ."""
    sub = substep_system(channel)
    A, b = np.asarray(sub.A), np.asarray(sub.B)[:, 0]
    Phi = np.linalg.matrix_power(A, S)
    Gam = sum(np.linalg.matrix_power(A, j) @ b for j in range(S))
    C = np.asarray(sub.C)
    return np.asarray(control.dare(Phi, Gam.reshape(-1, 1), s.q_output * C.T @ C, [[s.r_input + s.r_move]])[0])


def _least_squares_plan(oracle: Oracle, channel: str, z0: np.ndarray, w: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The minimiser of the cost of docs/oracle.md, written as one least-squares residual:
    √q (y_k − r_k), √r_u u_k, √r_Δ (u_k − u_{k−1}) over python-control's response, and
    (z_N − z_ss) weighted by q_T P (python-control's DARE, the continuous equilibrium) if q_T > 0."""
    s, N = oracle.s, oracle.s.horizon
    L = np.linalg.cholesky(s.q_terminal * _dare(channel, s)) if s.q_terminal > 0 else None
    z_ss = _equilibrium(channel, r[-1], w)

    def residual(v: np.ndarray) -> np.ndarray:
        u = oracle.T @ v
        y, X = plant_response(channel, z0, np.repeat(u, S), w)
        parts = [math.sqrt(s.q_output) * (y[S::S][:N] - r), math.sqrt(s.r_input) * u,
                 math.sqrt(s.r_move) * np.diff(np.concatenate(([oracle.u_prev], u)))]
        if L is not None:
            parts.append(L.T @ (X[:, N * S] - z_ss))
        return np.concatenate(parts)

    m = oracle.starts.size
    r0 = residual(np.zeros(m))
    A = np.column_stack([residual(e) - r0 for e in np.eye(m)])  # the residual is affine in v
    return np.linalg.lstsq(A, -r0, rcond=None)[0]


def _lq_case(channel: str, q_terminal: float, scale: float = 1e-3):
    """A short horizon (the cost beyond it matters), every weight non-zero, a disturbance, a last
    command and a varying reference; small enough that no bound binds."""
    from dataclasses import replace

    s = replace(DEFAULT_SETTINGS[channel], horizon=20, moves=8, q_output=2.0, r_input=1e-3, r_move=1e-2,
                q_terminal=q_terminal)
    oracle = Oracle(channel, P, DT, s)
    rng = np.random.default_rng(11)
    z0 = scale * rng.standard_normal(oracle.n)
    oracle.w_hat = {"yaw": 20.0, "pitch": 20.0, "depth": 0.5}[channel] * scale * rng.standard_normal(oracle.nw)
    oracle.u_prev = z0[-1] + 0.5 * scale
    r = z0[OUT[channel]] + scale * np.cumsum(rng.standard_normal(s.horizon))
    return oracle, z0, r


@pytest.mark.parametrize("q_terminal", [0.0, 0.5])
@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_an_unconstrained_plan_is_the_least_squares_optimum(channel, q_terminal):
    oracle, z0, r = _lq_case(channel, q_terminal)
    v, constrained, iters = oracle.plan(z0, r)
    assert not constrained and iters == 0
    best = _least_squares_plan(oracle, channel, z0, oracle.w_hat, r)
    np.testing.assert_allclose(v, best, rtol=1e-6, atol=1e-8 * np.max(np.abs(best)))


@pytest.mark.parametrize("r_input, r_move", [(0.0, 0.0), (1e-3, 1e-2)])
@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_the_plan_does_not_depend_on_the_costs_scale(channel, r_input, r_move):
    """Every weight × 1000 is the same cost up to a factor, so the same plan, with the cost beyond
    the horizon too (also when no fin term is weighted and the DARE needs its floor), bounds or not."""
    from dataclasses import replace

    plans = []
    for c in (1.0, 1e3):
        s = replace(DEFAULT_SETTINGS[channel], horizon=20, moves=8, q_output=c, r_input=c * r_input,
                    r_move=c * r_move, q_terminal=1.0)
        oracle = Oracle(channel, P, DT, s)
        z_big = np.zeros(oracle.n)
        z_big[-1] = -0.1
        plans.append([oracle.plan(1e-3 * np.ones(oracle.n), np.full(20, 2e-3)),
                      oracle.plan(z_big, np.full(20, 3.0 if channel == "depth" else 0.3))])
    for (v1, c1, _), (v2, c2, _) in zip(*plans, strict=True):
        assert c1 == c2
        np.testing.assert_allclose(v2, v1, rtol=0, atol=1e-7 * np.max(np.abs(v1)))
    assert plans[0][1][1]  # the second case is a constrained one


def test_move_blocking_by_hand():
    """docs/oracle.md: N = 60 and 16 moves give 8 single steps, then 8 blocks of 6–7 steps."""
    from auv_rnf_controller.oracle import block_starts, blocking_matrix

    starts = block_starts(60, 16)
    np.testing.assert_array_equal(starts, [0, 1, 2, 3, 4, 5, 6, 7, 8, 14, 21, 28, 34, 40, 47, 54])
    np.testing.assert_array_equal(block_starts(10, 4), [0, 1, 2, 6])  # 2 single, then 2 blocks of 4
    np.testing.assert_array_equal(block_starts(5, 5), np.arange(5))  # as many moves as steps: all free
    np.testing.assert_array_equal(block_starts(5, 9), np.arange(5))
    T = blocking_matrix(10, np.array([0, 1, 2, 6]))
    np.testing.assert_array_equal(T @ np.array([1.0, 2.0, 3.0, 4.0]), [1, 2, 3, 3, 3, 3, 4, 4, 4, 4])
    assert Oracle("pitch", P, DT).starts.size == 16


def _true_state(channel: str, z: np.ndarray) -> dict:
    steer, dive, fins = np.zeros(3), np.zeros(3), np.zeros(2)
    if channel == "yaw":
        steer[:], fins[0] = z[:3], z[-1]
    else:
        dive[: z.size - 1], fins[1] = z[:-1], z[-1]
    return {"steer": steer, "dive": dive, "fins": fins}


@pytest.mark.parametrize("channel, w", [("yaw", [30.0, -10.0]), ("pitch", [6.0]), ("depth", [6.0, 0.05])])
def test_the_disturbance_estimate_is_the_low_passed_exact_residual(channel, w):
    """A constant disturbance on python-control's plant: after k updates the estimate is
    (1 − e^(−k·dt/τ)) w, the first-order low-pass (τ = dt here) of the exact residual."""
    from dataclasses import replace

    oracle = Oracle(channel, P, DT, replace(DEFAULT_SETTINGS[channel], disturbance_tau=DT))
    assert oracle.w_hat.size == len(w)  # the disturbance inputs of docs/oracle.md
    w = np.array(w)
    z = np.zeros(oracle.n)
    moved = 0.0
    for k in range(4):
        out = oracle.step(Observation(k, k * DT, 0.0, Measurements(), (0.0,) * 60, _true_state(channel, z)))
        np.testing.assert_allclose(oracle.w_hat, (1.0 - math.exp(-k)) * w, rtol=1e-7, atol=1e-12)
        moved = max(moved, abs(out.u - z[-1]))
        z = plant_response(channel, z, np.full(S, out.u), w)[1][:, S]
    assert moved > 1e-3  # the fin moved within the steps: the residual came through the servo's lag
    assert Oracle("rudder", P, DT).w_hat.size == 0  # the rudder's plant is the servo alone


def test_the_estimators_fin_path_is_the_servos():
    """The fin angles the estimator predicts over a control step are the simulator's servo's,
    also where its rate limit and saturation act."""
    from auv_plant_sim.servo import FinServos

    oracle = Oracle("pitch", P, DT)
    rng = np.random.default_rng(2)
    amax = P.fins.max_angle
    for delta, cmd in [(0.0, 0.5 * amax), (0.3 * amax, -3 * amax), (0.9 * amax, 2 * amax), *(
            (rng.uniform(-amax, amax), rng.uniform(-2 * amax, 2 * amax)) for _ in range(20))]:
        servo = FinServos(P.fins, 1)
        servo.angle[0] = delta
        want = [float(servo.step(np.array([cmd]), H)[0]) for _ in range(S)]
        np.testing.assert_allclose(oracle._fin_path(delta, cmd), want, rtol=1e-15, atol=0)


def _loop(channel: str, ref, seconds: float, cfg: DisturbanceConfig | None = None, seed: int = 0,
          oracle: Oracle | None = None) -> dict:
    """The oracle on the real Vehicle; per control step the command, fin, output and status, per plant step the fin."""
    veh = Vehicle(P, cfg or DisturbanceConfig(), seed=seed, dt=H)
    oracle = oracle or Oracle(channel, P, DT)
    lim, fin = P.fins, fin_index(channel)
    alpha = 1.0 - math.exp(-H / lim.time_constant)
    rec: dict[str, list] = {"u": [], "delta": [], "y": [], "r": [], "lag_gap": [], "constrained": [], "qp_iter": [],
                            "status": []}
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
        rec["qp_iter"].append(out.status["qp_iter"])
        rec["status"].append(out.status)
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
    # OSQP ran on exactly the steps reported constrained, and only there did it iterate
    assert o.solves == np.count_nonzero(rec["constrained"])
    np.testing.assert_array_equal(rec["qp_iter"] > 0, rec["constrained"] > 0)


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

    assert "true_state" in scenario_for("yaw", "sine", {"kind": "oracle"}, 1).measurement_parts()
    assert scenario_for("yaw", "sine", {"kind": "oracle"}, 1).preview_steps == DEFAULT_SETTINGS["yaw"].horizon
    assert scenario_for("yaw", "sine", {"kind": "oracle", "horizon": 25}, 1).preview_steps == 25
    assert scenario_for("yaw", "sine", {"kind": "lqi"}, 1).preview_steps == 10
    with pytest.raises(ValueError, match="^the MPC oracle needs the simulator's true state"):
        Oracle("pitch", P, DT).step(Observation(0, 0.0, 0.0, Measurements(), (0.0,) * 60))


def test_a_short_preview_holds_its_last_sample():
    oracle = Oracle("pitch", P, DT)
    N = oracle.s.horizon
    r = oracle.references(Observation(0, 0.0, 0.0, Measurements(), (0.1, 0.2)), 0.0)
    assert r.size == N and r[0] == 0.1 and np.all(r[1:] == 0.2)
    r = oracle.references(Observation(0, 0.0, 0.0, Measurements(), (0.1, 0.2, 0.3)), 0.0)
    np.testing.assert_array_equal(r, [0.1, 0.2] + [0.3] * (N - 2))
    r = oracle.references(Observation(0, 0.0, 0.05, Measurements(), ()), 0.0)  # no preview: the present one held
    np.testing.assert_array_equal(r, np.full(N, 0.05))
    r = oracle.references(Observation(0, 0.0, 0.0, Measurements(), tuple(range(N + 5))), 0.0)  # the first N
    np.testing.assert_array_equal(r, np.arange(N))
    depth = Oracle("depth", P, DT)  # metres: never wrapped like a heading
    np.testing.assert_array_equal(depth.references(Observation(0, 0.0, 5.0, Measurements(), (5.0,) * N), 0.0), 5.0)


def test_yaw_references_are_unwrapped_next_to_the_heading():
    oracle = Oracle("yaw", P, DT)
    y = math.pi - 0.01
    r = oracle.references(Observation(0, 0.0, -math.pi + 0.01, Measurements(), (-math.pi + 0.02,) * 60), y)
    np.testing.assert_allclose(r, math.pi + 0.02)


def test_the_status_reports_the_error_and_saturation():
    """The rudder (its output is the fin) asked for more than the fin's limit: the error is
    r − y each step, and the command ends held at the limit, reported saturated."""
    ref = math.radians(30.0)
    rec = _loop("rudder", lambda k: ref, 2.0)
    o, status = rec["oracle"], rec["status"]
    assert all(set(st) == {"saturated", "error", "constrained", "qp_iter"} for st in status)
    np.testing.assert_allclose([st["error"] for st in status], ref - rec["y"], rtol=0, atol=1e-15)
    sat = np.array([st["saturated"] for st in status])
    assert sat[0] == 0.0 and 0.0 < rec["u"][0] <= o.rate_bound  # the first move: at most ρ = 3.15°, far from 25°
    assert np.all(np.abs(rec["u"][-5:]) >= 0.999 * o.u_max) and np.all(sat[-5:] == 1.0)
    np.testing.assert_array_equal(sat, (np.abs(rec["u"]) >= 0.999 * o.u_max).astype(float))


def test_the_yaw_error_is_wrapped_and_the_depth_error_is_not():
    heading = math.pi - 0.01
    obs = Observation(0, 0.0, -math.pi + 0.01, Measurements(), (-math.pi + 0.01,) * 60,
                      {"steer": np.array([0.0, 0.0, heading]), "dive": np.zeros(3), "fins": np.zeros(2)})
    assert Oracle("yaw", P, DT).step(obs).status["error"] == pytest.approx(0.02, abs=1e-12)  # not −2π + 0.02
    obs = Observation(0, 0.0, 5.0, Measurements(), (5.0,) * 60,
                      {"steer": np.zeros(3), "dive": np.zeros(3), "fins": np.zeros(2)})
    assert Oracle("depth", P, DT).step(obs).status["error"] == 5.0


def _at_rest() -> Observation:
    return Observation(0, 0.0, 0.0, Measurements(), (0.0,) * 60,
                       {"steer": np.zeros(3), "dive": np.zeros(3), "fins": np.zeros(2)})


@pytest.mark.parametrize("channel", ["rudder", "yaw", "pitch", "depth"])
def test_at_rest_it_does_nothing_also_after_a_reset(channel):
    """At rest with a zero reference and no command before, the optimum is to do nothing: u = 0
    exactly; reset() forgets a run (its last command, state and disturbance estimate)."""
    oracle = Oracle(channel, P, DT)
    assert oracle.step(_at_rest()).u == 0.0
    _loop(channel, lambda k: 0.1, 1.0, DisturbanceConfig(yaw_moment_sigma=5.0, pitch_moment_sigma=5.0), seed=1,
          oracle=oracle)
    assert oracle.u_prev != 0.0 and oracle.solves > 0
    assert channel == "rudder" or np.all(oracle.w_hat != 0.0)  # the rudder has no disturbance input
    oracle.reset()
    assert oracle.solves == 0
    assert oracle.step(_at_rest()).u == 0.0


def _constrained_pitch() -> tuple[Oracle, np.ndarray, np.ndarray]:
    """The start of a saturation: the fin at −0.1 rad, a 10° pitch step (the QP of the constrained-optimum test)."""
    oracle = Oracle("pitch", P, DT)
    z0 = np.array([0.0, 0.0, -0.1])
    return oracle, z0, np.full(oracle.s.horizon, math.radians(10))


def test_the_solver_is_silent(capfd):
    """No output and no warning, building it or per QP: osqp warns on a P not in CSC form, and on
    each solve unless told whether to raise (its announced new default, raise, would stop the
    oracle at max_iter)."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        oracle, z0, r = _constrained_pitch()
        assert oracle.plan(z0, r)[1]
    assert not caught
    assert capfd.readouterr() == ("", "")


def test_a_repeated_qp_starts_from_its_last_answer():
    """Consecutive constrained steps warm-start OSQP at its last answer (docs/oracle.md): the same
    QP again, already solved, stops within a few iterations of the first solve's many. That first
    one, the start of a saturation, converges inside max_iter (with a fixed ρ it did not)."""
    oracle, z0, r = _constrained_pitch()
    v1, c1, it1 = oracle.plan(z0, r)
    v2, c2, it2 = oracle.plan(z0, r)
    assert c1 and c2 and it1 < oracle.s.max_iter and it2 < it1 / 4
    np.testing.assert_allclose(v2, v1, atol=1e-3 * np.max(np.abs(v1)))


def test_an_iteration_cap_too_small_still_meets_every_bound():
    """solver.max_iter bounds OSQP's iterations; the unconverged answers break the bounds, and
    the projection of the first move still keeps the command inside them (the servo stays linear)."""
    from dataclasses import replace

    oracle = Oracle("pitch", P, DT, replace(DEFAULT_SETTINGS["pitch"], max_iter=2))
    raw, plan = [], oracle.plan
    oracle.plan = lambda z, r: raw.append((float(z[-1]), plan(z, r))) or raw[-1][1]
    step = math.radians(8.0)
    rec = _loop("pitch", lambda k: step if k >= 5 else 0.0, 3.0, oracle=oracle)
    assert np.max(rec["qp_iter"]) == 2
    assert any(abs(v[0] - delta) > 2 * oracle.rate_bound for delta, (v, _, _) in raw)  # the projection acted
    assert np.all(np.abs(rec["u"]) <= oracle.u_max)
    assert np.all(np.abs(rec["u"] - rec["delta"]) <= oracle.rate_bound * (1 + 1e-12))
    assert np.max(rec["lag_gap"]) < 1e-12


def test_a_failed_solve_falls_back_to_the_clipped_unconstrained_optimum(monkeypatch):
    """Should OSQP fail (no usable status), the plan is the unconstrained optimum (the least-squares
    one, computed independently) clipped to ±max_angle."""
    import types

    import osqp

    oracle, z0, r = _lq_case("pitch", 0.0)
    r = r + np.where(np.arange(r.size) < 16, 0.5, -1.0)  # far up, then far down: both limits broken
    best = _least_squares_plan(oracle, "pitch", z0, oracle.w_hat, r)
    assert best.max() > oracle.u_max and best.min() < -oracle.u_max
    failed = types.SimpleNamespace(x=np.full(best.size, np.nan),
                                   info=types.SimpleNamespace(status_val=int(osqp.SolverStatus.OSQP_NON_CVX), iter=7))
    monkeypatch.setattr(oracle.qp, "solve", lambda **_: failed)
    v, constrained, iters = oracle.plan(z0, r)
    assert constrained and iters == 7
    np.testing.assert_allclose(v, np.clip(best, -oracle.u_max, oracle.u_max), rtol=1e-6, atol=1e-9)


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


def test_a_plan_exactly_on_a_bound_is_the_unconstrained_optimum_without_the_solver():
    """The bounds are inclusive (|u| ≤ max_angle, |u − δ| ≤ ρ): a fin limit set to the unconstrained
    optimum's largest move, or a rate bound set to its first move's change u_0 − δ_0 (computed
    exactly: the first rate row is u_0 − δ_0 itself), leaves that optimum, the least-squares one
    computed independently, feasible, so OSQP is not called."""
    from dataclasses import replace

    oracle, z0, r = _lq_case("pitch", 0.0)
    z0[-1] -= 0.02  # the fin away from the plan: its first move is the largest change
    best = _least_squares_plan(oracle, "pitch", z0, oracle.w_hat, r)
    v, constrained, _ = oracle.plan(z0, r)
    assert not constrained
    peak = float(np.max(np.abs(v)))
    tight = Oracle("pitch", replace(P, fins=replace(P.fins, max_angle=peak)), DT, oracle.s)
    tight.w_hat, tight.u_prev = oracle.w_hat, oracle.u_prev
    assert tight.u_max == peak
    v1, constrained, iters = tight.plan(z0, r)
    assert not constrained and iters == 0
    np.testing.assert_allclose(v1, best, rtol=1e-6, atol=1e-8 * np.max(np.abs(best)))
    step = abs(float(v[0]) - float(z0[-1]))
    assert np.all(_fin_margins(oracle, z0[-1], v)[2::2] > oracle.rate_bound - step)  # the first move's is the largest
    oracle.rate_bound = step
    v2, constrained, iters = oracle.plan(z0, r)
    assert not constrained and iters == 0
    np.testing.assert_allclose(v2, best, rtol=1e-6, atol=1e-8 * np.max(np.abs(best)))


def test_a_command_at_exactly_the_saturation_threshold_is_reported_saturated():
    """docs: saturated when |u| ≥ 0.999 max_angle. A plan asking the fin's limit from a fin ρ below
    0.999 max_angle is projected onto the rate bound, δ + ρ, which is exactly that threshold here."""
    oracle = Oracle("rudder", P, DT)
    target = 0.999 * oracle.u_max
    delta = target - oracle.rate_bound
    while delta + oracle.rate_bound != target:
        delta = math.nextafter(delta, target if delta + oracle.rate_bound < target else -math.inf)
    oracle.plan = lambda z, r: (np.full(oracle.starts.size, oracle.u_max), True, 0)
    obs = Observation(0, 0.0, 0.4, Measurements(), (0.4,) * 60,
                      {"steer": np.zeros(3), "dive": np.zeros(3), "fins": np.array([delta, 0.0])})
    out = oracle.step(obs)
    assert out.u == target and out.status["saturated"] == 1.0


def test_a_horizon_of_one_without_a_preview_plans_on_the_present_reference():
    """horizon 1 (the smallest a setting takes), no preview: the one reference is the present one,
    and the single move at rest against a reference at rest is to do nothing."""
    from dataclasses import replace

    oracle = Oracle("pitch", P, DT, replace(DEFAULT_SETTINGS["pitch"], horizon=1, moves=1))
    obs = Observation(0, 0.0, 0.0, Measurements(), (), {"steer": np.zeros(3), "dive": np.zeros(3), "fins": np.zeros(2)})
    np.testing.assert_array_equal(oracle.references(obs, 0.0), [0.0])
    assert oracle.step(obs).u == 0.0


def test_a_cold_qp_starts_at_the_unconstrained_optimum_with_zero_duals():
    """docs/oracle.md: OSQP is warm-started from the unconstrained optimum (here the least-squares
    one, computed independently) and zero duals on the first constrained step, on one after a step
    that did not need the solver, and after a reset; a constrained step after a constrained one
    starts from the solver's last answer (no new warm start)."""
    oracle, z0, r_free = _lq_case("pitch", 0.0)
    w, u_prev = oracle.w_hat.copy(), oracle.u_prev
    r = r_free + np.where(np.arange(r_free.size) < 16, 0.5, -1.0)
    best = _least_squares_plan(oracle, "pitch", z0, w, r)
    starts, real = [], oracle.qp.warm_start

    def spy(x: np.ndarray | None = None, y: np.ndarray | None = None) -> None:
        starts.append((None if x is None else np.copy(x), None if y is None else np.copy(y)))
        real(x=x, y=y)

    oracle.qp.warm_start = spy
    assert oracle.plan(z0, r)[1] and oracle.plan(z0, r)[1]
    assert len(starts) == 1
    assert not oracle.plan(z0, r_free)[1]
    assert oracle.plan(z0, r)[1]
    oracle.reset()
    oracle.w_hat, oracle.u_prev = w.copy(), u_prev
    assert oracle.plan(z0, r)[1]
    assert len(starts) == 3
    for x, y in starts:
        assert x is not None and y is not None and not np.any(y)
        np.testing.assert_allclose(x, best, rtol=1e-6, atol=1e-8 * np.max(np.abs(best)))


def test_without_a_terminal_cost_no_dare_is_solved_so_a_fin_without_effect_still_plans():
    """q_terminal = 0 (every channel's default) needs no DARE. On a yaw plane the rudder cannot move
    (Y_δ = N_δ = 0) the unstable yaw cannot be stabilised and python-control's DARE has no solution;
    the oracle still builds, and with the fin unable to change the heading the cost is only
    r_u u² + r_Δ Δu² from u_prev = 0: the optimum leaves the fin at rest whatever the heading error."""
    from dataclasses import replace

    p = replace(P, values={**P.values, "Y_delta": 0.0, "N_delta": 0.0})
    oracle = Oracle("yaw", p, DT)
    assert oracle.s.q_terminal == 0.0
    sys_d = control.c2d(control.ss(steering_model(p).A, steering_model(p).B.reshape(-1, 1), np.eye(3), 0), DT)
    with pytest.raises(np.linalg.LinAlgError, match="unit circle"):
        control.dare(sys_d.A, sys_d.B, np.diag([0.0, 0.0, 1.0]), [[1e-2]])
    obs = Observation(0, 0.0, 0.5, Measurements(), (0.5,) * 60,
                      {"steer": np.array([0.1, -0.02, 0.0]), "dive": np.zeros(3), "fins": np.zeros(2)})
    assert oracle.step(obs).u == 0.0


@pytest.mark.parametrize("channel, step", [("pitch", math.radians(10)), ("yaw", math.radians(20))])
def test_the_constrained_plan_is_osqps_answer_to_the_documented_qp(channel, step):
    """docs/oracle.md's QP built here: the moves' outputs from python-control's response, the
    rate rows from the fin recursion, the cost scaled to a unit largest curvature; OSQP set up
    with q = 0 and the bounds at rest, then given this step's q, l, u and warm-started at the
    unconstrained optimum with zero duals, ε 1e-4, 200 iterations, polishing off, adaptive ρ every
    25 iterations, termination checked every 5. The oracle's plan is that answer, and iterations."""
    import osqp
    from scipy import sparse

    oracle = Oracle(channel, P, DT)
    s, N, m = oracle.s, oracle.s.horizon, oracle.starts.size
    z0, r, T = np.zeros(oracle.n), np.full(N, step), oracle.T
    z0[-1] = -0.1  # the start of a saturation (the constrained-optimum test's case)

    def outputs(v: np.ndarray, z: np.ndarray) -> np.ndarray:
        return plant_response(channel, z, np.repeat(T @ v, S), np.zeros(oracle.nw))[0][S::S][:N]

    y0 = outputs(np.zeros(m), z0)
    Gy = np.column_stack([outputs(e, np.zeros(oracle.n)) for e in np.eye(m)])
    DT_ = np.diff(np.vstack((np.zeros((1, m)), T)), axis=0)
    H = s.q_output * Gy.T @ Gy + s.r_input * T.T @ T + s.r_move * DT_.T @ DT_
    f = s.q_output * Gy.T @ (y0 - r) - s.r_move * DT_[0] * oracle.u_prev
    scale = 1.0 / np.max(np.diag(H))
    a = math.exp(-DT / P.fins.time_constant)  # the fin over a control step: S servo steps of (1 − α)
    fin = np.zeros((N, m))  # δ_k = a^k δ_0 + fin[k] @ v
    for k in range(1, N):
        fin[k] = a * fin[k - 1] + (1.0 - a) * T[k - 1]
    rate = (T - fin)[oracle.starts]
    A = np.vstack((np.eye(m), rate))
    lo = np.concatenate((-oracle.u_max * np.ones(m), -oracle.rate_bound * np.ones(m)))
    shift = np.concatenate((np.zeros(m), a ** oracle.starts * z0[-1]))
    qp = osqp.OSQP()
    qp.setup(sparse.triu(sparse.csc_matrix(scale * H), format="csc"), np.zeros(m), sparse.csc_matrix(A), lo, -lo,
             verbose=False, polishing=False, warm_starting=True, eps_abs=1e-4, eps_rel=1e-4, max_iter=200,
             adaptive_rho=True, adaptive_rho_interval=25, check_termination=5)
    qp.update(q=scale * f, l=lo + shift, u=-lo + shift)
    qp.warm_start(x=np.linalg.solve(H, -f), y=np.zeros(2 * m))
    ref = qp.solve(raise_error=False)
    v, constrained, iters = oracle.plan(z0, r)
    assert constrained and iters == ref.info.iter
    np.testing.assert_allclose(v, ref.x, rtol=0, atol=1e-9)
