"""Plant models: matrices against the closed form, poles, discretisation, sign conventions."""

import numpy as np
import pytest
from scipy.signal import cont2discrete

from auv_vehicles.folder import available_sets
from auv_vehicles.models import channel_sign, discretize, dive_model, steering_model
from auv_vehicles.params import load_params

SETS = ["paper", "paper-literal", "remus100"]


def test_shipped_sets():
    assert set(SETS) <= set(available_sets())


def _fossen_steering(p) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, N, b of Fossen's steering equations M ν̇ + N ν = b δ, written from the parameter table."""
    m, xg, u0 = p["m"], p["x_G"], p["u0"]
    M = np.array([[m - p["Y_vdot"], m * xg - p["Y_rdot"]], [m * xg - p["N_vdot"], p["I_z"] - p["N_rdot"]]])
    N = np.array([[-p["Y_v"], m * u0 - p["Y_r"]], [-p["N_v"], m * xg * u0 - p["N_r"]]])
    return M, N, np.array([p["Y_delta"], p["N_delta"]])


@pytest.mark.parametrize("name", SETS)
def test_steering_model_satisfies_fossens_equations(name):
    """For random states and rudders, the model's ν̇ makes M ν̇ + N ν − b δ vanish (a residual
    of the equations of motion, not a second copy of the model's formulas), and ψ̇ = r."""
    p = load_params(name)
    model = steering_model(p)
    M, N, b = _fossen_steering(p)
    rng = np.random.default_rng(7)
    for x, delta, w in zip(rng.normal(size=(20, 3)), rng.normal(size=20), rng.normal(size=(20, 2)) * 50, strict=True):
        xdot = model.A @ x + model.B * delta + model.E @ w
        residual = M @ xdot[:2] + N @ x[:2] - b * delta - w  # w = [Y_ext, N_ext] adds to b δ
        np.testing.assert_allclose(residual, 0.0, atol=1e-9 * max(1.0, np.abs(M).max(), np.abs(w).max()))
        assert xdot[2] == pytest.approx(x[1])
    assert model.states == ("v", "r", "psi") and model.disturbances == ("Y_ext", "N_ext")


@pytest.mark.parametrize("name, overrides", [*((s, None) for s in SETS), ("paper", {"set": {"z_B": -0.02}})])
def test_dive_model_satisfies_its_equations(name, overrides):
    """(I_y − M_q̇) q̇ = (M_q − m x_G u₀) q − W (z_G − z_B) θ + M_δ δs + M_ext, θ̇ = q,
    ż = −u₀ θ + w_c; one set with the centre of buoyancy off the origin (z_B ≠ 0)."""
    p = load_params(name, overrides)
    model = dive_model(p)
    jy = p["I_y"] - p["M_qdot"]
    rng = np.random.default_rng(8)
    for (q, theta, z), delta, (m_ext, w_c) in zip(rng.normal(size=(20, 3)), rng.normal(size=20),
                                                   rng.normal(size=(20, 2)), strict=True):
        qdot, thetadot, zdot = model.A @ [q, theta, z] + model.B * delta + model.E @ [30 * m_ext, w_c]
        lhs = jy * qdot
        rhs = ((p["M_q"] - p["m"] * p["x_G"] * p["u0"]) * q - p["W"] * (p["z_G"] - p["z_B"]) * theta
               + p["M_delta"] * delta + 30 * m_ext)
        assert lhs == pytest.approx(rhs, rel=1e-9, abs=1e-9)
        assert thetadot == q and zdot == pytest.approx(-p["u0"] * theta + w_c, rel=1e-12, abs=1e-15)
    assert model.states == ("q", "theta", "z") and model.disturbances == ("M_ext", "w_c")


def test_paper_steering_has_one_unstable_pole_near_half():
    eig = np.linalg.eigvals(steering_model(load_params("paper")).A).real
    unstable = eig[eig > 1e-9]
    assert unstable.size == 1 and 0.4 < unstable[0] < 0.6


