"""The identification's pieces against independent references: the servo against the
simulator's FinServos, the lifted model and the predictor against python-control's c2d,
dlqe and forced_response, the fit measure against its closed form, the identifiability
claim against python-control's transfer functions."""

from __future__ import annotations

import control
import numpy as np
import pytest

from auv_plant_sim.servo import FinServos
from auv_vehicles.identification.predictor import innovations, kalman_gain, lift
from auv_vehicles.identification.servo import fin_substeps
from auv_vehicles.identification.structure import DIVE, STEERING, augmented, with_values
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
