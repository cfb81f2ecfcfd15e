"""NARMA-L2: identification of a known system, gradients, the g guard, the control law, save/load."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_rnf_controller.narma_l2 import Dataset, NarmaConfig, NarmaL2, reference_target
from auv_rnf_controller.rprop import Rprop


def true_f(y: np.ndarray) -> np.ndarray:
    return 0.8 * np.sin(y)


def true_g(y: np.ndarray) -> np.ndarray:
    return 1.2 + 0.5 * np.cos(y)


def simulate(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """y(k+1) = 0.8 sin y(k) + (1.2 + 0.5 cos y(k))·u(k) + small noise, u uniform in [−1, 1]."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, n)
    y = np.zeros(n)
    for k in range(n - 1):
        y[k + 1] = true_f(y[k]) + true_g(y[k]) * u[k] + 0.005 * rng.standard_normal()
    return y, u


@pytest.fixture(scope="module")
def identified() -> NarmaL2:
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1, d=1, n_hidden=10))
    y, u = simulate(2000, seed=1)
    net.fit(net.build(y, u), n_iter=600, seed=0)
    return net


def test_identifies_a_known_system_on_held_out_data(identified):
    net = identified
    y, u = simulate(1000, seed=2)
    data = net.build(y, u)
    rmse = float(np.sqrt(np.mean((net.predict(data) - data.target) ** 2)))
    assert rmse < 0.05 * float(np.std(data.target))
    grid = np.linspace(-1.5, 1.5, 7)[:, None]
    f, g = net.fg(grid)
    np.testing.assert_allclose(f, true_f(grid[:, 0]), atol=0.1)
    np.testing.assert_allclose(g, true_g(grid[:, 0]), atol=0.1)


def test_untrained_network_does_not_pass_the_identification_bar():
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1, d=1))
    y, u = simulate(1000, seed=2)
    data = net.build(y, u)
    net.fit_normalisation(data)
    rmse = float(np.sqrt(np.mean((net.predict(data) - data.target) ** 2)))
    assert rmse > 0.2 * float(np.std(data.target))


def random_data(net: NarmaL2, seed: int, T: int = 120) -> Dataset:
    rng = np.random.default_rng(seed)
    c = net.config
    x = rng.standard_normal((T, c.n_exo)) if c.n_exo else None
    return net.build(np.cumsum(rng.standard_normal(T)), rng.standard_normal(T), x)


@pytest.mark.parametrize("cfg", [
    NarmaConfig(n_y=3, n_u=3, n_exo=1, n_x=2, d=3, increments=True, y_level=False, n_hidden=4),
    NarmaConfig(n_y=2, n_u=2, d=2, g_sign=-1.0, n_hidden=3),
])
@pytest.mark.parametrize("alpha", [None, 1.0])
def test_gradient_matches_finite_differences(cfg, alpha):
    net = NarmaL2(cfg, seed=4)
    data = random_data(net, 5)
    net.fit_normalisation(data)
    data_n = net.normalise(data)
    w = net.get_params() + 0.5 * np.random.default_rng(6).standard_normal(net.n_params)
    _, grad = net.loss_grad(w, data_n, alpha)
    h = 1e-6
    fd = np.array([(net.loss_grad(w + h * e, data_n, alpha)[0] - net.loss_grad(w - h * e, data_n, alpha)[0])
                   / (2 * h) for e in np.eye(net.n_params)])
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_phi_now_equals_the_last_built_row():
    cfg = NarmaConfig(n_y=3, n_u=3, n_exo=2, n_x=2, d=2, increments=True)
    net = NarmaL2(cfg)
    rng = np.random.default_rng(0)
    T = 40
    y, u, x = rng.standard_normal(T), rng.standard_normal(T), rng.standard_normal((T, 2))
    data = net.build(y, u, x)
    k = T - 1 - cfg.d
    phi = net.phi_now(y[: k + 1], u[:k], x[: k + 1])
    np.testing.assert_array_equal(phi, data.phi[-1])
    assert data.target[-1] == pytest.approx(y[k + cfg.d] - y[k])
    assert data.u[-1] == u[k]


def test_increment_features_are_differences():
    net = NarmaL2(NarmaConfig(n_y=3, n_u=3, d=1, increments=True, y_level=False))
    y = np.array([0.0, 1.0, 3.0, 6.0, 10.0])
    u = np.array([5.0, 7.0, 4.0, 1.0, 0.0])
    row = net.build(y, u).phi[0]  # k = 2: y(2)−y(1), y(1)−y(0), u(1), u(1)−u(0)
    np.testing.assert_allclose(row, [2.0, 1.0, 7.0, 2.0])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_g_has_a_fixed_sign_and_is_bounded_away_from_zero(sign):
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, g_sign=sign, g_min=0.05))
    rng = np.random.default_rng(1)
    for _ in range(5):
        net.set_params(20.0 * rng.standard_normal(net.n_params))
        _, g = net.fg_norm(50.0 * rng.standard_normal((500, net.config.n_features)))
        assert np.all(sign * g >= 0.05)


