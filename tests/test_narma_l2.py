"""NARMA-L2: identification of a known system, gradients, the g guard, the control law, save/load."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_rnf_controller.narma_l2 import Dataset, NarmaConfig, NarmaL2, reference_target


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
