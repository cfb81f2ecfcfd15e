"""The 6-DOF evaluation of the designs made on an identified folder (:mod:`auv_experiments.sixdof_evaluation`,
docs/results.md, "Learning the vehicle you fly"): a kind's settings reach every run of it, and on the
REMUS 100 identified from its 6-DOF runs the dive-plane settings measured there hold the pitch–heave mode
on the 6-DOF plant where the kinds' defaults lose it (issue 29); the ``mpc``'s defaults since (the gyro, and
0.7 of the fin moment on the now open-loop unstable dive plane) hold it as well.

The identified folder is rebuilt here as ``auv vehicle new --from remus100`` made it with the values the
identification wrote (docs/results.md): nothing of the 6-DOF plant's own sheet reaches a controller.
"""

from __future__ import annotations

import math

import pytest
import yaml

from auv_experiments.sixdof_evaluation import (
    FACTORS,
    PERTURBATIONS,
    _controller,
    evaluate_kinds,
    read_settings,
    sine,
    sixdof_folder,
)
from auv_experiments.suite import disturbance_for
from auv_vehicles.folder import DESIGNS_DIR, PARAMS_FILE, VEHICLES_DIR
from auv_vehicles.yaml_files import read_yaml

IDENTIFIED = {"z_G": 0.0204791, "N_v": -31.4597, "N_r": -1.3893, "Y_delta": 21.1466, "N_delta": -14.2433,
              "M_q": -3.58971, "M_delta": -14.3252}
"""The steering and dive-heave fit of remus100-6dof's runs (the identified folder of docs/results.md)."""
M_W = 36.8494
"""[N·s] Its Munk moment: the dive plane's pitch–heave mode unstable (+0.41 ± 0.24j 1/s on the design model)."""
SEED = 4
"""An evaluation seed on which both kinds' defaults lose the pitch at the start of the sine."""
LQI_HAND_START = {"yaw": {"weights": {"q_output": 100.0}}, "depth": {"weights": {"q_output": 10.0}}}
"""The LQI's hand start (``TUNING_START``) on both channels: the folder has no LQI design."""
LQI_SOFT = {"yaw": {"weights": {"q_output": 100.0}}, "depth": {"weights": {"q_output": 1.0, "q_integral": 0.1}}}
"""The same with the depth start's q_output and q_integral / 10 (docs/results.md's table)."""
MPC_BEFORE = {"yaw": {"rates": False}, "depth": {"rates": False, "fin_margin": 1.0}}
"""The ``mpc``'s defaults before they read the gyro and the design model's stability: no gyro, 0.7 of the
rudder moment on yaw, the design's stern-plane moment on depth."""
MPC_MARGIN = {"yaw": {"rates": False, "fin_margin": 0.5}, "depth": {"rates": False, "fin_margin": 0.5}}
"""The same planning with half the design model's fin moment on both planes (no gyro)."""


@pytest.fixture(scope="module")
def sixdof(tmp_path_factory):
    root = tmp_path_factory.mktemp("sixdof-eval")
    doc = read_yaml(VEHICLES_DIR / "remus100" / PARAMS_FILE)
    doc["name"] = "identified"
    for key, value in IDENTIFIED.items():
        doc["parameters"][key] = {**doc["parameters"][key], "value": value, "source": "identified (test)"}
    doc["parameters"]["M_w"] = {"value": M_W, "unit": "N*s", "source": "identified (test)"}
    doc["fins"]["time_constant"] = {**doc["fins"]["time_constant"], "value": 0.1002}
    ident = root / "identified"
    (ident / DESIGNS_DIR).mkdir(parents=True)
    (ident / PARAMS_FILE).write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    return sixdof_folder(ident, VEHICLES_DIR / "remus100-6dof", root / "identified-6dof"), disturbance_for(str(ident))