def test_g_guard_keeps_u_finite_when_g_is_near_zero():
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, g_min=1e-3))
    v = net._views(net.w)
    v["wg"][:] = 0.0
    v["bg"][...] = -800.0  # softplus underflows to 0: g is exactly g_min
    f, g = net.fg_norm(np.zeros((1, net.config.n_features)))
    assert g[0] == pytest.approx(1e-3)
    res = net.control(np.zeros(net.config.n_features), target=1e6, u_prev=0.0, u_min=-0.4, u_max=0.4)
    assert math.isfinite(res.u) and res.u == pytest.approx(0.4) and res.saturated
    assert math.isfinite(res.g) and res.g > 0


def test_control_law_inverts_the_model_and_respects_limits(identified):
    net = identified
    phi = np.array([0.3])
    res = net.control(phi, target=0.5)
    f, g = net.fg(phi)
    assert res.u == pytest.approx((0.5 - f[0]) / g[0])
    assert f[0] + g[0] * res.u == pytest.approx(0.5)
    assert not res.saturated
    limited = net.control(phi, target=0.5, u_prev=0.0, du_max=0.01)
    assert limited.u == pytest.approx(0.01 * np.sign(res.u)) and limited.saturated
    clipped = net.control(phi, target=50.0, u_max=0.2)
    assert clipped.u == pytest.approx(0.2) and clipped.saturated


def test_change_penalty_solves_the_regularised_problem(identified):
    net = identified
    phi, target, u_prev, lam = np.array([-0.4]), 0.7, 0.1, 0.3
    res = net.control(phi, target, u_prev=u_prev, lam=lam)
    f_n, g_n = (a[0] for a in net.fg_norm((phi[None, :] - net.phi_mean) / net.phi_scale))
    t_n = (target - net.t_mean) / net.t_scale

    def cost(u: float) -> float:
        un, upn = u / net.u_scale, u_prev / net.u_scale
        return (t_n - f_n - g_n * un) ** 2 + lam * (un - upn) ** 2

    grid = res.u + np.linspace(-0.05, 0.05, 2001)
    assert cost(res.u) <= min(cost(x) for x in grid) + 1e-12
    assert abs(res.u - u_prev) < abs(net.control(phi, target, u_prev=u_prev).u - u_prev)


def test_save_load_gives_identical_outputs(tmp_path):
    cfg = NarmaConfig(n_y=3, n_u=2, n_exo=1, n_x=2, d=3, increments=True, y_level=False, g_min=0.02)
    net = NarmaL2(cfg, seed=2)
    data = random_data(net, 3, T=300)
    net.fit(data, n_iter=30, alpha=2.0)
    path = tmp_path / "net.npz"
    net.save(path)
    back = NarmaL2.load(path)
    assert back.config == cfg
    np.testing.assert_array_equal(back.get_params(), net.get_params())
    np.testing.assert_array_equal(back.predict(data), net.predict(data))
    a, b = net.control(data.phi[5], 0.1, 0.02, 0.1), back.control(data.phi[5], 0.1, 0.02, 0.1)
    assert a == b


def test_copy_is_independent():
    net = NarmaL2(NarmaConfig(), seed=1)
    twin = net.copy()
    twin.w[:] = 0.0
    assert np.any(net.w != 0.0)


def test_reference_target():
    # ahead = y_r(k+d) − y(k) = 2, e(k) = 1: y* = y_r(k+d) − ρ e(k) → increment 2 − 0.8.
    assert reference_target(5.0, 1.0, 2.0, 0.8, increments=True) == pytest.approx(1.2)
    assert reference_target(5.0, 1.0, 2.0, 0.8, increments=False) == pytest.approx(6.2)
    assert reference_target(5.0, 1.0, 2.0, 0.0, increments=True) == pytest.approx(2.0)


@pytest.mark.parametrize("kwargs, name", [
    ({"n_y": 0}, "n_y"), ({"d": 0}, "d"), ({"n_hidden": 1.5}, "n_hidden"), ({"g_sign": 0.5}, "g_sign"),
    ({"g_min": 0.0}, "g_min"), ({"n_exo": 1}, "n_exo"),
])
def test_config_validation_names_the_field(kwargs, name):
    with pytest.raises(ValueError, match=name):
        NarmaConfig(**kwargs)


def test_build_rejects_bad_input():
    net = NarmaL2(NarmaConfig(n_exo=1, n_x=2))
    with pytest.raises(ValueError, match="exogenous"):
        net.build(np.zeros(20), np.zeros(20))
    with pytest.raises(ValueError, match="equal length"):
        net.build(np.zeros(20), np.zeros(19), np.zeros(20))
    with pytest.raises(ValueError, match="shape"):
        net.set_params(np.zeros(3))


# ---------------------------------------------------------------------------------------------
# Regressors, hand-computed: φ(k) = [y block, u block, x₁ block, x₂ block], newest first

Y5 = np.array([0.0, 1.0, 3.0, 6.0, 10.0])
U5 = np.array([5.0, 7.0, 4.0, 1.0, 0.0])
X5 = np.array([[1.0, 10.0], [3.0, 30.0], [4.0, 50.0], [9.0, 20.0], [2.0, 60.0]])


