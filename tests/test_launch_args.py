"""sim.launch.py's scenario overrides (auv_bringup.launch_args), offline: ``duration:=`` and
``seed:=`` as the nodes' parameters, ``vehicle:=`` as a checked copy of the scenario."""

from __future__ import annotations

import pytest
import yaml

from auv_bringup.launch_args import LaunchArgError, scenario_overrides, scenario_with_vehicle
from auv_experiments.scenario import load_scenario
from auv_graph.scenario import graph_scenario


@pytest.mark.parametrize(("duration", "seed", "params"), [
    ("", "", {}),
    ("10", "", {"duration": 10.0}),
    ("", "3", {"seed": 3}),
    ("600.5", "0", {"duration": 600.5, "seed": 0}),
    (" 2e1 ", "", {"duration": 20.0}),
])
def test_duration_and_seed_become_the_nodes_parameters(duration, seed, params):
    got = scenario_overrides(duration, seed)
    assert got == params
    assert all(type(got[k]) is type(v) for k, v in params.items()), "a double and an integer parameter"


@pytest.mark.parametrize(("duration", "seed", "words"), [
    ("ten", "", "duration: 'ten' is not a number of seconds > 0"),
    ("0", "", "duration: '0'"),
    ("-5", "", "duration: '-5'"),
    ("nan", "", "duration: 'nan'"),
    ("inf", "", "duration: 'inf'"),
    ("", "1.5", "seed: '1.5' is not an integer >= 0"),
    ("", "-1", "seed: '-1' is not an integer >= 0"),
])
def test_a_bad_duration_or_seed_is_one_line_naming_the_argument(duration, seed, words):
    with pytest.raises(LaunchArgError) as err:
        scenario_overrides(duration, seed)
    assert str(err.value) == words or str(err.value).startswith(words)
    assert "\n" not in str(err.value)


def test_the_overrides_are_what_a_node_applies_to_the_scenario():
    params = scenario_overrides("12.5", "7")
    scn = graph_scenario("yaw-random-rnf", params["seed"], params["duration"])
    assert (scn.duration, scn.seed) == (12.5, 7)


def test_vehicle_replaces_the_scenarios_vehicle_set_and_keeps_the_rest(tmp_path):
    path = scenario_with_vehicle("yaw-random-rnf", "remus100", tmp_path / "copies")
    original, copy = load_scenario("yaw-random-rnf"), load_scenario(path)
    assert (original.vehicle_set, copy.vehicle_set) == ("paper", "remus100")
    assert copy.to_dict() | {"vehicle": None} == original.to_dict() | {"vehicle": None}
    assert path.parent == tmp_path / "copies"


def test_a_vehicle_folder_is_given_to_the_nodes_as_an_absolute_path(tmp_path, monkeypatch):
    from auv_vehicles.folder import VEHICLES_DIR

    folder = tmp_path / "mysub"
    folder.mkdir()
    (folder / "params.yaml").write_text((VEHICLES_DIR / "remus100" / "params.yaml").read_text())
    monkeypatch.chdir(tmp_path)
    path = scenario_with_vehicle("yaw-random-rnf", "./mysub", tmp_path / "copies")
    assert yaml.safe_load(path.read_text())["vehicle"]["set"] == str(folder)


@pytest.mark.parametrize(("scenario", "vehicle", "words"), [
    ("yaw-random-rnf", "no-such-vehicle", "vehicle: 'no-such-vehicle': "),
    ("yaw-random-rnf", "./nowhere", "vehicle: './nowhere': "),
    ("no-such-scenario", "paper", "scenario: cannot read 'no-such-scenario'"),
])
def test_a_bad_vehicle_or_scenario_is_one_line_before_any_node_starts(tmp_path, scenario, vehicle, words):
    with pytest.raises(LaunchArgError) as err:
        scenario_with_vehicle(scenario, vehicle, tmp_path)
    assert str(err.value).startswith(words), err.value
    assert "\n" not in str(err.value)


def test_the_launch_file_declares_the_overrides():
    from pathlib import Path

    import auv_bringup

    text = (Path(auv_bringup.__file__).parents[1] / "launch" / "sim.launch.py").read_text()
    for name in ("duration", "seed", "vehicle"):
        assert f'DeclareLaunchArgument("{name}"' in text
