"""Scenarios as the ``auv`` command and the experiments read them: the header and every
section checked, each by the package that owns it (see :mod:`auv_graph.scenario`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from auv_graph import scenario as graph
from auv_graph.scenario import Scenario, ScenarioError
from auv_plant_sim.sections import SECTIONS as PLANT_SECTIONS
from auv_reference.spec import SECTIONS as REFERENCE_SECTIONS
from auv_rnf_controller.settings import SECTIONS as CONTROLLER_SECTIONS

ALL_SECTIONS = {**REFERENCE_SECTIONS, **CONTROLLER_SECTIONS, **PLANT_SECTIONS}
"""Every section of a scenario besides the header, with its owner's check."""

__all__ = ["ALL_SECTIONS", "Scenario", "ScenarioError", "graph_scenario", "load_scenario", "scenario_from_dict"]


def scenario_from_dict(doc: Any, source: str = "scenario") -> Scenario:
    """A scenario mapping with every section checked."""
    return graph.scenario_from_dict(doc, source, ALL_SECTIONS)


def load_scenario(path: str | Path) -> Scenario:
    """A scenario file (or a shipped scenario's name) with every section checked."""
    return graph.load_scenario(graph.resolve_scenario(str(path)), ALL_SECTIONS)


def graph_scenario(value: str, seed: int = -1, duration: float = 0.0, plant_rate: float = 0.0) -> Scenario:
    """A scenario path or shipped name, with the node overrides, every section checked."""
    return graph.graph_scenario(value, seed, duration, plant_rate, ALL_SECTIONS)


def shipped_scenarios_dir() -> Path:
    """The first installed ``share/auv_bringup/scenarios`` (the shipped scenarios)."""
    for d in graph.shipped_scenarios_dirs():
        if d.is_dir():
            return d
    raise ScenarioError("no shipped scenarios found: is AMENT_PREFIX_PATH set to the install (or venv) prefix?")