@pytest.mark.parametrize("increments, y_level, rows, targets", [
    # k = 2: y(2), y(1) | u(1), u(0) | x₁(2), x₁(1) | x₂(2), x₂(1); target y(3) (− y(2))
    (False, True, [[3, 1, 7, 5, 4, 3, 50, 30], [6, 3, 4, 7, 9, 4, 20, 50]], [6, 10]),
    # each block as its newest value and first differences
    (True, True, [[3, 2, 7, 2, 4, 1, 50, 20], [6, 3, 4, -3, 9, 5, 20, -30]], [3, 4]),
    (True, False, [[2, 7, 2, 4, 1, 50, 20], [3, 4, -3, 9, 5, 20, -30]], [3, 4]),
])
def test_regressors_by_hand(increments, y_level, rows, targets):
    net = NarmaL2(NarmaConfig(n_y=2, n_u=3, n_exo=2, n_x=2, d=1, increments=increments, y_level=y_level))
    data = net.build(Y5, U5, X5)
    np.testing.assert_array_equal(data.phi, rows)
    np.testing.assert_array_equal(data.u, [4.0, 1.0])  # u(k), k = 2, 3
    np.testing.assert_array_equal(data.target, targets)
    assert len(data) == 2 and net.config.start == 2
    np.testing.assert_array_equal(net.phi_now(Y5[:4], U5[:3], X5[:4]), rows[-1])


@pytest.mark.parametrize("cfg, x_hist, want", [
    (NarmaConfig(n_y=2, n_u=2), None, [3.0, 2.0, 8.0]),
    (NarmaConfig(n_y=2, n_u=2, n_exo=1, n_x=2), [5.0, 6.0, 7.0], [3.0, 2.0, 8.0, 7.0, 6.0]),
    (NarmaConfig(n_y=2, n_u=2, n_exo=2, n_x=2), [[1.0, 10.0], [2.0, 20.0], [3.0, 30.0]],
     [3.0, 2.0, 8.0, 3.0, 2.0, 30.0, 20.0]),
    (NarmaConfig(n_y=2, n_u=2, n_exo=1, n_x=3), [5.0, 6.0, 7.0], [3.0, 2.0, 8.0, 7.0, 6.0, 5.0]),
])
def test_phi_now_by_hand(cfg, x_hist, want):
    """Histories newest last: y = 1, 2, 3 and u = 7, 8 give y(k) = 3, y(k−1) = 2, u(k−1) = 8."""
    np.testing.assert_array_equal(NarmaL2(cfg).phi_now([1.0, 2.0, 3.0], [7.0, 8.0], x_hist), want)


