"""RPROP: hand-computed steps of Rprop+ and iRprop+, step bounds, convergence, weight decay."""

from __future__ import annotations

import math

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


# ---------------------------------------------------------------------------------------------
# Against the published algorithms, written weight by weight as in the papers' pseudo-code


def _published(variant: str, w0, grads, errors, eta_plus=1.2, eta_minus=0.5, delta0=0.1,
               delta_min=1e-6, delta_max=50.0) -> list[list[float]]:
    """Rprop with weight-backtracking (Riedmiller & Braun 1993; "Rprop+" in Igel & Hüsken 2000,
    Fig. 1) and iRprop+ (Igel & Hüsken 2000, Fig. 4), one weight at a time:

    g⁻·g > 0: Δ ← min(Δ η⁺, Δmax), Δw ← −sign(g) Δ, w ← w + Δw
    g⁻·g < 0: Δ ← max(Δ η⁻, Δmin), w ← w − Δw⁻ (iRprop+: only if E(t) > E(t−1)), g ← 0
    g⁻·g = 0: Δw ← −sign(g) Δ, w ← w + Δw
    """
    n = len(w0)
    w, delta, g_prev, dw_prev, e_prev = list(map(float, w0)), [delta0] * n, [0.0] * n, [0.0] * n, math.inf
    out = []
    for g, e in zip(grads, errors, strict=True):
        for i in range(n):
            gi = float(g[i])
            sign = (gi > 0) - (gi < 0)
            if g_prev[i] * gi > 0:
                delta[i] = min(delta[i] * eta_plus, delta_max)
                dw_prev[i] = -sign * delta[i]
                w[i] += dw_prev[i]
                g_prev[i] = gi
            elif g_prev[i] * gi < 0:
                delta[i] = max(delta[i] * eta_minus, delta_min)
                if variant == "rprop+" or e > e_prev:
                    w[i] -= dw_prev[i]
                g_prev[i] = 0.0
            else:
                dw_prev[i] = -sign * delta[i]
                w[i] += dw_prev[i]
                g_prev[i] = gi
        e_prev = e
        out.append(list(w))
    return out


@settings(max_examples=80, deadline=None, derandomize=True)
@given(st.lists(st.lists(st.sampled_from([-2.5, -1.0, -1e-3, 0.0, 0.0, 1e-3, 0.7, 3.0]), min_size=3, max_size=3),
                min_size=1, max_size=60),
       st.lists(st.sampled_from([1.0, 2.0, 2.0, 3.0]), min_size=60, max_size=60),
       st.sampled_from(["rprop+", "irprop+"]))
def test_every_step_is_the_published_algorithm(grads, errors, variant):
    """Random gradient signs, zeros among them, and errors that rise, fall or repeat: each step
    equals the papers' pseudo-code, bit for bit (narrow bounds, so both clamps act)."""
    kw = {"eta_plus": 1.3, "eta_minus": 0.4, "delta0": 0.05, "delta_min": 0.01, "delta_max": 0.2}
    errors = errors[:len(grads)]
    want = _published(variant, [0.5, -0.25, 0.0], grads, errors, **kw)
    opt = Rprop(3, variant, **kw)
    w = np.array([0.5, -0.25, 0.0])
    for g, e, ref in zip(grads, errors, want, strict=True):
        w = opt.step(w, np.array(g), error=e)
        np.testing.assert_array_equal(w, ref)


def test_a_zero_gradient_moves_nothing_and_adapts_nothing():
    """Published: a product g⁻·g = 0 leaves Δ as it is, and Δw = −sign(0) Δ = 0. Hand-computed."""
    opt = Rprop(2, "rprop+", delta0=0.1)
    w = opt.step(np.array([1.0, 1.0]), np.array([2.0, -1.0]))
    np.testing.assert_allclose(w, [0.9, 1.1], rtol=1e-15)
    w = opt.step(w, np.array([0.0, 0.0]))
    np.testing.assert_allclose(w, [0.9, 1.1], rtol=1e-15)
    np.testing.assert_array_equal(opt.delta, [0.1, 0.1])
    # after a zero the product is 0 again: a step of Δ₀ against the new sign, Δ not adapted
    w = opt.step(w, np.array([-3.0, -3.0]))
    np.testing.assert_allclose(w, [1.0, 1.2], rtol=1e-15)
    np.testing.assert_array_equal(opt.delta, [0.1, 0.1])


def test_irprop_plus_keeps_the_step_when_the_error_is_unchanged():
    """Igel & Hüsken: revert only if E(t) > E(t−1); an equal error is not a rise. Hand-computed:
    0.1 and 0.12 steps down, then a sign change at the same error keeps w = 1 − 0.1 − 0.12."""
    opt = Rprop(1, "irprop+", delta0=0.1)
    w = np.array([1.0])
    w = opt.step(w, np.array([1.0]), error=4.0)
    w = opt.step(w, np.array([1.0]), error=4.0)
    w = opt.step(w, np.array([-1.0]), error=4.0)
    assert w[0] == pytest.approx(0.78, rel=1e-15)
    assert opt.delta[0] == pytest.approx(0.06, rel=1e-15) and opt.prev_grad[0] == 0.0


