"""Scenario validation: every error names the bad key and what is allowed."""

from pathlib import Path

import pytest

import auv_bringup
from auv_experiments.closed_loop import build
from auv_experiments.scenario import ScenarioError, load_scenario, scenario_from_dict

SCENARIOS = sorted((Path(auv_bringup.__file__).parent / "scenarios").glob("*.yaml"))
BASE = {"channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.2, "period": 60}, "controller": {"kind": "lqi"}}


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_example_scenarios_load_and_build(path):
    scn = load_scenario(path)
    build(scn)


@pytest.mark.parametrize("patch, needle", [
    ({"chanel": "yaw"}, "chanel"),
    ({"channel": "roll"}, "rudder, yaw, pitch, depth"),
    ({"controller": {"kind": "mpc"}}, "pid-table3"),
    ({"vehicle": {"set": "nautilus"}}, "remus100"),
    ({"vehicle": {"set": "paper", "overrides": {"scale": {"N_q": 2}}}}, "N_q"),
    ({"duration": -5}, "duration"),
    ({"sample_times": {"plant": 0.01, "control": 0.055}}, "whole multiple"),
    ({"disturbance": {"yaw_moment": 3}}, "yaw_moment_sigma"),
    ({"seed": -1}, "seed"),
    ({"initial": {"psii": 0.1}}, "psi"),
])
def test_errors_name_the_key(patch, needle):
    with pytest.raises(ScenarioError, match=needle):
        scenario_from_dict(BASE | patch)


def test_bad_reference_and_controller_settings_fail_at_build():
    scn = scenario_from_dict(BASE | {"reference": {"kind": "sine", "amplitude": 0.2, "period": -1}})
    with pytest.raises(ScenarioError, match="period"):
        build(scn)
    scn = scenario_from_dict(BASE | {"controller": {"kind": "lqi", "weights": {"q_out": 1}}})
    with pytest.raises(ScenarioError, match="q_out"):
        build(scn)


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("channel: [yaw\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(bad)
