"""The ``fossen-6dof`` plant model: the nonlinear 6-DOF hull of :mod:`auv_plant_sim.sixdof_dynamics`
with the linear model's fin servos, disturbances and sensors (:mod:`auv_plant_sim.vehicle`).

Each step of length h: the fin servos move towards the command, then one RK4 step of the 6-DOF
equations with the new fin angles, the disturbance moments and the current held over the step.
As in the linear model, the state's velocities are relative to the water: a current constant in
NED moves only the track (Fossen 2011, Property 8.1), and its change over a step forces the hull
as −M_RB ν̇_c, both samples projected at the same attitude. The vertical current adds to ż.

The run starts at u₀, rolled to the trim angle at which the CG balances the propeller torque
(:func:`auv_plant_sim.sixdof_dynamics.trim_roll`, −5.3° for REMUS 100), so a straight, level
start is an equilibrium; the scenario's ``initial`` sets v, r, ψ, q, θ, z as for the linear model.
"""

from __future__ import annotations

import math

import numpy as np

from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.finned_plant import FinnedPlant
from auv_plant_sim.models import PlantModel
from auv_plant_sim.sixdof_dynamics import body_from_ned, hull, rk4, trim_roll
from auv_vehicles.params import VehicleParams

U, V, W, P, Q, R, NORTH, EAST, DOWN, PHI, THETA, PSI = range(12)
INITIAL = {"v": V, "r": R, "psi": PSI, "q": Q, "theta": THETA, "z": DOWN}
"""Where each of the scenario's ``initial`` values goes in the 12-state."""
LIMITS = {"v": 5.0, "rate": 3.0, "theta": math.radians(80.0), "phi": math.radians(80.0), "depth": 1000.0}
"""Past these the run has left the model's range (|v| m/s, |p|, |q|, |r| rad/s, |θ|, |φ| rad, |z| m),
as past a surge below 0.05 m/s (the fin lift ∝ u² is gone) or a non-finite state."""


class SixDof(FinnedPlant):
    """REMUS-like AUV in 6 DOF with fins, disturbances and noisy sensors. SI units, radians.
    A :class:`auv_plant_sim.models.Plant`."""

    def __init__(self, params: VehicleParams, disturbance: DisturbanceConfig | None = None,
                 seed: int = 0, dt: float = 0.01, initial: dict | None = None) -> None:
        super().__init__(params, disturbance, seed, dt, initial)
        self.hull = hull(params)
        self.reset()

    def reset(self) -> None:
        """Back to the initial state and the start of every random stream."""
        self.x = np.zeros(12)
        self.x[U] = self.hull.u0
        self.x[PHI] = trim_roll(self.hull.c)
        for name, i in INITIAL.items():
            self.x[i] = float(self._initial.get(name, self.x[i]))
        self._start()
        self.left_range = False

    def _current_force(self, speed: float, direction: float) -> tuple[float, ...]:
        """−M_RB ν̇_c of the current's change over the step, both samples at this attitude."""
        change = (speed * math.cos(direction) - self._speed * math.cos(self._direction),
                  speed * math.sin(direction) - self._speed * math.sin(self._direction), 0.0)
        x = self.x
        a = [c / self.dt for c in body_from_ned(change, float(x[PHI]), float(x[THETA]), float(x[PSI]))]
        c = self.hull.c
        m, xg, zg = c["m"], c["x_G"], c["z_G"]
        # −[m a; m r_G × a] with r_G = (x_G, 0, z_G)
        return (-m * a[0], -m * a[1], -m * a[2], m * zg * a[1], -m * (zg * a[0] - xg * a[2]), -m * xg * a[1])

    def _advance(self, fins: np.ndarray) -> None:
        fins = (float(fins[0]), float(fins[1]))
        d = self.dist
        speed, direction = d.speed.next(), d.direction.next()
        force = self._current_force(speed, direction)
        self._speed, self._direction = speed, direction
        yaw_moment, pitch_moment, vertical = d.yaw_moment.next(), d.pitch_moment.next(), d.vertical.next()
        if self.left_range:
            return
        tau = (force[0], force[1], force[2], force[3], force[4] + pitch_moment, force[5] + yaw_moment)
        current = (speed * math.cos(direction), speed * math.sin(direction), vertical)
        x_new = rk4(self.hull, self.x, self.dt, fins, tau, current)
        if self._out_of_range(x_new):
            self.left_range = True
            return
        self.x = x_new

    @staticmethod
    def _out_of_range(x: np.ndarray) -> bool:
        # `not (a <= b)` is also true for NaN.
        lim = LIMITS
        return not (np.isfinite(x).all() and x[U] >= 0.05 and abs(x[V]) <= lim["v"]
                    and max(abs(x[P]), abs(x[Q]), abs(x[R])) <= lim["rate"]
                    and abs(x[THETA]) <= lim["theta"] and abs(x[PHI]) <= lim["phi"]
                    and abs(x[DOWN]) <= lim["depth"])

    def diverged(self, channel: str) -> bool:
        """Whether the state has left the model's range: the hull is coupled, so every channel's
        subsystem has (the state is frozen where it left; rudder: never, as the linear model)."""
        return self.left_range and channel in ("yaw", "pitch", "depth")

    def measure(self) -> dict[str, float]:
        """Noisy sensor readings (one noise draw per call); roll and the track are noise-free."""
        n = self.dist.sensor_noise()
        x = self.x
        return {
            "roll": float(x[PHI]),
            "yaw": float(x[PSI] + n[0]),
            "pitch": float(x[THETA] + n[1]),
            "depth": float(x[DOWN] + n[2]),
            "rudder": float(self.fins[0] + n[3]),
            "stern": float(self.fins[1] + n[4]),
            "north": float(x[NORTH]),
            "east": float(x[EAST]),
        }

    def _true_rates(self) -> tuple[float, float, float]:
        x = self.x
        return float(x[P]), float(x[Q]), float(x[R])

    def true_state(self) -> dict[str, np.ndarray]:
        """Noise-free state in the linear model's terms: steer [v, r, ψ], dive [q, θ, z], fins [δr, δs]."""
        x = self.x
        return {"steer": x[[V, R, PSI]].copy(), "dive": x[[Q, THETA, DOWN]].copy(), "fins": self.fins.copy()}


SIXDOF = PlantModel("fossen-6dof", "nonlinear 6-DOF (Fossen's equations, Prestero's REMUS 100 coefficients)", SixDof)
"""The 6-DOF model (registered in setup.py); its vehicle's params.yaml carries a ``nonlinear:`` section."""
