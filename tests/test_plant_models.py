"""Plant models as entry points (auv_plant_sim.models, docs/physics.md): the table holds the
shipped ``linear`` model; a vehicle's params.yaml names its model (default linear); an unknown
name is one line, offline and from ``auv simulate``; a model from outside the stack
(tests/plugins/auv_example_model), pip-installed into a folder of its own, is flown by
``auv simulate`` (a scenario and a suite) and by the plant node in the lockstep graph, with no
edit to the stack.

Everything that sees the plugin runs in a subprocess, so no other test's table of models has it.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_util import VENV, params_file, ros_env
from plugin_util import install_plugin, run

from auv_experiments.closed_loop import run as run_offline
from auv_experiments.scenario import ScenarioError, scenario_from_dict
from auv_graph.schema import ConfigError
from auv_plant_sim import models
from auv_plant_sim.vehicle import LINEAR, Vehicle
from auv_vehicles.folder import copy_vehicle
from auv_vehicles.params import load_params

MODEL = "example-drift"
CURRENT = 0.5
"""The plugin's extra current to the north [m/s] (auv_example_model.CURRENT)."""
DOMAIN = 40
"""This file's ROS_DOMAIN_ID."""
SCENARIO = {"name": "model-depth", "channel": "depth", "reference": {"kind": "sine", "amplitude": 2.0, "period": 60.0},
            "controller": {"kind": "pid-table3"}, "duration": 30.0, "seed": 2,
            "disturbance": {"yaw_moment_sigma": 10.0, "noise_depth": 0.02}}
VEHICLE_MODE = {"name": "model-vehicle", "channel": ["yaw", "depth"],
                "reference": {"yaw": {"kind": "sine", "amplitude": 0.2, "period": 60.0},
                              "depth": {"kind": "sine", "amplitude": 2.0, "period": 60.0}},
                "controller": {"yaw": {"kind": "pid-tuned"}, "depth": {"kind": "pid-tuned"}},
                "duration": 20.0, "seed": 4, "disturbance": {"current_speed": 0.3, "noise_yaw": 0.00035}}


def vehicle(tmp: Path, folder: str, model: str | None) -> Path:
    """A copy of the ``paper`` vehicle (named ``paper``) whose params.yaml names ``model`` (None: no key)."""
    dest = tmp / folder
    copy_vehicle("paper", dest, name="paper")
    if model is not None:
        params = dest / "params.yaml"
        params.write_text(f"model: {model}\n{params.read_text()}")
    return dest


def scenario_file(tmp: Path, doc: dict, folder: Path) -> Path:
    path = tmp / f"{doc['name']}-{folder.name}.yaml"
    path.write_text(yaml.safe_dump(doc | {"vehicle": {"set": str(folder)}}, sort_keys=False))
    return path


def test_the_table_holds_the_linear_model():
    assert "linear" in models.names()
    assert models.plant_model("linear") is LINEAR and LINEAR.build is Vehicle
    assert load_params("paper").model == "linear"  # the default of a params.yaml that names none


def test_a_vehicle_naming_the_linear_model_flies_as_one_naming_none(tmp_path):
    named, unnamed = vehicle(tmp_path, "named", "linear"), vehicle(tmp_path, "unnamed", None)
    assert load_params(named).model == load_params(unnamed).model == "linear"
    a, b = (run_offline(scenario_from_dict(SCENARIO | {"vehicle": {"set": str(v)}})) for v in (named, unnamed))
    assert sorted(a.series) == sorted(b.series)
    for key in a.series:
        assert a.series[key].tobytes() == b.series[key].tobytes(), key
    assert json.dumps(a.metrics, sort_keys=True, default=float) == json.dumps(b.metrics, sort_keys=True, default=float)


