"""RPROP: hand-computed steps of Rprop+ and iRprop+, step bounds, convergence, weight decay."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_rnf_controller.rprop import Rprop, decayed_sse, weight_decay


def test_rprop_plus_hand_computed_steps():
    opt = Rprop(2, "rprop+", eta_plus=1.2, eta_minus=0.5, delta0=0.1)
    w = np.array([1.0, -1.0])
    # First step: no previous gradient, so Δ is not adapted; w moves against the sign.
    w = opt.step(w, np.array([2.0, -3.0]))
    np.testing.assert_allclose(w, [0.9, -0.9])
    np.testing.assert_allclose(opt.delta, [0.1, 0.1])
    # Same signs: Δ grows by η⁺.
    w = opt.step(w, np.array([1.0, -1.0]))
    np.testing.assert_allclose(opt.delta, [0.12, 0.12])
    np.testing.assert_allclose(w, [0.78, -0.78])
    # Parameter 0 flips sign: its last step (−0.12) is reverted and Δ shrinks by η⁻;
    # parameter 1 keeps its sign and grows again.
    w = opt.step(w, np.array([-1.0, -1.0]))
    np.testing.assert_allclose(opt.delta, [0.06, 0.144])
    np.testing.assert_allclose(w, [0.9, -0.636])
    np.testing.assert_allclose(opt.prev_grad, [0.0, -1.0])
    # After backtracking the stored derivative is 0: parameter 0 steps by Δ without
    # adapting it (no double punishment), whatever the new sign.
    w = opt.step(w, np.array([-1.0, -1.0]))
    np.testing.assert_allclose(opt.delta, [0.06, 0.1728])
    np.testing.assert_allclose(w, [0.96, -0.4632])


@pytest.mark.parametrize("error_grew, expected_w0", [(True, 0.9), (False, 0.78)])
def test_irprop_plus_reverts_only_if_the_error_grew(error_grew, expected_w0):
    opt = Rprop(2, "irprop+", delta0=0.1)
    w = np.array([1.0, -1.0])
    w = opt.step(w, np.array([2.0, -3.0]), error=5.0)
    w = opt.step(w, np.array([1.0, -1.0]), error=4.0)
    w = opt.step(w, np.array([-1.0, -1.0]), error=4.5 if error_grew else 3.0)
    assert w[0] == pytest.approx(expected_w0)
    assert w[1] == pytest.approx(-0.636)
    np.testing.assert_allclose(opt.delta, [0.06, 0.144])
    assert opt.prev_grad[0] == 0.0
    w_before = w.copy()
    w = opt.step(w, np.array([1.0, -1.0]), error=2.0)
    assert opt.delta[0] == pytest.approx(0.06)  # not adapted after the sign change
    assert w[0] == pytest.approx(w_before[0] - 0.06)


def test_irprop_plus_needs_the_error():
    opt = Rprop(3, "irprop+")
    with pytest.raises(ValueError, match="error"):
        opt.step(np.zeros(3), np.ones(3))


def test_update_values_stay_within_bounds():
    opt = Rprop(1, "rprop+", delta0=0.1, delta_min=1e-3, delta_max=0.5)
    w = np.zeros(1)
    for _ in range(50):
        w_new = opt.step(w, np.array([1.0]))
        assert abs(w_new[0] - w[0]) <= 0.5 + 1e-15
        w = w_new
    assert opt.delta[0] == pytest.approx(0.5)
    for i in range(60):
        w = opt.step(w, np.array([1.0 if i % 2 else -1.0]))
    assert opt.delta[0] == pytest.approx(1e-3)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.lists(st.lists(st.floats(-10, 10), min_size=3, max_size=3), min_size=1, max_size=40),
       st.sampled_from(["rprop+", "irprop+"]))
def test_bounds_hold_for_any_gradient_sequence(grads, variant):
    opt = Rprop(3, variant, delta0=0.05, delta_min=1e-4, delta_max=0.2)
    w = np.zeros(3)
    for i, g in enumerate(grads):
        w_new = opt.step(w, np.array(g), error=float(i % 3))
        assert np.all(opt.delta >= 1e-4) and np.all(opt.delta <= 0.2)
        assert np.all(np.abs(w_new - w) <= 0.2 + 1e-12)
        w = w_new


@pytest.mark.parametrize("variant", ["rprop+", "irprop+"])
def test_converges_on_a_small_regression(variant):
    rng = np.random.default_rng(3)
    X = rng.standard_normal((200, 3))
    beta = np.array([1.5, -2.0, 0.5])
    d = X @ beta + 0.01 * rng.standard_normal(200)
    opt = Rprop(3, variant)
    w = np.zeros(3)
    for _ in range(200):
        r = X @ w - d
        w = opt.step(w, X.T @ r, error=0.5 * float(r @ r))
    np.testing.assert_allclose(w, np.linalg.lstsq(X, d, rcond=None)[0], atol=1e-4)


def test_weight_decay_gradient_matches_finite_differences():
    rng = np.random.default_rng(0)
    X, d = rng.standard_normal((30, 4)), rng.standard_normal(30)
    w = rng.standard_normal(4)
    alpha = 1.5

    def E(v: np.ndarray) -> float:
        return decayed_sse(d - X @ v, v, alpha)

    grad = -X.T @ (d - X @ w) + weight_decay(w, alpha)[1]
    h = 1e-6
    fd = np.array([(E(w + h * e) - E(w - h * e)) / (2 * h) for e in np.eye(4)])
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-8)
    assert weight_decay(w, alpha)[0] == pytest.approx(10**-alpha * float(w @ w))
    assert weight_decay(w, None)[0] == 0.0 and not np.any(weight_decay(w, None)[1])


@pytest.mark.parametrize("kwargs, name", [
    ({"eta_plus": 1.0}, "eta_plus"), ({"eta_minus": 1.0}, "eta_minus"), ({"eta_minus": 0.0}, "eta_minus"),
    ({"delta_min": 0.0}, "delta_min"), ({"delta_max": 1e-7}, "delta_max"), ({"delta0": 60.0}, "delta0"),
    ({"variant": "adam"}, "variant"), ({"delta0": float("nan")}, "delta0"),
])
def test_bad_arguments_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Rprop(4, **kwargs)


def test_bad_sizes_are_rejected():
    with pytest.raises(ValueError, match="n_params"):
        Rprop(0)
    opt = Rprop(2, "rprop+")
    with pytest.raises(ValueError, match="shape"):
        opt.step(np.zeros(3), np.zeros(3))


def test_reset_restores_the_initial_state():
    opt = Rprop(2, "irprop+", delta0=0.1)
    w0 = np.array([0.3, -0.2])
    first = opt.step(w0, np.array([1.0, 1.0]), 1.0)
    opt.step(first, np.array([1.0, -1.0]), 2.0)
    opt.reset()
    np.testing.assert_array_equal(opt.step(w0, np.array([1.0, 1.0]), 1.0), first)
