"""Scenario validation: every error names the bad key and what is allowed."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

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
    ({"controller": {"kind": "h-infinity"}}, "pid-table3"),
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


def test_bad_reference_and_controller_settings_fail_at_load():
    with pytest.raises(ScenarioError, match="reference.period: must be a finite number > 0"):
        scenario_from_dict(BASE | {"reference": {"kind": "sine", "amplitude": 0.2, "period": -1}})
    with pytest.raises(ScenarioError, match="controller.weights.q_out: unknown key; known: q_output"):
        scenario_from_dict(BASE | {"controller": {"kind": "lqi", "weights": {"q_out": 1}}})


TUNED = {"kind": "pid-tuned"}


@pytest.mark.parametrize("patch, message", [
    ({"controller": TUNED | {"gains": {"yaww": {"kp": 1.0}}}},
     "controller.gains.yaww: unknown key; known: rudder, yaw, pitch, depth, depth_outer"),
    ({"controller": TUNED | {"gain": {"yaw": {"kp": 1.0}}}}, "controller.gain: unknown key; known: kind, gains"),
    ({"controller": TUNED | {"gains": {"yaw": {"kpp": 1.0}}}}, "controller.gains.yaw.kpp: unknown key; known: kp,"),
    ({"controller": TUNED | {"gains": {"yaw": {"kp": -1.0}}}}, "controller.gains.yaw.kp: must be a finite number >= 0"),
    ({"controller": {"kind": "pid-table3", "gains": {"kp": "high"}}}, "controller.gains.kp: must be a finite number"),
    ({"controller": {"kind": "rnf", "windw": 300}}, "controller.windw: unknown key; known: kind, weights, outer, channel"),
    ({"controller": {"kind": "rnf", "window": 3}}, "controller.window: must be an integer in [20, 100000], got 3"),
    ({"controller": {"kind": "rnf", "outer": {"k": 1}}}, "controller.outer.k: unknown key"),
    ({"controller": {"kind": "none", "gains": {}}}, "controller.gains: unknown key; known: kind"),
    ({"controller": {"kind": "h-infinity"}}, "controller.kind: must be one of none, pid-table3"),
    ({"controller": "lqi"}, "controller: must be a mapping with a 'kind'"),
    ({"disturbance": {"noise_yaw": [1, 2]}}, "disturbance.noise_yaw: must be a finite number >= 0 [rad], got [1, 2]"),
    ({"disturbance": {"yaw_moment_tau": 0}}, "disturbance.yaw_moment_tau: must be a finite number > 0 [s]"),
    ({"duration": 1e12}, "duration: must be a finite number in (0, 1e+06] [s], got 1000000000000.0"),
    ({"duration": 1e5, "sample_times": {"plant": 0.001, "control": 0.001}}, "at most 20000000"),
    ({"duration": "long"}, "duration: must be a finite number"),
    ({"seed": True}, "seed: must be an integer"),
    ({"preview_steps": 2.5}, "preview_steps: must be an integer in [0, 1000]"),
    ({"metrics": {"settle": 1}}, "metrics.settle: unknown key; known: settle_time"),
    ({"sample_times": {"contrl": 0.1}}, "sample_times.contrl: unknown key; known: plant, control"),
    ({"vehicle": {"set": "paper", "overrides": {"scale": {"N_r": "x"}}}}, "vehicle.overrides.scale.N_r: must be"),
    ({"vehicle": {"set": "paper", "overrides": {"fins": {"max_angle": 0}}}}, "vehicle.overrides.fins.max_angle"),
    ({"vehicle": {"sett": "paper"}}, "vehicle.sett: unknown key; known: set, overrides, design_overrides"),
    ({"initial": {"psi": None}}, "initial.psi: must be a finite number"),
    ({"reference": {"kind": "sine", "amplitude": 0.2, "period": 60, "amp": 1}}, "reference.amp: unknown key"),
])
def test_every_bad_key_is_one_error_naming_its_full_path(patch, message):
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(BASE | patch)
    assert message in str(err.value) and "\n" not in str(err.value)


def _auv(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(Path(sys.executable).parent / "auv"), *args], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize("patch, message", [
    ({"controller": {"kind": "pid-tuned", "gains": {"yaww": {"kp": 1.0}}}}, "controller.gains.yaww: unknown key"),
    ({"disturbance": {"noise_yaw": [1, 2]}}, "disturbance.noise_yaw: must be a finite number >= 0"),
    ({"duration": 1e12}, "duration: must be a finite number in (0, 1e+06]"),
])
@pytest.mark.parametrize("command", ["simulate", "launch"])
def test_cli_entry_points_give_one_line_and_exit_2(tmp_path, command, patch, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(BASE | patch))
    extra = ["--out", str(tmp_path / "out")] if command == "simulate" else ["--mode", "lockstep"]
    p = _auv(command, str(path), *extra)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in p.stderr, p.stderr


@pytest.mark.parametrize("flags", [["--perturb", "N_r=0.7"], ["--seeds", "1,2"], ["--controllers", "lqi"]])
def test_suite_flags_with_a_scenario_file_are_refused(tmp_path, flags):
    path = tmp_path / "ok.yaml"
    path.write_text(yaml.safe_dump(BASE | {"duration": 2.0}))
    p = _auv("simulate", str(path), "--out", str(tmp_path / "o"), *flags)
    assert p.returncode == 2 and flags[0] in p.stderr and "suite" in p.stderr, p.stderr


def test_duration_with_a_scenario_file_is_applied(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(yaml.safe_dump(BASE | {"duration": 600.0}))
    p = _auv("simulate", str(path), "--out", str(tmp_path / "o"), "--duration", "3")
    assert p.returncode == 0, p.stderr
    steps = yaml.safe_load((tmp_path / "o" / "scenario.yaml").read_text())["duration"]
    assert steps == 3.0


def test_adaptivity_suite_refuses_perturb(tmp_path):
    p = _auv("simulate", "--suite", "adaptivity", "--perturb", "N_r=0.7", "--out", str(tmp_path / "o"))
    assert p.returncode == 2 and "--perturb" in p.stderr and "adaptivity" in p.stderr, p.stderr


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("channel: [yaw\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(bad)