def test_phi_now_refuses_short_histories():
    net = NarmaL2(NarmaConfig(n_y=2, n_u=3, n_exo=1, n_x=2))
    need = r"^NarmaL2\.phi_now: need 2 outputs and 2 past inputs$"
    with pytest.raises(ValueError, match=need):
        net.phi_now([1.0], [1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=need):
        net.phi_now([1.0, 2.0], [1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"^NarmaL2\.phi_now: need 2 exogenous samples$"):
        net.phi_now([1.0, 2.0], [1.0, 2.0], [1.0])
    assert net.phi_now([1.0, 2.0], [1.0, 2.0], [4.0, 3.0]).shape == (net.config.n_features,)


def test_regressors_are_float64_whatever_the_input_dtype():
    """float32 series give the float64 rows of their values (differences taken in float64)."""
    cfg = NarmaConfig(n_y=3, n_u=3, n_exo=1, n_x=3, d=2, increments=True)
    net = NarmaL2(cfg)
    rng = np.random.default_rng(9)
    # magnitudes alternating 1000 and 0.001 along time, so that float32 differences round
    scale = np.where(np.arange(60) % 2 == 0, 1000.0, 0.001)
    y, u = (rng.standard_normal(60) * scale).astype(np.float32), (rng.standard_normal(60) * scale).astype(np.float32)
    x = (rng.standard_normal((60, 1)) * scale[:, None]).astype(np.float32)
    for a in (y[27:30], u[27:29], x[27:30, 0]):  # the lags phi_now below takes differences of
        assert not np.array_equal(np.diff(a), np.diff(a.astype(float)))
    got, want = net.build(y, u, x), net.build(y.astype(float), u.astype(float), x.astype(float))
    for a, b in ((got.phi, want.phi), (got.u, want.u), (got.target, want.target)):
        assert a.dtype == np.float64
        np.testing.assert_array_equal(a, b)
    now = net.phi_now(y[:30], u[:29], x[:30])
    assert now.dtype == np.float64
    np.testing.assert_array_equal(now, net.phi_now(y[:30].astype(float), u[:29].astype(float), x[:30].astype(float)))


def test_build_names_what_is_wrong():
    net = NarmaL2(NarmaConfig(n_y=3, n_u=2, n_exo=2, n_x=2, d=2))
    with pytest.raises(ValueError, match=r"^NarmaL2\.build: need more than 4 samples, got 4$"):
        net.build(np.zeros(4), np.zeros(4), np.zeros((4, 2)))
    assert len(net.build(np.zeros(5), np.zeros(5), np.zeros((5, 2)))) == 1
    with pytest.raises(ValueError, match=r"^NarmaL2: x must have 2 column\(s\), got 3$"):
        net.build(np.zeros(9), np.zeros(9), np.zeros((9, 3)))
    with pytest.raises(ValueError, match=r"^NarmaL2: this model needs 2 exogenous signal\(s\) x$"):
        net.build(np.zeros(9), np.zeros(9))


# ---------------------------------------------------------------------------------------------
# Normalisation against closed forms


def _linear_data(beta: float, n: int = 400, u_mean: float = 0.1, u_std: float = 0.3) -> Dataset:
    """target = 1.5 + 2 φ₀ − 0.5 φ₁ + β u exactly; φ₂ constant."""
    rng = np.random.default_rng(17)
    phi = np.column_stack((rng.normal(2.0, 0.5, n), rng.normal(-1.0, 3.0, n), np.full(n, 3.0)))
    u = rng.normal(u_mean, u_std, n)
    return Dataset(phi, u, 1.5 + 2.0 * phi[:, 0] - 0.5 * phi[:, 1] + beta * u)


def _std(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((a - np.mean(a, axis=0)) ** 2, axis=0))


@pytest.mark.parametrize("g_sign, beta", [(1.0, 0.8), (-1.0, -0.8), (1.0, 4.0)])
def test_normalisation_is_means_stds_and_the_input_gain(g_sign, beta):
    """φ and the target by their means and (population) stds, a constant column by 1; u by
    t_scale/|β| for a target exactly linear in u with gain β of the model's sign, so that a
    linear fit in the normalised units has input gain 1 (the docstring)."""
    net = NarmaL2(NarmaConfig(n_y=3, n_u=1, g_sign=g_sign))
    data = _linear_data(beta)
    net.fit_normalisation(data)
    np.testing.assert_allclose(net.phi_mean, data.phi.sum(axis=0) / len(data), rtol=1e-12)
    np.testing.assert_allclose(net.phi_scale[:2], _std(data.phi[:, :2]), rtol=1e-12)
    assert net.phi_scale[2] == 1.0
    assert net.t_mean == pytest.approx(data.target.sum() / len(data), rel=1e-12)
    assert net.t_scale == pytest.approx(float(_std(data.target)), rel=1e-12)
    assert net.u_scale == pytest.approx(net.t_scale / abs(beta), rel=1e-9)
    n = net.normalise(data)
    np.testing.assert_allclose(n.phi[:, :2].mean(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(_std(n.phi[:, :2]), 1.0, rtol=1e-12)
    np.testing.assert_allclose(n.phi[:, 2], 0.0, atol=0.0)
    np.testing.assert_allclose(n.u, data.u / net.u_scale, rtol=1e-15)
    assert n.target.mean() == pytest.approx(0.0, abs=1e-12) and _std(n.target) == pytest.approx(1.0, rel=1e-12)
    A = np.column_stack((n.phi[:, :2], np.ones(len(data)), n.u))
    assert np.linalg.lstsq(A, n.target, rcond=None)[0][-1] == pytest.approx(g_sign, rel=1e-9)


@pytest.mark.parametrize("g_sign, beta, why", [(1.0, -0.8, "the wrong sign"), (-1.0, 0.8, "the wrong sign"),
                                               (1.0, 0.0, "no effect"), (1.0, 1e-4, "b·u_rms < 1e-3")])
def test_u_falls_back_to_its_rms(g_sign, beta, why):
    """u_rms = √(mean u²) when the linear fit gives the wrong sign or u explains almost nothing
    (normalised gain times u_rms at most 1e-3: here β u_rms / t_scale ≈ 1e-4 · 0.3 / 6)."""
    net = NarmaL2(NarmaConfig(n_y=3, n_u=1, g_sign=g_sign))
    data = _linear_data(beta, u_mean=0.1, u_std=0.3)
    net.fit_normalisation(data)
    assert net.u_scale == pytest.approx(math.sqrt(float(np.sum(data.u * data.u)) / len(data)), rel=1e-12), why


def test_a_weak_gain_is_judged_by_its_effect_over_the_rms_of_u():
    """u with u_rms ≈ 0.05: β chosen so that β·u_rms/t_scale is 5e-4 (fallback) or 2e-3 (the gain)."""
    base = _linear_data(0.0, u_mean=0.0, u_std=0.05)
    u_rms = math.sqrt(float(np.mean(base.u**2)))
    t_scale = float(_std(base.target))
    for effect, gain_used in ((5e-4, False), (2e-3, True)):
        beta = effect * t_scale / u_rms
        data = Dataset(base.phi, base.u, base.target + beta * base.u)
        net = NarmaL2(NarmaConfig(n_y=3, n_u=1))
        net.fit_normalisation(data)
        want = net.t_scale / beta if gain_used else u_rms
        assert net.u_scale == pytest.approx(want, rel=1e-6), effect


def test_the_input_gain_does_not_depend_on_the_units_or_offsets_of_phi():
    """target = 3e−9 φ₀ + 0.5 (φ₁ − 1e8) + 2 u + 7 exactly, φ₀ in units 1e9 times too small and
    φ₁ sitting on an offset 1e8 times its spread: u_scale is still t_scale/2, the closed form of a
    gain 2 (normalising φ by its mean and std keeps the linear fit well conditioned)."""
    rng = np.random.default_rng(5)
    n = 200
    s0, s1 = rng.standard_normal(n), rng.standard_normal(n)
    u = 0.4 * s0 - 0.3 * s1 + rng.normal(0.2, 0.5, n)
    phi = np.column_stack((1e9 * s0, 1e8 + s1))
    target = 3e-9 * phi[:, 0] + 0.5 * (phi[:, 1] - 1e8) + 2.0 * u + 7.0
    net = NarmaL2(NarmaConfig(n_y=2, n_u=1))
    net.fit_normalisation(Dataset(phi, u, target))
    assert net.u_scale == pytest.approx(float(_std(target)) / 2.0, rel=1e-9)


def test_a_constant_u_has_no_gain_to_fit():
    """u held at 2 is indistinguishable from the intercept, so u explains nothing: u_scale is the RMS
    of u, 2, whatever the target's mean (here 5)."""
    s = np.random.default_rng(3).standard_normal(100)
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1))
    net.fit_normalisation(Dataset(s[:, None], np.full(100, 2.0), 5.0 + 2.0 * s))
    assert net.u_scale == 2.0


@pytest.mark.parametrize("b, gain_used", [(1e-3, False), (math.nextafter(1e-3, 1.0), True)])
def test_the_gain_must_exceed_the_threshold(monkeypatch, b, gain_used):
    """With u_rms = 1 and the linear fit's normalised gain b stubbed: b·u_rms exactly 1e-3 is still
    "almost nothing" (u_scale = u_rms = 1); the next double above it uses the gain (u_scale = 1/b)."""
    def fit(A: np.ndarray, y: np.ndarray, rcond: float | None = None) -> tuple:
        return np.r_[np.zeros(A.shape[1] - 1), b], None, A.shape[1], None

    monkeypatch.setattr(np.linalg, "lstsq", fit)
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1))
    net.fit_normalisation(Dataset(np.arange(4.0)[:, None], np.array([1.0, -1.0, 1.0, -1.0]), np.arange(4.0)))
    assert net.u_scale == (1.0 / b if gain_used else 1.0)


