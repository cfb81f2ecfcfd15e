"""The identification's pieces against independent references: the servo against the
simulator's FinServos, the lifted model and the predictor against python-control's c2d,
dlqe and forced_response, the fit measure against its closed form, the identifiability
claim against python-control's transfer functions."""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
import pytest

from auv_plant_sim.servo import FinServos
from auv_vehicles.identification.data import Record
from auv_vehicles.identification.predictor import initial_state, innovations, kalman_gain, lift, predict_ahead
from auv_vehicles.identification.servo import fin_substeps, fit_time_constant, record_fins
from auv_vehicles.identification.structure import DIVE, DIVE_HEAVE, STEERING, augmented, plant_matrices, with_values
from auv_vehicles.identification.validation import nrmse_fit
from auv_vehicles.models import steering_model
from auv_vehicles.params import load_params

DT, N = 0.05, 5


def test_servo_substeps_match_the_simulators_servo():
    p = load_params("paper")
    rng = np.random.default_rng(3)
    cmd = rng.uniform(-0.6, 0.6, 400) * (rng.random(400) < 0.2).cumsum() % 2   # steps past the limit
    ours = fin_substeps(cmd, 0.05, p.fins, p.fins.time_constant, DT, N)
    servo = FinServos(p.fins, 1)
    servo.angle[0] = 0.05
    ref = np.array([[servo.step([c], DT / N)[0] for _ in range(N)] for c in cmd])
    assert np.max(np.abs(ours - ref)) < 1e-12
    assert np.max(np.abs(np.diff(ref.ravel()))) <= p.fins.max_rate * DT / N + 1e-12  # the rate limit was hit
    assert 0.99 * p.fins.max_angle < np.max(np.abs(ref)) <= p.fins.max_angle


@pytest.mark.parametrize("plane", [STEERING, DIVE])
def test_lifted_model_matches_python_control_on_the_substeps(plane):
    aug = augmented(plane, load_params("paper"), np.full(len(plane.disturbances), 5.0))
    model = lift(aug, DT, N)
    rng = np.random.default_rng(4)
    fins = rng.normal(0, 0.1, (200, N))
    x0 = rng.normal(0, 0.01, aug.A.shape[0])
    sysd = control.c2d(control.ss(aug.A, aug.B[:, None], aug.C, 0), DT / N, method="zoh")
    resp = control.forced_response(sysd, U=fins.ravel(), X0=x0, return_x=True)
    x = np.empty((200, aug.A.shape[0]))
    x[0] = x0
    for k in range(199):
        x[k + 1] = model.Phi @ x[k] + model.G @ fins[k]
    assert np.allclose(x, resp.states[:, ::N].T, atol=1e-10, rtol=1e-8)


def test_kalman_gain_is_python_controls_dlqe():
    aug = augmented(DIVE, load_params("paper"), np.array([5.0, 30.0]))
    model = lift(aug, DT, N)
    q, r = np.array([2.0, 1e-5]), np.array([3e-8, 4e-4])
    Q = np.diag(np.r_[np.zeros(3), q] + 1e-12 * q.max())   # process noise on the disturbance states, and the
    L, _, _ = control.dlqe(model.Phi, np.eye(5), model.C, Q, np.diag(r))   # floor kalman_gain adds on every state
    assert np.allclose(kalman_gain(model, q, r), L, rtol=1e-9, atol=1e-12)


def test_innovations_match_the_predictor_simulated_by_python_control():
    aug = augmented(STEERING, load_params("paper"), np.array([5.0]))
    model = lift(aug, DT, N)
    K = kalman_gain(model, np.array([1.0]), np.array([1e-7]))
    rng = np.random.default_rng(5)
    fins, y = rng.normal(0, 0.05, (300, N)), np.cumsum(rng.normal(0, 0.01, (300, 1)), axis=0)
    x0 = np.array([0.0, 0.0, y[0, 0], 0.0])
    e, _ = innovations(model, K, fins, y, x0)
    pred = control.ss(model.Phi - K @ model.C, np.hstack([model.G, K]), model.C, 0, DT)
    yhat = control.forced_response(pred, U=np.hstack([fins, y]).T, X0=x0).outputs
    assert np.allclose(e[:, 0], y[:, 0] - yhat, atol=1e-10)