def test_an_unknown_model_is_one_line_naming_the_installed_ones(tmp_path):
    with pytest.raises(ConfigError, match=r"^model: 'nosuch' is not one of the installed plant models \(.*linear"):
        models.plant_model("nosuch")
    bad = vehicle(tmp_path, "bad", "nosuch")
    want = f"vehicle.set: {bad / 'params.yaml'}: model: 'nosuch' is not one of the installed plant models ("
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(SCENARIO | {"vehicle": {"set": str(bad)}})
    assert str(exc.value).startswith(want) and "\n" not in str(exc.value)
    with pytest.raises(ValueError, match="'model' must be a plant model's name"):
        load_params(vehicle(tmp_path, "typed", "[1, 2]"))
    suite = ["--suite", "paper", "--vehicle", str(bad), "--controllers", "pid-table3", "--channels", "yaw",
             "--seeds", "1", "--duration", "20", "--jobs", "1", "--quiet"]
    for args in ([str(scenario_file(tmp_path, SCENARIO, bad))], suite):
        proc = subprocess.run([str(VENV / "bin" / "auv"), "simulate", *args, "--out", str(tmp_path / "out")],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and want in lines[0], proc.stderr


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory) -> Path:
    """The plugin installed into a folder of its own (tests/plugin_util.py)."""
    return install_plugin("auv_example_model", tmp_path_factory.mktemp("plugin"))


def series(out: Path) -> dict[str, np.ndarray]:
    with np.load(out / "series.npz") as npz:
        return {k: npz[k] for k in npz.files}


def test_auv_simulate_flies_a_plugin_model_and_only_its_track_drifts(plugin_path, tmp_path):
    names = run([str(VENV / "bin" / "python"), "-c", "from auv_plant_sim import models; print(*models.names())"],
                plugin_path).split()
    assert names == sorted([MODEL, "fossen-6dof", "linear"])
    runs = {}
    for model in ("linear", MODEL):
        out = tmp_path / model
        run([str(VENV / "bin" / "auv"), "simulate", str(scenario_file(tmp_path, VEHICLE_MODE,
                                                                      vehicle(tmp_path, model, model))),
             "--out", str(out)], plugin_path)
        runs[model] = series(out)
    linear, drift = runs["linear"], runs[MODEL]
    assert sorted(linear) == sorted(drift)
    for key in set(linear) - {"north"}:  # the hull flies as the linear model's: a constant current does not force it
        assert linear[key].tobytes() == drift[key].tobytes(), key
    np.testing.assert_allclose(drift["north"] - linear["north"], CURRENT * linear["t"], atol=1e-9)
    assert linear["t"][-1] > 19.9 and drift["north"][-1] - linear["north"][-1] > 9.9  # the whole run, no divergence


def test_a_suite_flies_the_vehicle_of_a_plugin_model(plugin_path, tmp_path):
    out = tmp_path / "suite"
    run([str(VENV / "bin" / "auv"), "simulate", "--suite", "paper", "--vehicle", str(vehicle(tmp_path, "v", MODEL)),
         "--controllers", "pid-table3", "--channels", "yaw", "--seeds", "1", "--duration", "20", "--jobs", "1",
         "--quiet", "--out", str(out)], plugin_path)
    rows = json.loads((out / "suite.json").read_text())
    assert rows and {r["controller"] for r in rows} == {"pid-table3"}


@pytest.mark.ros
@pytest.mark.lockstep
def test_the_plant_node_flies_a_plugin_model_in_the_lockstep_graph(plugin_path, tmp_path):
    scenario = scenario_file(tmp_path, VEHICLE_MODE, vehicle(tmp_path, "v", MODEL))
    graph, offline = tmp_path / "graph", tmp_path / "offline"
    log = run([str(VENV / "bin" / "auv"), "launch", str(scenario), "--mode", "lockstep", "--out", str(graph),
               "--domain-id", str(DOMAIN), "--params-file", str(params_file(tmp_path))], plugin_path,
              env=ros_env(DOMAIN), timeout=180)
    assert "plant_sim finished the scenario" in log
    linear = tmp_path / "linear"
    run([str(VENV / "bin" / "auv"), "simulate", str(scenario), "--out", str(offline)], plugin_path)
    run([str(VENV / "bin" / "auv"), "simulate", str(scenario_file(tmp_path, VEHICLE_MODE, vehicle(tmp_path, "l", None))),
         "--out", str(linear)], plugin_path)
    got, want = series(graph), series(offline)
    assert got["north"].tobytes() == want["north"].tobytes()  # the same model, the same cores, bit for bit
    np.testing.assert_allclose(got["north"] - series(linear)["north"], CURRENT * got["t"], atol=1e-9)
    for ch in VEHICLE_MODE["channel"]:
        assert got[f"{ch}.y_true"].tobytes() == want[f"{ch}.y_true"].tobytes(), ch