def test_spreads_up_to_the_tolerance_count_as_none():
    """A feature, target or u whose spread is exactly 1e-12 is treated as constant: scale 1."""
    n = 8
    tiny = np.array([1e-12, -1e-12] * (n // 2))
    assert float(np.std(tiny)) == 1e-12 and math.sqrt(float(np.mean(tiny**2))) == 1e-12
    phi = np.column_stack((tiny, np.arange(n, dtype=float)))
    net = NarmaL2(NarmaConfig(n_y=2, n_u=1))
    net.fit_normalisation(Dataset(phi, tiny, -tiny))
    assert net.phi_scale[0] == 1.0 and net.t_scale == 1.0 and net.u_scale == 1.0
    net.fit_normalisation(Dataset(phi, np.zeros(n), 2.0 * phi[:, 1]))  # u all zero: scale 1
    assert net.u_scale == 1.0


def test_an_unfitted_model_has_identity_normalisation():
    """Before fit_normalisation, physical and normalised units are the same."""
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, n_hidden=4), seed=3)
    phi = np.random.default_rng(2).standard_normal((6, 3))
    f, g = net.fg(phi)
    f_n, g_n = net.fg_norm(phi)
    np.testing.assert_array_equal(f, f_n)
    np.testing.assert_array_equal(g, g_n)


# ---------------------------------------------------------------------------------------------
# Weights


def test_weights_are_seeded_and_the_default_seed_is_zero():
    cfg = NarmaConfig(n_y=2, n_u=2, n_hidden=5)
    np.testing.assert_array_equal(NarmaL2(cfg, seed=3).w, NarmaL2(cfg, seed=3).w)
    assert not np.any(NarmaL2(cfg, seed=3).w[:10] == NarmaL2(cfg, seed=4).w[:10])
    np.testing.assert_array_equal(NarmaL2(cfg).w, NarmaL2(cfg, seed=0).w)
    net = NarmaL2(cfg, seed=3)
    net.init_weights(8)
    np.testing.assert_array_equal(net.w, NarmaL2(cfg, seed=8).w)


