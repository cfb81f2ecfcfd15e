"""The ocean current's effect on the hull, against physics rather than the code's formula.

* A current constant in NED leaves the relative-velocity dynamics unchanged however the
  vehicle turns (Fossen 2011, Property 8.1): the attitude is that of still water, only
  the track over ground drifts by the current.
* A current that changes in NED accelerates the water around the hull. A body that
  starts at rest in the water, whose water then suddenly moves at V, is carried along
  with the velocity M⁻¹ M_A V (the added mass share of the water's momentum change):
  the impulse −M_RB ΔV on the relative velocity gives Δν_r = −M⁻¹ M_RB V, so the
  absolute change is Δν = V + Δν_r = M⁻¹ (M − M_RB) V = M⁻¹ M_A V.
"""

import math

import numpy as np
import pytest

from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.vehicle import Vehicle
from auv_vehicles.params import load_params


def _turning_run(cfg: DisturbanceConfig, steps: int = 3000) -> tuple[np.ndarray, Vehicle]:
    """A vehicle driven by a rudder that swings it through ±40° turns; its state history."""
    veh = Vehicle(load_params("paper"), cfg, seed=3, dt=0.01)
    xs = []
    for k in range(steps):
        rudder = math.radians(15) * math.copysign(1.0, math.sin(2 * math.pi * k * 0.01 / 20.0))
        veh.step((rudder, 0.0))
        xs.append(veh.x.copy())
    return np.array(xs), veh


@pytest.mark.parametrize("direction", [0.0, 1.0, -2.5])
def test_constant_current_leaves_the_attitude_of_still_water(direction):
    still, _ = _turning_run(DisturbanceConfig())
    drift, veh = _turning_run(DisturbanceConfig(current_speed=0.3, current_direction=direction))
    assert np.ptp(still[:, 2]) > math.radians(40)  # the run really turns
    np.testing.assert_allclose(drift, still, rtol=0, atol=1e-12)
    # ... and only the track over ground moves with the water: 30 s at 0.3 m/s.
    _, calm = _turning_run(DisturbanceConfig())
    moved = np.array([veh.north - calm.north, veh.east - calm.east])
    np.testing.assert_allclose(moved, 0.3 * 30.0 * np.array([math.cos(direction), math.sin(direction)]),
                               atol=1e-9)


class _Sequence:
    """A disturbance process that plays given samples, then holds the last."""

    def __init__(self, values: list[float]) -> None:
        self.values, self.i = values, 0

    def next(self) -> float:
        v = self.values[min(self.i, len(self.values) - 1)]
        self.i += 1
        return v


def _sudden_current(psi: float, direction: float, speed: float, dt: float = 1e-4) -> tuple[Vehicle, float]:
    veh = Vehicle(load_params("paper"), DisturbanceConfig(), dt=dt, initial={"psi": psi})
    veh.dist.speed, veh.dist.direction = _Sequence([speed]), _Sequence([direction])
    veh._speed, veh._direction = 0.0, direction  # still water at t = 0, the current at V one step later
    return veh, speed * math.sin(direction - psi)


def _added_mass_response(v_c: float) -> np.ndarray:
    p = load_params("paper")
    M_A = -np.array([[p["Y_vdot"], p["Y_rdot"]], [p["N_vdot"], p["N_rdot"]]])
    M_RB = np.array([[p["m"], p["m"] * p["x_G"]], [p["m"] * p["x_G"], p["I_z"]]])
    return np.linalg.solve(M_RB + M_A, M_A @ np.array([v_c, 0.0]))


@pytest.mark.parametrize(("psi", "direction", "speed"), [(0.0, math.pi / 2, 0.4), (0.7, -1.2, 0.25)])
def test_a_sudden_current_carries_the_hull_with_its_added_mass(psi, direction, speed):
    veh, v_c = _sudden_current(psi, direction, speed)
    veh.step((0.0, 0.0))
    v_abs = veh.x[0] + v_c  # relative sway plus the cross current
    expected = _added_mass_response(v_c)
    assert abs(expected[0]) > 0.05 * abs(v_c)  # the test can tell added mass from none
    np.testing.assert_allclose([v_abs, veh.x[1]], expected, rtol=2e-3, atol=1e-7)


def test_a_current_turning_in_ned_forces_the_hull():
    """Constant speed, turning direction: the current changes in NED, so the hull feels it."""
    cfg = DisturbanceConfig(current_speed=0.3)
    veh = Vehicle(load_params("paper"), cfg, dt=0.01)
    veh.dist.direction = _Sequence([0.5 * k * 0.01 for k in range(1, 200)])
    for _ in range(100):
        veh.step((0.0, 0.0))
    assert abs(veh.x[0]) > 1e-3