def test_nrmse_fit_closed_form():
    t = np.linspace(0, 4 * np.pi, 1000, endpoint=False)   # whole periods: mean 3
    y = np.sin(t) + 3.0
    assert nrmse_fit(y, 3.0 + 0.9 * np.sin(t)) == pytest.approx(90.0, abs=1e-9)
    assert nrmse_fit(y, np.full_like(y, np.mean(y))) == pytest.approx(0.0, abs=1e-9)


def _tf_numbers(p, keys, values):
    m = steering_model(with_values(p, dict(zip(keys, values, strict=True))))
    tf = control.ss2tf(control.ss(m.A[:2, :2], m.B[:2, None], [[0.0, 1.0]], 0))
    num, den = np.ravel(tf.num[0][0]), np.ravel(tf.den[0][0])
    return np.r_[num / den[0], den[1:] / den[0]][-4:]


@pytest.mark.parametrize("vehicle", ["paper", "remus100"])
def test_steering_has_four_identifiable_numbers_and_the_free_four_fix_them(vehicle):
    p = load_params(vehicle)
    keys = ("Y_v", "Y_r", "N_v", "N_r", "Y_delta", "N_delta")
    x0 = np.array([p[k] for k in keys])
    J = np.column_stack([(_tf_numbers(p, keys, x0 * (1 + 1e-6 * (np.arange(6) == i))) - _tf_numbers(p, keys, x0))
                         / 1e-6 for i in range(6)])
    sv = np.linalg.svd(J, compute_uv=False)
    assert np.sum(sv > 1e-6 * sv[0]) == 4
    free = [keys.index(k) for k in STEERING.free]
    assert np.linalg.matrix_rank(J[:, free], tol=1e-6 * sv[0]) == 4
    assert set(keys) - set(STEERING.free) <= set(STEERING.held)


OUTPUT_STATE = {"yaw": "psi", "pitch": "theta", "depth": "z"}
"""A record's measured field -> the linear model's state it measures (models.py's state names)."""


@pytest.mark.parametrize("plane", [STEERING, DIVE, DIVE_HEAVE], ids=lambda p: p.name)
def test_the_augmented_model_is_the_plane_in_series_with_first_order_disturbances(plane):
    """python-control's transfer functions: fin → outputs of the augmented model are the plane's
    linear model's (its states named by the outputs measured), and each disturbance state's input →
    outputs is the lag 1/(s + 1/τ) in series with the model's own E column of that disturbance."""
    p = load_params("remus100")
    model = plane.model(p)
    taus = np.array([4.0, 30.0])[:len(plane.disturbances)]
    aug = augmented(plane, p, taus)
    n = model.A.shape[0]
    assert aug.n_plant == n and aug.A.shape == (n + taus.size,) * 2
    C = np.array([[1.0 if s == OUTPUT_STATE[o] else 0.0 for s in model.states] for o in plane.outputs])
    for w in (0.03, 0.3, 3.0):
        s = 1j * w
        want = control.ss(model.A, model.B[:, None], C, 0)(s)
        got = control.ss(aug.A, aug.B[:, None], aug.C, 0)(s)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
        for j, (name, tau) in enumerate(zip(plane.disturbances, taus, strict=True)):
            e = model.E[:, model.disturbances.index(name)][:, None]
            chain = control.series(control.tf([1.0], [1.0, 1.0 / tau]), control.ss(model.A, e, C, 0))
            inject = np.zeros((n + taus.size, 1))
            inject[n + j] = 1.0
            np.testing.assert_allclose(control.ss(aug.A, inject, aug.C, 0)(s), chain(s), rtol=1e-9, atol=1e-12)
    A, B, Cp = plant_matrices(plane, p)
    np.testing.assert_array_equal(A, model.A)
    np.testing.assert_array_equal(B, model.B)
    np.testing.assert_array_equal(Cp, C)