def test_initial_weights_start_the_networks_in_their_working_range():
    """LeCun-normal first layer (variance 1/p: unit-variance pre-activations for standardised φ),
    first-layer biases of std 0.1, output weights of std 0.1/√H so that f starts near 0 and g
    near 1 (H = 200 hidden neurons, p = 40 features: stds within a few standard errors)."""
    net = NarmaL2(NarmaConfig(n_y=40, n_u=1, n_hidden=200), seed=5)
    v = net._views(net.w)
    p, H = 40, 200
    assert v["W1"].shape == (2 * H, p)
    assert np.std(v["W1"]) == pytest.approx(1.0 / math.sqrt(p), rel=0.03)
    assert abs(np.mean(v["W1"])) < 0.01
    assert np.std(v["b1"]) == pytest.approx(0.1, rel=0.12)
    for name in ("wf", "wg"):
        assert np.std(v[name]) * math.sqrt(H) == pytest.approx(0.1, rel=0.2), name
    assert v["bf"] == 0.0
    phi_n = np.random.default_rng(6).standard_normal((2000, p))
    assert np.std(phi_n @ v["W1"].T) == pytest.approx(1.0, rel=0.05)
    f, g = net.fg_norm(phi_n)
    assert np.max(np.abs(f)) < 0.2 and np.max(np.abs(g - 1.0)) < 0.2


@pytest.mark.parametrize("g_sign, g_min, g0", [(1.0, 0.05, 1.0), (-1.0, 0.5, -1.0), (1.0, 0.9995, 0.9995 + 1e-3)])
def test_g_starts_at_one(g_sign, g_min, g0):
    """With the g output weights zeroed, g = sign·(g_min + softplus(b_g)) = sign·1; when
    1 − g_min < 1e-3, softplus(b_g) = 1e-3 keeps b_g finite."""
    net = NarmaL2(NarmaConfig(n_y=2, n_u=1, g_sign=g_sign, g_min=g_min), seed=1)
    net._views(net.w)["wg"][:] = 0.0
    _, g = net.fg_norm(np.random.default_rng(0).standard_normal((5, 2)))
    np.testing.assert_allclose(g, g0, rtol=1e-12)


def test_set_params_copies_into_float64():
    net = NarmaL2(NarmaConfig(n_y=2, n_u=1, n_hidden=2))
    w = np.arange(net.n_params, dtype=np.longdouble) / 7
    net.set_params(w)
    assert net.w.dtype == np.float64
    np.testing.assert_array_equal(net.w, (np.arange(net.n_params) / 7).astype(np.longdouble).astype(np.float64))
    w[:] = 0.0
    assert net.w[1] != 0.0
    net.set_params(list(range(net.n_params)))
    assert net.w.dtype == np.float64 and net.w[3] == 3.0
    with pytest.raises(ValueError, match=rf"^NarmaL2\.set_params: expected shape \({net.n_params},\), got \(3,\)$"):
        net.set_params(np.zeros(3))


def test_copy_keeps_the_structure_and_normalisation():
    cfg = NarmaConfig(n_y=2, n_u=3, n_exo=1, n_x=2, increments=True, n_hidden=4, g_sign=-1.0)
    net = NarmaL2(cfg, seed=2)
    data = random_data(net, 4)
    net.fit(data, n_iter=5)
    twin = net.copy()
    assert twin.config == cfg and twin.n_params == net.n_params
    np.testing.assert_array_equal(twin.predict(data), net.predict(data))
    twin.phi_mean[:] = 0.0
    twin.phi_scale[:] = 2.0
    assert np.any(net.phi_mean != 0.0) and np.any(net.phi_scale != 2.0)


def test_fg_norm_uses_the_given_weights():
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, n_hidden=3), seed=1)
    other = NarmaL2(NarmaConfig(n_y=2, n_u=2, n_hidden=3), seed=2)
    phi = np.random.default_rng(3).standard_normal((4, 3))
    for a, b in zip(net.fg_norm(phi, other.w), other.fg_norm(phi), strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.allclose(net.fg_norm(phi)[0], other.fg_norm(phi)[0])


@pytest.mark.parametrize("cfg", [NarmaConfig(n_y=2, n_u=1, n_hidden=3), NarmaConfig(n_y=2, n_u=3, n_exo=1, n_x=2)])
def test_subnet_masks_are_the_parameters_each_output_depends_on(cfg):
    """Perturb one parameter at a time: exactly the f mask changes f, exactly the g mask changes g."""
    net = NarmaL2(cfg, seed=3)
    phi = np.random.default_rng(4).standard_normal((8, cfg.n_features))
    f0, g0 = net.fg_norm(phi)
    moves_f, moves_g = np.zeros(net.n_params, bool), np.zeros(net.n_params, bool)
    for i in range(net.n_params):
        w = net.w.copy()
        w[i] += 0.5
        f, g = net.fg_norm(phi, w)
        moves_f[i], moves_g[i] = np.any(f != f0), np.any(g != g0)
    for name, moves in (("f", moves_f), ("g", moves_g)):
        mask = net.subnet_mask(name)
        assert mask.dtype == bool and mask.shape == (net.n_params,)
        np.testing.assert_array_equal(mask, moves, err_msg=name)
    assert not np.any(moves_f & moves_g) and np.all(moves_f | moves_g)
    with pytest.raises(ValueError, match=r"^NarmaL2\.subnet_mask: name must be 'f' or 'g', got 'h'$"):
        net.subnet_mask("h")


# ---------------------------------------------------------------------------------------------
# Loss, training


def _small_fit_data(net: NarmaL2, seed: int = 7) -> Dataset:
    y, u = simulate(80, seed)
    return net.build(y, u)


@pytest.mark.parametrize("alpha", [0.5, 2.0])
def test_the_loss_adds_the_weight_decay(alpha):
    """E_α = E + 10^−α Σw² and ∇E_α = ∇E + 2·10^−α·w (paper eq. 21)."""
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1, n_hidden=3), seed=1)
    data = _small_fit_data(net)
    net.fit_normalisation(data)
    dn = net.normalise(data)
    w = net.w + 0.3
    e0, g0 = net.loss_grad(w, dn)
    e1, g1 = net.loss_grad(w, dn, alpha)
    assert e1 - e0 == pytest.approx(10.0**-alpha * float(np.sum(w * w)), rel=1e-9)
    np.testing.assert_allclose(g1 - g0, 2.0 * 10.0**-alpha * w, rtol=1e-9, atol=1e-15)
    f, g = net.fg_norm(dn.phi, w)
    assert e0 == pytest.approx(0.5 * float(np.sum((f + g * dn.u - dn.target) ** 2)), rel=1e-12)