def test_paper_dive_plane_stable_but_for_the_depth_integrator():
    eig = np.linalg.eigvals(dive_model(load_params("paper")).A)
    assert np.sum(np.abs(eig) < 1e-12) == 1
    assert np.all(eig[np.abs(eig) > 1e-12].real < 0)


def test_yaw_control_sign_flips_with_the_literal_y_delta():
    assert channel_sign(load_params("paper"), "yaw") == -1.0
    assert channel_sign(load_params("paper-literal"), "yaw") == 1.0
    assert channel_sign(load_params("paper"), "depth") == -channel_sign(load_params("paper"), "pitch")


@pytest.mark.parametrize("name", SETS)
def test_the_rudder_channel_sign_is_plus_one(name):
    """The rudder channel's plant is the servo itself: the measured angle follows the command."""
    assert channel_sign(load_params(name), "rudder") == 1.0


def test_an_unknown_channel_is_refused():
    with pytest.raises(ValueError, match=r"^unknown channel 'roll'; allowed: rudder, yaw, pitch, depth$"):
        channel_sign(load_params("paper"), "roll")


@pytest.mark.parametrize("channel, fins", [("yaw", {"Y_delta": 0.0, "N_delta": 0.0}), ("pitch", {"M_delta": 0.0}),
                                           ("depth", {"M_delta": 0.0})])
def test_a_channel_without_fin_effect_is_not_controllable(channel, fins):
    p = load_params("paper", {"set": fins})
    with pytest.raises(ValueError, match=rf"^channel '{channel}' is not controllable from its fin in set 'paper\*'$"):
        channel_sign(p, channel)


# A dive plane whose only link from the fin to the pitch is q̇ = M_δ δs (J_y = 1, no damping,
# no restoring moment): the pitch's Markov parameters are 0, M_δ, 0, 0.
_BARE_DIVE = {"I_y": 1.0, "M_qdot": 0.0, "M_q": 0.0, "x_G": 0.0, "z_B": 0.03, "z_G": 0.03}


def test_a_fin_effect_up_to_the_tolerance_counts_as_none():
    """The sign is that of the first Markov parameter larger than 1e-12 in magnitude: a fin
    whose only effect is exactly 1e-12 leaves the pitch uncontrollable; 2e-12 gives its sign."""
    with pytest.raises(ValueError, match="not controllable"):
        channel_sign(load_params("paper", {"set": {**_BARE_DIVE, "M_delta": 1e-12}}), "pitch")
    assert channel_sign(load_params("paper", {"set": {**_BARE_DIVE, "M_delta": 2e-12}}), "pitch") == 1.0
    assert channel_sign(load_params("paper", {"set": {**_BARE_DIVE, "M_delta": -2e-12}}), "pitch") == -1.0


@pytest.mark.parametrize("h", [0.01, 0.05, 0.2])
@pytest.mark.parametrize("name", SETS)
def test_discretisation_equals_cont2discrete(name, h):
    for m in (steering_model(load_params(name)), dive_model(load_params(name))):
        Ad, Bd = discretize(m.A, m.B, h)
        ref = cont2discrete((m.A, m.B.reshape(-1, 1), np.eye(3), np.zeros((3, 1))), h, method="zoh")
        np.testing.assert_allclose(Ad, ref[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(Bd, ref[1].ravel(), rtol=1e-10, atol=1e-12)


def test_overrides_scale_and_set_and_reject_unknown():
    p = load_params("paper", {"scale": {"N_r": 0.7}, "set": {"u0": 1.5}})
    assert p["N_r"] == pytest.approx(-210.0) and p["u0"] == 1.5
    with pytest.raises(ValueError, match="N_rr"):
        load_params("paper", {"scale": {"N_rr": 0.7}})
    with pytest.raises(ValueError, match="unknown vehicle 'nope'"):
        load_params("nope")


def test_fin_limits_in_radians():
    p = load_params("paper")
    assert p.fins.max_angle == pytest.approx(np.radians(25))
    assert p.fins.max_rate == pytest.approx(np.radians(30))
    assert load_params("remus100").fins.max_angle == pytest.approx(np.radians(20))