def test_a_plane_with_heave_is_fitted_from_the_set_with_its_heave_coefficients_written_out():
    """DIVE_HEAVE's prior holds the heave coefficients Prestero's axisymmetric hull mirrors from
    sway (Z_w = Y_v, Z_q = −Y_r, M_w = −N_v, Z_ẇ = Y_v̇, Z_q̇ = −Y_ṙ, M_ẇ = −N_v̇, Z_δ = −Y_δ), so
    M_w can be fitted; the planes without heave are fitted from the set as it is."""
    p = load_params("remus100")
    prior = DIVE_HEAVE.prior(p)
    mirrored = {"Z_w": p["Y_v"], "Z_q": -p["Y_r"], "M_w": -p["N_v"], "Z_wdot": p["Y_vdot"], "Z_qdot": -p["Y_rdot"],
                "M_wdot": -p["N_vdot"], "Z_delta": -p["Y_delta"]}
    assert {k: prior[k] for k in mirrored} == mirrored
    assert {k: prior[k] for k in p.values} == p.values
    assert DIVE.prior(p) is p and STEERING.prior(p) is p
    assert set(DIVE_HEAVE.free) <= set(prior.values)


def _servo_record(tau: float, noise: float, seconds: float = 60.0, seed: int = 8, amplitude: float = 0.3):
    """Commands held 1–4 s (both fins, some past the rate limit), the fins the simulator's servo
    (FinServos, time constant ``tau``) gives at the control instants, plus white noise."""
    p = load_params("paper")
    limits = replace(p.fins, time_constant=tau)
    rng = np.random.default_rng(seed)
    n = round(seconds / DT)
    cmd = np.repeat(rng.uniform(-amplitude, amplitude, (n // 20 + 1, 2)), 20, axis=0)[:n]
    servo = FinServos(limits, 2)
    servo.angle[:] = [0.02, -0.01]
    fins = np.empty((n, 2))
    for k in range(n):
        fins[k] = servo.angle
        for _ in range(N):
            servo.step(cmd[k], DT / N)
    fins += rng.normal(0, noise, fins.shape)
    z = np.zeros(n)
    return Record("servo", DT, cmd, z, z, z, fins), p.fins


def test_record_fins_start_from_the_first_measured_angle_or_from_zero():
    rec, limits = _servo_record(0.1, 0.0)
    fins = record_fins(rec, limits, 0.1, N)
    assert fins.shape == (2, rec.n, N)
    servo = FinServos(limits, 2)
    servo.angle[:] = rec.fins[0]
    want = np.array([[servo.step(c, DT / N).copy() for _ in range(N)] for c in rec.cmd])   # (n, N, 2)
    np.testing.assert_allclose(fins, want.transpose(2, 0, 1), atol=1e-12)
    bare = replace(rec, fins=None)
    servo.angle[:] = 0.0
    want = np.array([[servo.step(c, DT / N).copy() for _ in range(N)] for c in rec.cmd])
    np.testing.assert_allclose(record_fins(bare, limits, 0.1, N), want.transpose(2, 0, 1), atol=1e-12)


@pytest.mark.parametrize("amplitude, noise, width", [(0.3, 0.002, 0.02), (0.004, 2e-5, 0.05)])
def test_the_servo_fit_finds_the_simulated_time_constant_with_its_delta_method_interval(amplitude, noise, width):
    """Fins simulated by FinServos at τ = 0.25 s (the prior says 0.1 s), with white noise: the fit
    has τ within its 95 % interval, the interval the delta method's s/√(JᵀJ) with J = ∂fins/∂log τ
    by central differences of FinServos itself, the residual the noise, one sample per fin and
    period but the last (the angle at the end of period k against the measurement at k + 1). Small
    commands (4 mrad) make JᵀJ small (below 1), not zero: the interval is still finite."""
    rec, limits = _servo_record(0.25, noise, amplitude=amplitude)
    fit = fit_time_constant([rec], limits, N)
    assert abs(fit.tau - 0.25) <= fit.ci95 and fit.ci95 < width
    assert fit.samples == 2 * (rec.n - 1)
    assert fit.residual_std == pytest.approx(noise, rel=0.1)

    def simulated(tau):
        servo = FinServos(replace(limits, time_constant=tau), 2)
        servo.angle[:] = rec.fins[0]
        out = []
        for c in rec.cmd[:-1]:
            for _ in range(N):
                servo.step(c, DT / N)
            out.append(servo.angle.copy())
        return np.array(out).ravel()

    res = simulated(fit.tau) - rec.fins[1:].ravel()
    s2 = float(res @ res) / (res.size - 1)
    jac = (simulated(fit.tau * math.exp(1e-4)) - simulated(fit.tau * math.exp(-1e-4))) / 2e-4
    assert fit.residual_std == pytest.approx(math.sqrt(s2), rel=1e-3)
    assert fit.std == pytest.approx(fit.tau * math.sqrt(s2 / float(jac @ jac)), rel=0.02)
    assert fit.ci95 == pytest.approx(1.959963984540054 * fit.std, rel=1e-12)
    if amplitude < 0.01:
        assert float(jac @ jac) < 1.0


def test_fins_that_never_move_leave_the_time_constant_unknown():
    """No command, no fin motion: every τ fits (the residuals do not depend on it), and the
    interval is infinite rather than an error."""
    z = np.zeros(1200)
    rec = Record("still", DT, np.zeros((1200, 2)), z, z, z, np.zeros((1200, 2)))
    fit = fit_time_constant([rec], load_params("paper").fins, N)
    assert fit.std == math.inf and fit.residual_std == 0.0


def test_commands_past_both_limits_are_clipped_before_the_lag_as_the_simulators_servo():
    """Commands of ±0.6 rad (past ±25°) and back: the servo heads for the limit, not for the command,
    on both sides (the rate limit binds far from it, the lag near it)."""
    p = load_params("paper")
    cmd = np.r_[np.full(60, -0.6), np.full(80, 0.6), np.full(60, -0.5), np.full(40, 0.0)]
    ours = fin_substeps(cmd, 0.0, p.fins, p.fins.time_constant, DT, N)
    servo = FinServos(p.fins, 1)
    ref = np.array([[servo.step([c], DT / N)[0] for _ in range(N)] for c in cmd])
    np.testing.assert_allclose(ours, ref, atol=1e-12)
    assert ref.min() < -0.99 * p.fins.max_angle and ref.max() > 0.99 * p.fins.max_angle


def test_the_servo_fit_from_noise_free_fins_is_exact():
    rec, limits = _servo_record(0.05, 0.0)
    fit = fit_time_constant([rec, replace(rec, name="again")], limits, N)
    assert fit.tau == pytest.approx(0.05, rel=1e-6)
    assert fit.samples == 4 * (rec.n - 1)


def test_the_h_step_prediction_is_python_controls_free_response_under_the_fins():
    """ŷ_{k+H} from x̂_k and the fins of k … k+H−1 alone: python-control's forced response of the lifted
    model (x_{k+1} = Φ x_k + G δ_k) started at x̂_k, read H periods later, for every k."""
    aug = augmented(DIVE, load_params("paper"), np.array([5.0, 30.0]))
    model = lift(aug, DT, N)
    rng = np.random.default_rng(9)
    n, H = 60, 7
    states, fins = rng.normal(0, 0.05, (n, 5)), rng.normal(0, 0.1, (n, N))
    got = predict_ahead(model, states, fins, H)
    assert got.shape == (n - H, 2)
    sysd = control.ss(model.Phi, model.G, model.C, 0, DT)
    for k in (0, 1, 20, n - H - 1):
        resp = control.forced_response(sysd, U=fins[k:k + H + 1].T, X0=states[k])
        np.testing.assert_allclose(got[k], resp.outputs[:, H], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(predict_ahead(model, states, fins, 0), states @ model.C.T, rtol=1e-15)


@pytest.mark.parametrize("plane", [STEERING, DIVE], ids=lambda p: p.name)
def test_the_initial_state_reproduces_the_first_measurement_with_everything_else_at_rest(plane):
    aug = augmented(plane, load_params("paper"), np.full(len(plane.disturbances), 5.0))
    model = lift(aug, DT, N)
    y0 = np.array([0.3, 12.0])[:len(plane.outputs)]
    x0 = initial_state(model, y0, aug.n_plant)
    want = np.zeros(aug.A.shape[0])
    for value, row in zip(y0, plane.rows, strict=True):
        want[row] = value
    np.testing.assert_allclose(x0, want, atol=1e-12)


def test_the_innovations_of_a_filter_without_modes_are_python_controls_too():
    """The recursion x_{k+1} = (Φ − K C) x_k + G δ_k + K y_k where Φ − K C cannot be diagonalised
    (a Jordan block: its eigenvectors are parallel; the loop is taken) and where it can, both against
    python-control's simulation of the same filter, from a state away from rest."""
    rng = np.random.default_rng(10)
    from auv_vehicles.identification.predictor import Discrete
    for F in (np.array([[0.9, 1.0], [0.0, 0.9]]), np.array([[0.9, 0.2], [-0.1, 0.7]])):
        K = np.array([[0.3], [0.1]])
        C = np.array([[1.0, 0.0]])
        model = Discrete(F + K @ C, rng.normal(0, 1, (2, N)), C)
        fins, y = rng.normal(0, 0.1, (80, N)), rng.normal(0, 0.1, (80, 1))
        x0 = np.array([0.4, -0.2])
        e, x = innovations(model, K, fins, y, x0)
        sim = control.forced_response(control.ss(F, np.hstack([model.G, K]), np.eye(2), 0, DT),
                                      U=np.hstack([fins, y]).T, X0=x0)
        np.testing.assert_allclose(x, sim.outputs.T, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(e, y - x @ C.T, rtol=1e-12, atol=1e-15)


def test_the_n4sid_cross_check_is_nfoursids_own_model():
    """The cross-check's N4SID (thin SVD of the observability estimate) against nfoursid's stock class on
    the same data: the same poles and the same response at every comparison frequency, to rounding;
    both near the system python-control simulated."""
    import pandas as pd
    from nfoursid.nfoursid import NFourSID

    from auv_vehicles.identification.blackbox import BLOCK_ROWS, FREQUENCIES, n4sid

    rng = np.random.default_rng(5)
    u = rng.standard_normal((1500, 1))
    sys_d = control.ss([[0.95, 0.05], [0.0, 0.8]], [[0.0], [0.2]], np.eye(2), 0, DT)
    y = control.forced_response(sys_d, U=u[:, 0]).outputs.T + 1e-3 * rng.standard_normal((1500, 2))
    ours = n4sid(u, y, 2)
    uc, yc = u - u.mean(axis=0), y - y.mean(axis=0)
    stock = NFourSID(pd.DataFrame({"u0": uc[:, 0], "y0": yc[:, 0], "y1": yc[:, 1]}), output_columns=["y0", "y1"],
                     input_columns=["u0"], num_block_rows=BLOCK_ROWS)
    stock.subspace_identification()
    ss, _ = stock.system_identification(rank=2)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(ours[0])), np.sort_complex(np.linalg.eigvals(ss.a)),
                               rtol=1e-9)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(ours[0])), np.sort_complex(np.linalg.eigvals(sys_d.A)),
                               atol=5e-3)
    for f in FREQUENCIES:
        z = np.exp(2j * math.pi * f * DT)

        def response(a, b, c, d, z=z):
            return c @ np.linalg.solve(z * np.eye(a.shape[0]) - a, b) + d

        np.testing.assert_allclose(response(*ours), response(ss.a, ss.b, ss.c, ss.d), rtol=1e-9, atol=1e-12)
