"""The simulator against independent references: python-control integrates the linear
models (``ss``, ``c2d``, ``forced_response``) given the fin angles the simulated servos
produced, and a positive rudder and stern plane move the vehicle as docs/physics.md says."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from auv_plant_sim.vehicle import Vehicle
from auv_vehicles.models import channel_sign, discretize, dive_model, steering_model
from auv_vehicles.params import load_params

SETS = ["paper", "paper-literal", "remus100"]
DT = 0.01


def _fins_and_states(vehicle: Vehicle, commands: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Step the vehicle; the fin angles held over each step, and the state before each step."""
    fins, states = [], []
    for cmd in commands:
        states.append(vehicle.x.copy())
        vehicle.step(tuple(cmd))
        fins.append(vehicle.fins.copy())
    states.append(vehicle.x.copy())
    return np.asarray(fins), np.asarray(states)


@pytest.mark.parametrize("name", ["paper", "remus100"])
def test_simulated_vehicle_equals_python_control(name):
    """With no disturbance, the vehicle's state is python-control's discrete forced response to
    the fin angles its servos held over each step (both planes, 6 s of rudder and stern
    square waves, small enough that the open-loop unstable yaw stays in the model's range)."""
    p = load_params(name)
    n = 600
    t = np.arange(n) * DT
    cmd = np.column_stack([0.01 * np.sign(np.sin(2 * np.pi * t / 1.5)), -0.05 * np.sign(np.sin(2 * np.pi * t / 4.0))])
    vehicle = Vehicle(p, dt=DT)
    fins, states = _fins_and_states(vehicle, cmd)
    assert not (vehicle.steer_diverged or vehicle.dive_diverged)
    assert np.abs(states[:, 2]).max() > 1e-3 and np.abs(states[:, 5]).max() > 1e-2  # both planes moved
    for model, cols, fin in ((steering_model(p), slice(0, 3), 0), (dive_model(p), slice(3, 6), 1)):
        sysd = control.c2d(control.ss(model.A, model.B.reshape(-1, 1), np.eye(3), np.zeros((3, 1))), DT, "zoh")
        resp = control.forced_response(sysd, T=np.arange(n + 1) * DT, U=np.append(fins[:, fin], 0.0), X0=np.zeros(3))
        np.testing.assert_allclose(states[:, cols], resp.states.T, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("name", SETS)
@pytest.mark.parametrize("h", [0.01, 0.05, 0.2])
def test_discretisation_equals_python_control_c2d(name, h):
    for m in (steering_model(load_params(name)), dive_model(load_params(name))):
        Ad, Bd = discretize(m.A, m.B, h)
        sysd = control.c2d(control.ss(m.A, m.B.reshape(-1, 1), np.eye(3), np.zeros((3, 1))), h, "zoh")
        np.testing.assert_allclose(Ad, sysd.A, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(Bd, sysd.B.ravel(), rtol=1e-10, atol=1e-12)


def _after(name: str, cmd: tuple[float, float], seconds: float = 2.0) -> np.ndarray:
    vehicle = Vehicle(load_params(name), dt=DT)
    for _ in range(int(seconds / DT)):
        vehicle.step(cmd)
    return vehicle.x.copy()


def test_positive_rudder_turns_the_bow_to_port_on_the_paper_set():
    """docs/physics.md: N_δ < 0, so a positive rudder turns the bow to port (ψ falls, r < 0)."""
    v, r, psi, q, theta, z = _after("paper", (math.radians(10), 0.0))
    assert psi < -1e-3 and r < 0
    assert (q, theta, z) == (0.0, 0.0, 0.0)


def test_positive_stern_planes_pitch_the_nose_down_and_dive_on_the_paper_set():
    """docs/physics.md: M_δ < 0, so positive stern planes pitch the nose down and the vehicle goes deeper."""
    v, r, psi, q, theta, z = _after("paper", (0.0, math.radians(10)), seconds=5.0)
    assert theta < -1e-3 and z > 1e-3
    assert (v, r, psi) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("name", SETS)
@pytest.mark.parametrize("channel, fin, index", [("yaw", 0, 2), ("pitch", 1, 4), ("depth", 1, 5)])
def test_channel_sign_is_the_sign_the_simulation_shows(name, channel, fin, index):
    """The controllers' plant sign (from the Markov parameters) against the simulated response
    0.3 s after a small positive fin step (before any slow mode can turn it round)."""
    cmd = [0.0, 0.0]
    cmd[fin] = math.radians(2)
    moved = _after(name, tuple(cmd), seconds=0.3)[index]
    assert abs(moved) > 1e-9 and np.sign(moved) == channel_sign(load_params(name), channel)
