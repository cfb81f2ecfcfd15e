"""The gyro (state/rates): the plant's (p, q, r) against the kinematics they must obey, its bias
and noise against their statistics, and its random stream apart from every other number."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_plant_sim.disturbance import DisturbanceConfig, Disturbances
from auv_plant_sim.sixdof import SixDof
from auv_plant_sim.vehicle import Vehicle
from auv_vehicles.params import load_params

DT = 0.01
NOISY = {"noise_yaw": 0.00035, "noise_pitch": 0.00017, "noise_depth": 0.02, "noise_fins": 0.001,
         "yaw_moment_sigma": 2.0, "pitch_moment_sigma": 1.0}


def _fly(plant, steps: int, rates: bool) -> list:
    """A rudder and stern-plane doublet; the measurements (and the gyro's readings) each step."""
    out = []
    for k in range(steps):
        fins = (0.1, -0.05) if k < steps // 2 else (-0.1, 0.05)
        plant.step(fins)
        out.append((plant.measure(), plant.rates() if rates else None, plant.true_state()))
    return out


def test_the_gyros_stream_changes_no_other_number():
    """Two runs of one seed, one reading its gyro (with noise and bias) every step: every other
    measurement and the state are the same to the bit."""
    plain = Vehicle(load_params("paper"), DisturbanceConfig(**NOISY), seed=5, dt=DT)
    gyro = Vehicle(load_params("paper"), DisturbanceConfig(**NOISY, noise_gyro=0.01, gyro_bias=0.02), seed=5, dt=DT)
    a, b = _fly(plain, 400, False), _fly(gyro, 400, True)
    assert [m for m, _, _ in a] == [m for m, _, _ in b]
    for (_, _, sa), (_, _, sb) in zip(a, b, strict=True):
        assert all(np.array_equal(sa[k], sb[k]) for k in sa)


def test_noise_free_rates_obey_the_linear_kinematics():
    """ψ̇ = r and θ̇ = q (the linear planes' kinematics, docs/physics.md): the gyro's r and q
    against the central difference of the true heading and pitch; no roll in the linear model."""
    run = _fly(Vehicle(load_params("paper"), DisturbanceConfig(), seed=1, dt=DT), 600, True)
    psi = np.array([s["steer"][2] for _, _, s in run])
    theta = np.array([s["dive"][1] for _, _, s in run])
    pqr = np.array([g for _, g, _ in run])
    assert np.all(pqr[:, 0] == 0.0)
    np.testing.assert_allclose(pqr[1:-1, 2], (psi[2:] - psi[:-2]) / (2 * DT), atol=2e-4)
    np.testing.assert_allclose(pqr[1:-1, 1], (theta[2:] - theta[:-2]) / (2 * DT), atol=2e-4)
    assert np.ptp(pqr[:, 2]) > 0.05 and np.ptp(pqr[:, 1]) > 0.005  # the doublet moved both


def test_the_6dof_gyro_obeys_the_euler_kinematics():
    """Fossen's ψ̇ = (q sin φ + r cos φ) / cos θ and θ̇ = q cos φ − r sin φ, with the 6-DOF
    plant's rolled, pitched turn: the gyro's (p, q, r) against the true angles' differences."""
    plant = SixDof(load_params("remus100-6dof"), DisturbanceConfig(), seed=1, dt=DT)
    rows = []
    for k in range(800):
        plant.step((0.08, 0.02) if k < 400 else (-0.08, -0.02))
        x = plant.x
        rows.append((*plant.rates(), x[9], x[10], x[11]))
    assert not plant.left_range
    p, q, r, phi, theta, psi = np.array(rows).T
    c = slice(1, -1)
    psi_dot = (psi[2:] - psi[:-2]) / (2 * DT)
    theta_dot = (theta[2:] - theta[:-2]) / (2 * DT)
    np.testing.assert_allclose(psi_dot, (q[c] * np.sin(phi[c]) + r[c] * np.cos(phi[c])) / np.cos(theta[c]),
                               atol=5e-4)
    np.testing.assert_allclose(theta_dot, q[c] * np.cos(phi[c]) - r[c] * np.sin(phi[c]), atol=5e-4)
    assert np.ptp(p) > 1e-3 and np.ptp(r) > 0.1  # the turn rolls the hull


def test_the_gyros_bias_and_noise_have_the_configured_statistics():
    """Turn-on bias: one draw per run and axis, std ``gyro_bias`` over 2000 seeds (within 5 %);
    white noise: std ``noise_gyro`` about it over 20,000 readings (within 2 %), mean the bias."""
    cfg = DisturbanceConfig(noise_gyro=0.003, gyro_bias=0.02)
    biases = np.array([Disturbances(cfg, DT, seed).gyro_bias for seed in range(2000)])
    assert biases.std(axis=0) == pytest.approx([0.02] * 3, rel=0.05)
    assert np.all(np.abs(biases.mean(axis=0)) < 4 * 0.02 / math.sqrt(2000))
    d = Disturbances(cfg, DT, 7)
    errors = np.array([d.gyro_error() for _ in range(20_000)])
    assert errors.std(axis=0) == pytest.approx([0.003] * 3, rel=0.02)
    np.testing.assert_allclose(errors.mean(axis=0), d.gyro_bias, atol=4 * 0.003 / math.sqrt(20_000))
    again = Disturbances(cfg, DT, 7)
    assert np.array_equal(again.gyro_bias, d.gyro_bias)  # the same seed, the same bias


def test_a_gyro_off_reads_the_true_rates_exactly():
    plant = Vehicle(load_params("remus100"), DisturbanceConfig(**NOISY), seed=3, dt=DT)
    for _ in range(50):
        plant.step((0.05, 0.02))
    s = plant.true_state()
    assert plant.rates() == (0.0, float(s["dive"][0]), float(s["steer"][1]))