def test_a_kinds_settings_reach_its_channels_and_a_channel_not_flown_is_refused():
    got = _controller("mpc", ("yaw", "depth"), {"depth": {"fin_margin": 0.7}})
    assert got == {"yaw": {"kind": "mpc"}, "depth": {"kind": "mpc", "fin_margin": 0.7}}
    assert _controller("lqi", ("yaw", "depth"), None) == {"yaw": {"kind": "lqi"}, "depth": {"kind": "lqi"}}
    with pytest.raises(ValueError, match="no channel \\['pitch'\\]"):
        _controller("mpc", ("yaw", "depth"), {"pitch": {"fin_margin": 0.7}})


def test_settings_are_read_as_json_or_from_a_yaml_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("mpc:\n  depth: {fin_margin: 0.7}\n")
    assert read_settings(str(path)) == read_settings('{"mpc": {"depth": {"fin_margin": 0.7}}}') \
        == {"mpc": {"depth": {"fin_margin": 0.7}}}
    assert read_settings("") == {}
    with pytest.raises(ValueError, match="--settings"):
        read_settings('{"mpc": 0.7}')


def test_settings_for_a_kind_not_flown_are_refused_before_any_run(tmp_path):
    with pytest.raises(ValueError, match="settings for \\['mcp'\\]: not among the kinds flown"):
        evaluate_kinds(tmp_path / "none", tmp_path / "none", ["mpc"], {"mcp": {"depth": {"fin_margin": 0.5}}})


@pytest.mark.slow
@pytest.mark.parametrize("kind, default, measured", [
    ("lqi", LQI_HAND_START, LQI_SOFT),
    ("mpc", MPC_BEFORE, MPC_MARGIN),
    ("mpc", MPC_BEFORE, {}),
], ids=["lqi-depth-weights", "mpc-fin-margin", "mpc-defaults"])
def test_on_the_6dof_plant_the_dive_setting_holds_the_pitch_the_default_loses(sixdof, kind, default, measured):
    """The heading and depth sine of the evaluation, seed 4: with the default the stern planes saturate
    at the start and the pitch–heave mode runs away; with the setting it stays stable and the heading
    within 2° RMS (0.6–1.0° on the table's five seeds)."""
    folder, dist = sixdof
    lost = sine(folder, kind, SEED, dist, default)
    held = sine(folder, kind, SEED, dist, measured)
    assert not lost["stable"]
    assert held["stable"] and not held["diverged"]
    assert math.degrees(held["channels"]["yaw"]["rmse"]) < 2.0


def test_a_perturbed_plant_scales_the_named_nonlinear_coefficients_and_nothing_else(sixdof, tmp_path):
    folder, _ = sixdof
    identified = folder.parent / "identified"
    plant = VEHICLES_DIR / "remus100-6dof"
    base = read_yaml(sixdof_folder(identified, plant, tmp_path / "base") / PARAMS_FILE)
    scaled = read_yaml(sixdof_folder(identified, plant, tmp_path / "scaled", {"N_uudr": 0.7, "Y_uudr": 0.7})
                       / PARAMS_FILE)
    changed = {k for k, v in scaled["nonlinear"].items() if v != base["nonlinear"][k]}
    assert changed == {"N_uudr", "Y_uudr"}
    assert scaled["nonlinear"]["N_uudr"]["value"] == 0.7 * base["nonlinear"]["N_uudr"]["value"]
    assert scaled["parameters"] == base["parameters"]
    with pytest.raises(ValueError, match="not coefficients of the plant's nonlinear section"):
        sixdof_folder(identified, plant, tmp_path / "bad", {"N_delta": 0.7})


def test_every_perturbation_names_coefficients_of_the_6dof_plant():
    nonlinear = read_yaml(VEHICLES_DIR / "remus100-6dof" / PARAMS_FILE)["nonlinear"]
    assert all(set(names) <= set(nonlinear) for names in PERTURBATIONS.values())
    assert FACTORS == (0.7, 1.3)
