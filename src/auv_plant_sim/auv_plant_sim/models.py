"""The table of plant models: what the simulator can fly a vehicle with, each a :class:`PlantModel`.

A model registers its :class:`PlantModel` under the entry-point group :data:`GROUP` (name: the
model's name; value: the object), the shipped ``linear`` one in this package's setup.py and a
plugin in its own (docs/physics.md, "Plant models: bring your own"). A vehicle's ``params.yaml``
names its model (``model:``, default ``linear``); :func:`auv_plant_sim.plant_loop.make_vehicle`
builds it, so the plant node, the offline loop and the suite fly whichever model the vehicle
names. The controllers' design models stay the linear ones of :mod:`auv_vehicles.models`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from importlib.metadata import entry_points
from typing import Protocol

import numpy as np

from auv_graph.schema import ConfigError
from auv_plant_sim.disturbance import DisturbanceConfig
from auv_vehicles.params import VehicleParams

GROUP = "auv_plant_sim.models"
"""The entry-point group every plant model registers under."""


class Plant(Protocol):
    """What the plant loops (:mod:`auv_plant_sim.plant_loop`) and the run's metrics read of a
    simulated vehicle. One :meth:`step` is one plant step of the ``dt`` it was built with."""

    @property
    def params(self) -> VehicleParams:
        """The true plant's parameter set (the loops read its fin limit)."""

    @property
    def rejected_commands(self) -> int:
        """How many non-finite fin commands :meth:`step` was given and did not apply."""

    @property
    def fins(self) -> np.ndarray:
        """The fin angles now, [rudder, stern] [rad]."""

    def step(self, command: tuple[float, float] | np.ndarray) -> None:
        """Advance one ``dt`` with the fin commands (rudder, stern) [rad]."""

    def measure(self) -> dict[str, float]:
        """The sensors now, one noise draw per call: roll, yaw, pitch, depth, rudder, stern [rad, m]
        and north, east over ground [m]."""

    def rates(self) -> tuple[float, float, float]:
        """A gyro's reading now: the body rates (p, q, r) [rad/s] about FRD plus the gyro's error
        (the disturbance section's ``gyro_bias`` and ``noise_gyro``; its own random stream)."""

    def true_state(self) -> dict[str, np.ndarray]:
        """The noise-free state: ``steer`` [v, r, ψ], ``dive`` [q, θ, z], ``fins`` [δr, δs]
        (the ``sim/true_state`` topic, :data:`auv_graph.contract.TRUE_STATE_NAMES`)."""

    def diverged(self, channel: str) -> bool:
        """Whether the subsystem a channel controls has left the model's range (the run ends)."""


Builder = Callable[[VehicleParams, DisturbanceConfig, int, float, dict[str, float]], Plant]
"""``build(params, disturbance, seed, dt, initial)``: the plant of a parameter set, with the
scenario's checked ``disturbance`` levels, its seed, the plant step [s] and its ``initial`` state."""


@dataclass(frozen=True)
class PlantModel:
    """One plant model: its name (what ``model:`` in a params.yaml says), a title, its builder."""

    name: str
    title: str
    build: Builder


@cache
def installed() -> dict[str, PlantModel]:
    """Every registered plant model by name, in name order."""
    found = {}
    for ep in entry_points(group=GROUP):
        model = ep.load()
        if not isinstance(model, PlantModel) or model.name != ep.name:
            raise TypeError(f"entry point {GROUP}:{ep.name} ({ep.value}) is not the PlantModel named '{ep.name}'")
        found[model.name] = model
    return dict(sorted(found.items()))


def names() -> tuple[str, ...]:
    """The installed models' names."""
    return tuple(installed())


def plant_model(name: str) -> PlantModel:
    """The installed model ``name``; a ConfigError naming the installed ones if there is none."""
    found = installed().get(name)
    if found is None:
        raise ConfigError(f"model: '{name}' is not one of the installed plant models ({', '.join(names())})")
    return found
