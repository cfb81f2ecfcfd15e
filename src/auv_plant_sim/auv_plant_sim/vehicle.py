"""The ``linear`` plant model: steering and dive-plane models, fin servos, disturbances, sensors.

One class holds the parameter set and one :meth:`Vehicle.step`, in the spirit of Fossen's
PythonVehicleSimulator. It is the default entry of the table of plant models
(:data:`LINEAR`, :mod:`auv_plant_sim.models`); the offline closed loop and the ``plant_sim``
node both drive it, so they produce the same numbers for the same scenario and seed.

Each step of length h: the fin servos move towards the command (lag, rate limit,
saturation), then both linear models advance by the exact zero-order-hold solution with
the new fin angles and the disturbances held over the step, then position over ground
is integrated from the heading, the relative sway and the current.
"""

from __future__ import annotations

import math

import numpy as np

from auv_plant_sim.disturbance import DisturbanceConfig, Disturbances
from auv_plant_sim.models import PlantModel
from auv_plant_sim.servo import FinServos
from auv_vehicles.models import LinearModel, discretize, dive_model, steering_model
from auv_vehicles.params import VehicleParams

# A linear model is meaningless far from its operating point; past these a subsystem
# (steering or dive plane) is declared diverged and its state frozen
# (|v| m/s, |r| rad/s, |q| rad/s, |θ| rad). The other subsystem runs on.
DIVERGENCE_LIMITS = {"v": 20.0, "r": 3.0, "q": 3.0, "theta": math.pi / 2}


def _block_model(steer: LinearModel, dive: LinearModel) -> tuple[np.ndarray, np.ndarray]:
    """The 6-state system x = [v, r, ψ, q, θ, z] with inputs [δr, δs, Y, N, M, w_c]."""
    A = np.zeros((6, 6))
    A[:3, :3], A[3:, 3:] = steer.A, dive.A
    B = np.zeros((6, 6))
    B[:3, 0], B[3:, 1] = steer.B, dive.B
    B[:3, 2:4], B[3:, 4:6] = steer.E, dive.E
    return A, B


class Vehicle:
    """Linearised AUV with fins, disturbances and noisy sensors. SI units, radians.
    A :class:`auv_plant_sim.models.Plant`."""

    def __init__(self, params: VehicleParams, disturbance: DisturbanceConfig | None = None,
                 seed: int = 0, dt: float = 0.01, initial: dict | None = None) -> None:
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"plant dt must be > 0 s, got {dt}")
        self.params, self.dt, self.seed = params, dt, seed
        self.cfg = disturbance or DisturbanceConfig()
        self.steer, self.dive = steering_model(params), dive_model(params)
        self.Ad, self.Bd = discretize(*_block_model(self.steer, self.dive), dt)
        self.servos = FinServos(params.fins, 2)
        # Read once: the step below runs 100 times a simulated second.
        self._neg_m = (-params["m"], -params["m"] * params["x_G"])
        self._u0 = params["u0"]
        self._limits = tuple(DIVERGENCE_LIMITS[k] for k in ("v", "r", "q", "theta"))
        self._initial = dict(initial or {})
        self.reset()

    def reset(self) -> None:
        """Back to the initial state and the start of every random stream."""
        self.x = np.zeros(6)
        for i, name in enumerate(("v", "r", "psi", "q", "theta", "z")):
            self.x[i] = float(self._initial.get(name, 0.0))
        self.servos.reset()
        self.dist = Disturbances(self.cfg, self.dt, self.seed)
        self.t = 0.0
        self.k = 0
        self.north = self.east = 0.0
        self.steer_diverged = False
        self.dive_diverged = False
        self.rejected_commands = 0
        self._last_cmd = (0.0, 0.0)
        # The current's first sample is its state at t = 0, so the run does not start
        # with a spurious jump in the current (an impulse of −M_RB ν̇_c).
        self._speed, self._direction = self.dist.speed.next(), self.dist.direction.next()

    def _cross_current_change(self, speed: float, direction: float, psi: float) -> float:
        """The change over one step of the current in NED, seen along body y at heading ψ [m/s].

        Only the current's own change in NED forces the hull, as −M_RB ν̇_c: for a current
        constant in NED the equations in the relative velocity carry no current term
        (Fossen 2011, Property 8.1), however the vehicle turns. So both samples are
        projected at the same heading; a turn alone changes nothing here.
        """
        return speed * math.sin(direction - psi) - self._speed * math.sin(self._direction - psi)

    def step(self, command: tuple[float, float] | np.ndarray) -> None:
        """Advance one dt with fin commands (rudder, stern) [rad]; non-finite ones are rejected."""
        cmd = (float(command[0]), float(command[1])) if len(command) == 2 else ()
        if not cmd or not (math.isfinite(cmd[0]) and math.isfinite(cmd[1])):
            self.rejected_commands += 1
            cmd = self._last_cmd
        self._last_cmd = cmd
        fins = self.servos.step(cmd, self.dt)
        self._advance(fins)
        self.k += 1
        self.t = self.k * self.dt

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
        v, r, psi, q, theta, z = x.tolist()
        lim_v, lim_r, lim_q, lim_theta = self._limits
        # `not (a <= b)` is also true for NaN.
        if not (abs(v) <= lim_v and abs(r) <= lim_r and math.isfinite(psi)):
            self.steer_diverged = True
        if not (abs(q) <= lim_q and abs(theta) <= lim_theta and math.isfinite(z)):
            self.dive_diverged = True

    def diverged(self, channel: str) -> bool:
        """Whether the subsystem a channel controls has left the model's range (rudder: never)."""
        if channel == "yaw":
            return self.steer_diverged
        if channel in ("pitch", "depth"):
            return self.dive_diverged
        return False

    @property
    def fins(self) -> np.ndarray:
        return self.servos.angle

    def measure(self) -> dict[str, float]:
        """Noisy sensor readings (one noise draw per call): yaw, pitch, depth, rudder, stern."""
        n = self.dist.sensor_noise()
        return {
            "roll": 0.0,
            "yaw": float(self.x[2] + n[0]),
            "pitch": float(self.x[4] + n[1]),
            "depth": float(self.x[5] + n[2]),
            "rudder": float(self.fins[0] + n[3]),
            "stern": float(self.fins[1] + n[4]),
            "north": self.north,
            "east": self.east,
        }

    def true_state(self) -> dict[str, np.ndarray]:
        """Noise-free state for the LQI and the MPC oracle: steer [v, r, ψ], dive [q, θ, z], fins [δr, δs]."""
        return {"steer": self.x[:3].copy(), "dive": self.x[3:].copy(), "fins": self.fins.copy()}


LINEAR = PlantModel("linear", "linearised steering and dive planes (the paper's models)", Vehicle)
"""The model a vehicle flies with unless its params.yaml names another (registered in setup.py)."""
