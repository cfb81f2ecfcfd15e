"""The ``linear`` plant model: steering and dive-plane models, fin servos, disturbances, sensors.

One class holds the parameter set and one :meth:`Vehicle.step`, in the spirit of Fossen's
PythonVehicleSimulator. It is the default entry of the table of plant models
(:data:`LINEAR`, :mod:`auv_plant_sim.models`); the offline closed loop and the ``plant_sim``
node both drive it, so they produce the same numbers for the same scenario and seed.

Each step of length h: the fin servos move towards the command (lag, rate limit,
saturation), then both linear models advance by the exact zero-order-hold solution with
the new fin angles and the disturbances held over the step, then position over ground
is integrated from the heading, the relative sway and the current. A set that gives heave
coefficients flies the dive plane with heave, x = [v, r, ψ, w, q, θ, z]
(:func:`auv_vehicles.models.dive_plane_model`); its true state keeps the contract's
dive [q, θ, z].
"""

from __future__ import annotations

import math

import numpy as np

from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.finned_plant import FinnedPlant
from auv_plant_sim.models import PlantModel
from auv_vehicles.models import LinearModel, discretize, dive_plane_model, steering_model
from auv_vehicles.params import VehicleParams

# A linear model is meaningless far from its operating point; past these a subsystem
# (steering or dive plane) is declared diverged and its state frozen
# (|v|, |w| m/s, |r|, |q| rad/s, |θ| rad). The other subsystem runs on.
DIVERGENCE_LIMITS = {"v": 20.0, "w": 20.0, "r": 3.0, "q": 3.0, "theta": math.pi / 2}


def _block_model(steer: LinearModel, dive: LinearModel) -> tuple[np.ndarray, np.ndarray]:
    """The system x = [v, r, ψ, q, θ, z] (with heave [v, r, ψ, w, q, θ, z]) with inputs
    [δr, δs, Y, N, M, w_c]."""
    n = 3 + len(dive.states)
    A = np.zeros((n, n))
    A[:3, :3], A[3:, 3:] = steer.A, dive.A
    B = np.zeros((n, 6))
    B[:3, 0], B[3:, 1] = steer.B, dive.B
    B[:3, 2:4], B[3:, 4:6] = steer.E, dive.E
    return A, B


class Vehicle(FinnedPlant):
    """Linearised AUV with fins, disturbances and noisy sensors. SI units, radians.
    A :class:`auv_plant_sim.models.Plant`."""

    def __init__(self, params: VehicleParams, disturbance: DisturbanceConfig | None = None,
                 seed: int = 0, dt: float = 0.01, initial: dict | None = None) -> None:
        super().__init__(params, disturbance, seed, dt, initial)
        self.steer, self.dive = steering_model(params), dive_plane_model(params)
        self.states = self.steer.states + self.dive.states
        self.Ad, self.Bd = discretize(*_block_model(self.steer, self.dive), dt)
        # Read once: the step below runs 100 times a simulated second.
        self._neg_m = (-params["m"], -params["m"] * params["x_G"])
        self._u0 = params["u0"]
        self._limits = tuple(DIVERGENCE_LIMITS[k] for k in ("v", "r", "q", "theta", "w"))
        self.reset()

    def reset(self) -> None:
        """Back to the initial state and the start of every random stream."""
        self.x = np.zeros(len(self.states))
        for i, name in enumerate(self.states):
            self.x[i] = float(self._initial.get(name, 0.0))
        self._start()
        self.north = self.east = 0.0
        self.steer_diverged = False
        self.dive_diverged = False

    def _cross_current_change(self, speed: float, direction: float, psi: float) -> float:
        """The change over one step of the current in NED, seen along body y at heading ψ [m/s].

        Only the current's own change in NED forces the hull, as −M_RB ν̇_c: for a current
        constant in NED the equations in the relative velocity carry no current term
        (Fossen 2011, Property 8.1), however the vehicle turns. So both samples are
        projected at the same heading; a turn alone changes nothing here.
        """
        return speed * math.sin(direction - psi) - self._speed * math.sin(self._direction - psi)

    def _advance(self, fins: np.ndarray) -> None:
        d = self.dist
        speed, direction = d.speed.next(), d.direction.next()
        v, _, psi = self.x[:3].tolist()
        v_c_dot = self._cross_current_change(speed, direction, psi) / self.dt
        self._speed, self._direction = speed, direction
        neg_m, neg_m_xg = self._neg_m
        u = np.array((fins[0], fins[1], neg_m * v_c_dot, neg_m_xg * v_c_dot + d.yaw_moment.next(),
                      d.pitch_moment.next(), d.vertical.next()))
        # ndarray.dot gives matmul's numbers for a matrix and a vector at half its call cost.
        x_new = self.Ad.dot(self.x) + self.Bd.dot(u)
        self._check_divergence(x_new)
        if self.steer_diverged:
            x_new[:3] = self.x[:3]
        if self.dive_diverged:
            x_new[3:] = self.x[3:]
        self.x = x_new
        u0, dt = self._u0, self.dt
        self.north += dt * (u0 * math.cos(psi) - v * math.sin(psi) + speed * math.cos(direction))
        self.east += dt * (u0 * math.sin(psi) + v * math.cos(psi) + speed * math.sin(direction))

    def _check_divergence(self, x: np.ndarray) -> None:
        xs = x.tolist()
        lim_v, lim_r, lim_q, lim_theta, lim_w = self._limits
        # `not (a <= b)` is also true for NaN; a diverged subsystem stays so.
        if not (self.steer_diverged or (abs(xs[0]) <= lim_v and abs(xs[1]) <= lim_r and math.isfinite(xs[2]))):
            self.steer_diverged = True
        if not (self.dive_diverged or (abs(xs[-3]) <= lim_q and abs(xs[-2]) <= lim_theta and math.isfinite(xs[-1])
                                       and (len(xs) == 6 or abs(xs[3]) <= lim_w))):
            self.dive_diverged = True

    def diverged(self, channel: str) -> bool:
        """Whether the subsystem a channel controls has left the model's range (rudder: never)."""
        if channel == "yaw":
            return self.steer_diverged
        if channel in ("pitch", "depth"):
            return self.dive_diverged
        return False

    def measure(self) -> dict[str, float]:
        """Noisy sensor readings (one noise draw per call): yaw, pitch, depth, rudder, stern."""
        n = self.dist.sensor_noise()
        return {
            "roll": 0.0,
            "yaw": float(self.x[2] + n[0]),
            "pitch": float(self.x[-2] + n[1]),
            "depth": float(self.x[-1] + n[2]),
            "rudder": float(self.fins[0] + n[3]),
            "stern": float(self.fins[1] + n[4]),
            "north": self.north,
            "east": self.east,
        }

    def _true_rates(self) -> tuple[float, float, float]:
        """(p, q, r): the linear planes have no roll, q and r are their states."""
        return 0.0, float(self.x[-3]), float(self.x[1])

    def true_state(self) -> dict[str, np.ndarray]:
        """Noise-free state for the LQI and the MPC oracle: steer [v, r, ψ], dive [q, θ, z], fins [δr, δs]."""
        return {"steer": self.x[:3].copy(), "dive": self.x[-3:].copy(), "fins": self.fins.copy()}


LINEAR = PlantModel("linear", "linearised steering and dive planes (the paper's models)", Vehicle)
"""The model a vehicle flies with unless its params.yaml names another (registered in setup.py)."""