@pytest.mark.parametrize("alpha", [None, 1.0])
def test_training_records_each_iterations_loss_and_uses_irprop_plus(alpha):
    """train: E(t) before each step, the first at the starting weights; by default a fresh iRprop+."""
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1, n_hidden=3), seed=1)
    data = _small_fit_data(net)
    net.fit_normalisation(data)
    start = net.copy()
    history = net.train(data, 6, alpha=alpha)
    assert len(history) == 6 and all(isinstance(e, float) for e in history)
    assert history[0] == start.loss_grad(start.w, start.normalise(data), alpha)[0]
    decay = 0.0 if alpha is None else 10.0**-alpha * float(start.w @ start.w)
    f, g = start.fg_norm(start.normalise(data).phi)
    dn = start.normalise(data)
    assert history[0] == pytest.approx(0.5 * float(np.sum((f + g * dn.u - dn.target) ** 2)) + decay, rel=1e-12)
    assert history[-1] < history[0]
    same = start.copy()
    assert same.train(data, 6, Rprop(start.n_params, "irprop+"), alpha) == history
    np.testing.assert_array_equal(same.w, net.w)
    other = start.copy()
    other.train(data, 6, Rprop(start.n_params, "rprop+"), alpha)
    assert not np.array_equal(other.w, net.w)


def test_fit_is_normalise_seeded_init_and_a_fresh_rprop():
    cfg = NarmaConfig(n_y=1, n_u=1, n_hidden=3)
    net = NarmaL2(cfg, seed=9)
    data = _small_fit_data(net)
    history = net.fit(data, n_iter=8, alpha=1.5, seed=4, variant="rprop+", delta0=0.05)
    ref = NarmaL2(cfg)
    ref.fit_normalisation(data)
    ref.init_weights(4)
    assert ref.train(data, 8, Rprop(ref.n_params, "rprop+", delta0=0.05), alpha=1.5) == history
    np.testing.assert_array_equal(ref.w, net.w)
    assert net.fit(data, n_iter=8, alpha=1.5, seed=4, variant="rprop+", delta0=0.05) == history


def test_fit_defaults_are_500_iterations_seed_0_no_decay():
    cfg = NarmaConfig(n_y=1, n_u=1, n_hidden=2)
    data = _small_fit_data(NarmaL2(cfg), seed=8)
    a, b = NarmaL2(cfg, seed=5), NarmaL2(cfg, seed=6)
    history = a.fit(data)
    assert len(history) == 500
    assert b.fit(data, n_iter=500, alpha=None, seed=0) == history
    np.testing.assert_array_equal(a.w, b.w)


# ---------------------------------------------------------------------------------------------
# Control law


def test_control_reports_f_and_g_in_physical_units(identified):
    net = identified
    assert net.t_scale != 1.0 and net.u_scale != 1.0 and net.t_mean != 0.0
    phi = np.array([0.4])
    res = net.control(phi, target=0.2)
    f, g = net.fg(phi)
    _, g_n = net.fg_norm((phi[None, :] - net.phi_mean) / net.phi_scale)
    assert res.f == pytest.approx(f[0], rel=1e-12) and res.g == pytest.approx(g[0], rel=1e-12)
    assert res.g_norm == pytest.approx(g_n[0], rel=1e-12)


def test_control_defaults_to_a_previous_input_of_zero(identified):
    a = identified.control(np.array([0.2]), 0.3, lam=0.5)
    assert a == identified.control(np.array([0.2]), 0.3, u_prev=0.0, lam=0.5)
    assert a != identified.control(np.array([0.2]), 0.3, u_prev=0.1, lam=0.5)


