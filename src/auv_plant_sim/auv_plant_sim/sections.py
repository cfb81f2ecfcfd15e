"""The scenario sections the plant owns: ``disturbance`` and ``initial``, and the check
each node and the ``auv`` command run on them (see :mod:`auv_graph.scenario`); and of the
``vehicle`` section the one thing the graph cannot check: that the plant model its parameter
set names is installed (:mod:`auv_plant_sim.models`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_graph.scenario import VEHICLE
from auv_graph.schema import ConfigError, Section, number
from auv_plant_sim.disturbance import DISTURBANCE
from auv_plant_sim.models import plant_model
from auv_vehicles.folder import params_file
from auv_vehicles.params import load_params

INITIAL = Section({
    "v": number(0.0, "sway velocity", "m/s"),
    "r": number(0.0, "yaw rate", "rad/s"),
    "psi": number(0.0, "yaw (heading deviation)", "rad"),
    "q": number(0.0, "pitch rate", "rad/s"),
    "theta": number(0.0, "pitch", "rad"),
    "z": number(0.0, "depth deviation", "m"),
}, "the initial state (deviations from straight, level flight)")


def check_disturbance(value: Any, path: str, header: Mapping[str, Any]) -> None:
    DISTURBANCE.check(value, path)


def check_initial(value: Any, path: str, header: Mapping[str, Any]) -> None:
    INITIAL.check(value, path)


def check_vehicle(value: Any, path: str, header: Mapping[str, Any]) -> None:
    """The model the vehicle's params.yaml names is an installed plant model (the header's check
    has taken the rest of the section)."""
    vehicle = VEHICLE.check(value, path, fill=True)["set"]
    try:
        plant_model(load_params(vehicle).model)
    except ConfigError as exc:
        raise ConfigError(f"{path}.set: {params_file(vehicle)}: {exc}") from None


SECTIONS = {"disturbance": check_disturbance, "initial": check_initial, "vehicle": check_vehicle}
"""What the plant node checks of a scenario besides the header."""