def test_the_defaults_are_the_published_ones():
    """Riedmiller & Braun (1993): η⁺ = 1.2, η⁻ = 0.5, Δ₀ = 0.1, Δmax = 50, Δmin = 1e-6; the
    variant iRprop+. Seen in the steps: the first is 0.1, growing ×1.2 until capped at 50."""
    opt = Rprop(1)
    assert (opt.variant, opt.eta_plus, opt.eta_minus) == ("irprop+", 1.2, 0.5)
    assert (opt.delta0, opt.delta_min, opt.delta_max) == (0.1, 1e-6, 50.0)
    w = np.zeros(1)
    steps = []
    for k in range(40):
        w_new = opt.step(w, np.array([-1.0]), error=-float(k))
        steps.append(w_new[0] - w[0])
        w = w_new
    assert steps[0] == 0.1 and steps[1] == pytest.approx(0.12, rel=1e-15)
    assert opt.delta[0] == 50.0 and steps[-1] == pytest.approx(50.0, rel=1e-12)
    assert max(steps) < 50.0 + 1e-12 and steps[-2] == pytest.approx(50.0, rel=1e-12)
    for k in range(80):  # alternating signs: Δ halves on every sign change down to Δmin
        opt.step(w, np.array([1.0 if k % 2 == 0 else -1.0]), error=0.0)
    assert opt.delta[0] == 1e-6


@pytest.mark.parametrize("kwargs, message", [
    ({"n_params": 0}, r"Rprop\.n_params: must be an integer >= 1, got 0"),
    ({"variant": "adam"}, r"Rprop\.variant: must be one of rprop\+, irprop\+, got 'adam'"),
    ({"eta_plus": 1.0}, r"Rprop\.eta_plus: must be a finite number > 1, got 1\.0"),
    ({"eta_minus": 1.0}, r"Rprop\.eta_minus: must be a finite number in \(0, 1\), got 1\.0"),
    ({"delta_min": 0.0}, r"Rprop\.delta_min: must be a finite number > 0, got 0\.0"),
    ({"delta_max": 1e-7}, r"Rprop\.delta_max: must be a finite number >= 1e-06, got 1e-07"),
    ({"delta0": 1e-7}, r"Rprop\.delta0: must be a finite number in \[1e-06, 50\], got 1e-07"),
    ({"delta0": 60.0}, r"Rprop\.delta0: must be a finite number in \[1e-06, 50\], got 60\.0"),
])
def test_bad_arguments_give_the_key_and_its_range(kwargs, message):
    args = {"n_params": 4, **kwargs}
    with pytest.raises(ValueError, match=f"^{message}$"):
        Rprop(**args)


@pytest.mark.parametrize("w_size, g_size", [(2, 3), (3, 2)])
def test_either_shape_wrong_is_refused(w_size, g_size):
    opt = Rprop(2, "rprop+")
    with pytest.raises(ValueError, match=rf"^Rprop\.step: w and grad must have shape \(2,\), "
                                         rf"got \({w_size},\) and \({g_size},\)$"):
        opt.step(np.zeros(w_size), np.ones(g_size))


def test_irprop_plus_names_the_missing_error():
    with pytest.raises(ValueError, match=r"^Rprop\.step: the irprop\+ variant needs the error E\(t\)$"):
        Rprop(2).step(np.zeros(2), np.ones(2))


def test_everything_is_float64_whatever_the_input_dtype():
    """The module works on float64 vectors: extended-precision inputs give float64 weights,
    state, decay gradient and the same error as their float64 values."""
    ld = np.longdouble
    assert np.finfo(ld).eps < np.finfo(np.float64).eps  # an extended type on this platform
    w, g = np.array([0.3, -0.2]), np.array([1.5, -0.5])
    a, b = Rprop(2, "rprop+"), Rprop(2, "rprop+")
    for _ in range(3):
        out64, outld = a.step(w, g), b.step(w.astype(ld), g.astype(ld))
        assert outld.dtype == np.float64 and b.prev_grad.dtype == np.float64 and b.prev_step.dtype == np.float64
        np.testing.assert_array_equal(outld, out64)
        w, g = out64, -g
    grad = weight_decay(w.astype(ld), 2.0)[1]
    assert grad.dtype == np.float64
    np.testing.assert_array_equal(grad, weight_decay(w, 2.0)[1])
    off = weight_decay(w.astype(ld), None)[1]
    assert off.shape == (2,) and off.dtype == np.float64 and not off.any()
    r = np.array([-1.2459109472530652, -0.7322673547034516, -0.5442589828573099, -0.31630015636915454,
                  0.4116305363741328, 1.0425133694426776, -0.12853466294403426])  # ½Σr² rounds apart in float80
    assert decayed_sse(r.astype(ld), w, None) == decayed_sse(r, w, None) == 0.5 * float(r @ r)
    # A float32 residual is squared in float64: ½(1 + (1e-4)²), which float32 would round to ½.
    f32 = np.array([1.0, 1e-4], dtype=np.float32)
    assert float(f32 @ f32) == 1.0
    assert decayed_sse(f32, w, None) == pytest.approx(0.5 * (1.0 + float(np.float32(1e-4)) ** 2), rel=1e-15)