@pytest.mark.parametrize("target", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("u_prev, want", [(0.1, 0.1), (0.5, 0.2), (-0.6, -0.4)])
def test_a_non_finite_answer_holds_the_previous_input(identified, target, u_prev, want):
    """u = (t − f)/g not finite: u_prev is kept, clipped to [u_min, u_max]."""
    res = identified.control(np.array([0.2]), target, u_prev=u_prev, u_min=-0.4, u_max=0.2)
    assert res.u == want and res.saturated


def test_rate_limit_is_around_the_previous_input(identified):
    res = identified.control(np.array([0.2]), 50.0, u_prev=0.1, du_max=0.05)
    assert res.u == pytest.approx(0.15) and res.saturated
    res = identified.control(np.array([0.2]), -50.0, u_prev=0.1, du_max=0.05)
    assert res.u == pytest.approx(0.05) and res.saturated


def test_limits_that_meet_in_one_point_give_that_point():
    """u_min = u_max = 0 (the network's authority cut to nothing) with u_prev = 0.5 and du_max = 1:
    [0, 0] ∩ [−0.5, 1.5] is {0}, so u = 0 whatever the law asks."""
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1))
    for target in (-3.0, 0.0, 3.0):
        res = net.control(np.zeros(1), target, u_prev=0.5, u_min=0.0, u_max=0.0, du_max=1.0)
        assert res.u == 0.0, target


def test_limits_past_the_previous_input_are_approached_at_the_rate_limit():
    """No u is in both [u_min, u_max] and u_prev ± du_max: u_prev steps by du_max toward the limits,
    down only from above u_max. u_prev = 2 > u_max = 1: 2 − 0.25; u_prev = −2: −2 + 0.25; and
    u_prev exactly at u_max = 0 with u_min = 1 above it (inverted limits) is not above u_max: up,
    0 + 0.25."""
    net = NarmaL2(NarmaConfig(n_y=1, n_u=1))
    for u_prev, u_min, u_max, want in ((2.0, -1.0, 1.0, 1.75), (-2.0, -1.0, 1.0, -1.75), (0.0, 1.0, 0.0, 0.25)):
        res = net.control(np.zeros(1), 0.0, u_prev=u_prev, u_min=u_min, u_max=u_max, du_max=0.25)
        assert res.u == want and res.saturated, u_prev


# ---------------------------------------------------------------------------------------------
# Persistence errors


def _saved(tmp_path, **replace) -> str:
    net = NarmaL2(NarmaConfig(n_y=2, n_u=2, n_hidden=2))
    path = tmp_path / "net.npz"
    net.save(path)
    with np.load(path) as z:
        items = {k: z[k] for k in z.files}
    items.update(replace)
    np.savez(path, **items)
    return str(path)


def test_load_refuses_unknown_keys_and_wrong_normalisation(tmp_path):
    import json

    cfg = json.dumps({"n_y": 2, "n_u": 2, "n_hidden": 2, "colour": "red", "alpha": 1})
    path = _saved(tmp_path, config=np.array(cfg))
    with pytest.raises(ValueError, match=r"^NarmaL2\.load: .*net\.npz: unknown config key\(s\) \['alpha', 'colour'\]$"):
        NarmaL2.load(path)
    for key in ("phi_mean", "phi_scale"):
        path = _saved(tmp_path, **{key: np.zeros(4)})
        with pytest.raises(ValueError, match=r"^NarmaL2\.load: .*net\.npz: normalisation does not have 3 features$"):
            NarmaL2.load(path)


def test_load_refuses_pickled_objects(tmp_path):
    """No code runs from a model file: an object array is refused."""
    path = _saved(tmp_path, scalars=np.array([0.0, 1.0, 1.0], dtype=object))
    with pytest.raises(ValueError, match="allow_pickle"):
        NarmaL2.load(path)


# ---------------------------------------------------------------------------------------------
# Config


@pytest.mark.parametrize("kwargs, message", [
    ({"n_hidden": 0}, r"n_hidden must be an integer >= 1, got 0"),
    ({"n_exo": 0, "n_x": 1}, r"n_exo and n_x must both be 0 or both >= 1, got n_exo=0, n_x=1"),
    ({"n_exo": 2, "n_x": 0}, r"n_exo and n_x must both be 0 or both >= 1, got n_exo=2, n_x=0"),
    ({"n_y": 1, "n_u": 1, "increments": True, "y_level": False},
     r"no input features \(n_y=1 with increments and y_level=False, n_u=1, n_x=0\); add lags"),
])
def test_config_messages(kwargs, message):
    with pytest.raises(ValueError, match=f"^NarmaConfig: {message}$"):
        NarmaConfig(**kwargs)


def test_smallest_configs_are_valid():
    assert NarmaConfig(n_hidden=1).n_hidden == 1
    c = NarmaConfig(n_y=1, n_u=1, n_exo=1, n_x=1)
    assert c.n_features == 2 and c.start == 0


def test_reference_target_scales_the_error_by_rho():
    # ahead 2, e(k) = 0.5, ρ = 0.8: increment 2 − 0.4; level 5 + 1.6
    assert reference_target(5.0, 0.5, 2.0, 0.8, increments=True) == pytest.approx(1.6)
    assert reference_target(5.0, 0.5, 2.0, 0.8, increments=False) == pytest.approx(6.6)
