"""Plant models: matrices against the closed form, poles, discretisation, sign conventions."""

import numpy as np
import pytest
from scipy.signal import cont2discrete

from auv_vehicles.models import channel_sign, discretize, dive_model, steering_aij, steering_model
from auv_vehicles.params import available_sets, load_params

SETS = ["paper", "paper-literal", "remus100"]


def test_shipped_sets():
    assert set(SETS) <= set(available_sets())


@pytest.mark.parametrize("name", SETS)
def test_steering_matrices_equal_closed_form(name):
    p = load_params(name)
    m = steering_model(p)
    a = steering_aij(p)
    expected = np.array([[a["a11"], a["a12"], 0], [a["a21"], a["a22"], 0], [0, 1, 0]])
    np.testing.assert_allclose(m.A, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m.B, [a["b1"], a["b2"], 0], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", SETS)
def test_dive_matrices_equal_closed_form(name):
    p = load_params(name)
    m = dive_model(p)
    jy = p["I_y"] - p["M_qdot"]
    assert m.A[0, 0] == pytest.approx((p["M_q"] - p["m"] * p["x_G"] * p["u0"]) / jy)
    assert m.A[0, 1] == pytest.approx(-p["W"] * (p["z_G"] - p["z_B"]) / jy)
    assert m.A[2, 1] == pytest.approx(-p["u0"])
    assert m.B[0] == pytest.approx(p["M_delta"] / jy)
    np.testing.assert_array_equal(m.A[1], [1, 0, 0])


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
    with pytest.raises(ValueError, match="unknown parameter set 'nope'"):
        load_params("nope")


def test_fin_limits_in_radians():
    p = load_params("paper")
    assert p.fins.max_angle == pytest.approx(np.radians(25))
    assert p.fins.max_rate == pytest.approx(np.radians(30))
    assert load_params("remus100").fins.max_angle == pytest.approx(np.radians(20))
