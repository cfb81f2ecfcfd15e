"""The scenario sections the plant owns: ``disturbance`` and ``initial``, and the check
each node and the ``auv`` command run on them (see :mod:`auv_graph.scenario`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_graph.schema import Section, number
from auv_plant_sim.disturbance import DISTURBANCE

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


SECTIONS = {"disturbance": check_disturbance, "initial": check_initial}
"""What the plant node checks of a scenario besides the header."""
