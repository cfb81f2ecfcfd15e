"""The scenario overrides of ``sim.launch.py`` (``duration``, ``seed``, ``vehicle``), without ``launch``.

``duration:=S`` and ``seed:=N`` become the nodes' ``duration`` and ``seed`` parameters, as
``auv launch --duration/--seed`` passes them (every node applies them to the scenario it
loads: ``auv_graph.scenario.graph_scenario``). ``vehicle:=NAME`` (a shipped vehicle or a
vehicle folder) has no node parameter: the launch writes a copy of the scenario with
``vehicle.set`` replaced, checked as a node would check it, and the nodes get that file.
An empty value leaves the scenario's own setting.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from auv_experiments.scenario import ScenarioError, load_scenario
from auv_graph.scenario import resolve_scenario
from auv_vehicles.folder import is_path
from auv_vehicles.params import load_params


class LaunchArgError(ValueError):
    """A launch argument's value cannot be used (one line: the argument and why)."""


def scenario_overrides(duration: str, seed: str) -> dict[str, float | int]:
    """The node parameters for ``duration:=`` and ``seed:=`` (the ones given, checked)."""
    params: dict[str, float | int] = {}
    if duration.strip():
        try:
            value = float(duration)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise LaunchArgError(f"duration: '{duration}' is not a number of seconds > 0")
        params["duration"] = value
    if seed.strip():
        try:
            params["seed"] = int(seed)
        except ValueError:
            raise LaunchArgError(f"seed: '{seed}' is not an integer >= 0") from None
        if params["seed"] < 0:
            raise LaunchArgError(f"seed: '{seed}' is not an integer >= 0")
    return params


def scenario_with_vehicle(scenario: str, vehicle: str, into: Path) -> Path:
    """A copy of ``scenario`` (a path or a shipped name) flying ``vehicle``, written in ``into``."""
    source = resolve_scenario(scenario)
    try:
        doc = yaml.safe_load(source.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise LaunchArgError(f"scenario: cannot read '{scenario}': {exc}") from None
    if not isinstance(doc, dict):
        raise LaunchArgError(f"scenario: '{scenario}' is not a scenario mapping")
    value = str(Path(vehicle).expanduser().resolve()) if is_path(vehicle) else vehicle
    try:
        load_params(value)
    except (OSError, ValueError) as exc:
        raise LaunchArgError(f"vehicle: '{vehicle}': {exc}") from None
    vehicle_doc = doc.get("vehicle") if isinstance(doc.get("vehicle"), dict) else {}
    doc["vehicle"] = {**vehicle_doc, "set": value}
    into.mkdir(parents=True, exist_ok=True)
    path = into / f"{source.stem}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    try:
        load_scenario(path)
    except ScenarioError as exc:
        raise LaunchArgError(f"vehicle: '{vehicle}' with scenario '{scenario}': {exc}") from None
    return path
