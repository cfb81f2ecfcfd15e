"""``example-drift``: the linear model in a constant current, the worked example of docs/physics.md.

The vehicle's params.yaml says ``model: example-drift``. The hull moves as the linear model's
(a current constant over ground does not force it, Fossen 2011, Property 8.1); only the track
over ground drifts, ``CURRENT`` m/s to the north on top of what the scenario's ``disturbance``
section already gives.
"""

from __future__ import annotations

import numpy as np

from auv_plant_sim.disturbance import DisturbanceConfig
from auv_plant_sim.models import PlantModel
from auv_plant_sim.vehicle import Vehicle
from auv_vehicles.params import VehicleParams

CURRENT = 0.5
"""The extra current [m/s], flowing to the north."""


class Drifting:
    """The Plant protocol (auv_plant_sim.models): ``params``, ``rejected_commands``, ``fins``,
    ``step``, ``measure``, ``true_state``, ``diverged``; each but the track is the linear one's."""

    def __init__(self, params: VehicleParams, disturbance: DisturbanceConfig, seed: int, dt: float,
                 initial: dict[str, float]) -> None:
        self.linear = Vehicle(params, disturbance, seed, dt, initial)
        self.params, self.dt = params, dt
        self.drift = 0.0

    @property
    def rejected_commands(self) -> int:
        return self.linear.rejected_commands

    @property
    def fins(self) -> np.ndarray:
        return self.linear.fins

    def step(self, command: tuple[float, float] | np.ndarray) -> None:
        self.linear.step(command)
        self.drift += CURRENT * self.dt

    def measure(self) -> dict[str, float]:
        m = self.linear.measure()
        m["north"] += self.drift
        return m

    def true_state(self) -> dict[str, np.ndarray]:
        return self.linear.true_state()

    def diverged(self, channel: str) -> bool:
        return self.linear.diverged(channel)


MODEL = PlantModel("example-drift", "linear, in a 0.5 m/s current to the north (example plugin)", Drifting)
