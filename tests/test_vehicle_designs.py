"""A vehicle is a folder: its designs fly it, nothing falls back to another vehicle's, design
commands write into its own folder, and the suite's disturbances scale to its fins."""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_experiments import suite, training, tuning
from auv_experiments.closed_loop import run
from auv_experiments.scenario import ScenarioError
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_vehicles.folder import VEHICLES_DIR, vehicle_folder
from auv_vehicles.params import load_params


def _copy(tmp_path: Path, name: str, new: str) -> Path:
    dest = tmp_path / new
    shutil.copytree(VEHICLES_DIR / name, dest)
    params = dest / "params.yaml"
    params.write_text(params.read_text().replace(f"name: {name}\n", f"name: {new}\n", 1))
    return dest


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_vehicle_folder_anywhere_flies_like_the_shipped_one(tmp_path):
    copy = _copy(tmp_path, "paper", "mine")
    ours = run(suite.scenario_for("yaw", "sine", {"kind": "pid-tuned"}, 1, duration=20.0, vehicle=str(copy)))
    shipped = run(suite.scenario_for("yaw", "sine", {"kind": "pid-tuned"}, 1, duration=20.0))
    np.testing.assert_array_equal(ours.series["y"], shipped.series["y"])
    assert vehicle_folder(str(copy)) == copy and load_params(str(copy / "params.yaml")).folder == copy


def test_the_scenarios_own_vehicle_designs_are_read(tmp_path):
    copy = _copy(tmp_path, "paper", "mine")
    path = copy / "designs" / "tuned_gains.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["gains"]["plain"]["yaw"]["kp"] = 3.0
    path.write_text(yaml.safe_dump(doc))
    pid = {"kind": "pid-tuned"}
    ctrl = make_scenario_controller(suite.scenario_for("yaw", "sine", pid, 1, duration=5.0, vehicle=str(copy)))
    assert ctrl.gains.kp == 3.0
    assert make_scenario_controller(suite.scenario_for("yaw", "sine", pid, 1, duration=5.0)).gains.kp != 3.0


@pytest.mark.parametrize("kind, needle", [
    ("pid-tuned", "auv tune --vehicle paper-literal --variants plain --channels yaw"),
    ("pid-tuned-ff", "auv tune --vehicle paper-literal --variants ff --channels yaw"),
    ("lqi", "auv tune --vehicle paper-literal --variants lqi --channels yaw"),
    ("rnf", "auv tune --vehicle paper-literal --variants rnf-pd --channels yaw"),
])
def test_a_missing_design_stops_with_the_command_that_makes_it(kind, needle):
    """paper-literal ships no designs: nothing falls back to the paper set's."""
    with pytest.raises(ScenarioError) as err:
        make_scenario_controller(suite.scenario_for("yaw", "sine", {"kind": kind}, 1, duration=5.0, vehicle="paper-literal"))
    assert needle in str(err.value)


def test_a_missing_network_names_auv_train(tmp_path):
    copy = _copy(tmp_path, "remus100", "mine")
    (copy / "designs" / "rnf_yaw.npz").unlink()
    with pytest.raises(ScenarioError, match=f"auv train --vehicle {copy} --channels yaw"):
        make_scenario_controller(suite.scenario_for("yaw", "sine", {"kind": "rnf"}, 1, duration=5.0, vehicle=str(copy)))


def test_suite_moments_scale_to_what_the_vehicle_can_carry():
    """Yaw: σ_N = 10 N·m × (|N_δ| δmax)_remus / (|N_δ| δmax)_paper = 10 × (13.84 × 20°) / (76 × 25°).
    Pitch: the full stern planes plus W (z_G − z_B) × 30° of restoring moment, the numbers of
    the two params.yaml files written out by hand."""
    dist = suite.disturbance_for("remus100")
    assert dist["yaw_moment_sigma"] == pytest.approx(10.0 * 13.84 * 20.0 / (76.0 * 25.0), rel=1e-12)
    rad = math.pi / 180.0
    remus = 13.84 * 20.0 * rad + 299.0 * 0.0196 * 30.0 * rad
    paper = 76.0 * 25.0 * rad + 2452.5 * 0.03 * 30.0 * rad
    assert dist["pitch_moment_sigma"] == pytest.approx(10.0 * remus / paper, rel=1e-12)
    assert dist["pitch_moment_sigma"] == pytest.approx(1.102, abs=5e-4)
    assert {k: v for k, v in dist.items() if "moment_sigma" not in k} == \
        {k: v for k, v in suite.DISTURBANCE.items() if "moment_sigma" not in k}
    assert suite.disturbance_for("paper") == suite.DISTURBANCE
    assert suite.scenario_for("yaw", "sine", {"kind": "none"}, 1, vehicle="remus100").name.startswith("remus100-")


def test_design_commands_write_into_the_vehicles_own_folder(tmp_path):
    copy = _copy(tmp_path, "remus100", "mine")
    path = copy / "designs" / "tuned_gains.yaml"
    old = yaml.safe_load(path.read_text())
    old["gains"]["plain"] = {"yaw": {"kp": 1.0, "ki": 0.1, "kd": 1.0}}
    path.write_text(yaml.safe_dump(old))
    before = {p: _digest(p) for p in VEHICLES_DIR.glob("*/designs/*")}
    doc = tuning.tune_all(channels=("yaw", "depth"), variants=("rnf-pd",), vehicle=str(copy), log=lambda *_: None)
    assert tuning.gains_path(str(copy)) == path
    tuning.write_gains(doc, path)
    written = yaml.safe_load(path.read_text())
    assert set(written["gains"]["rnf"]) >= {"yaw", "pitch"}
    assert written["provenance"]["vehicle"] == str(copy)
    assert written["gains"]["plain"] == old["gains"]["plain"], "loops tuned before are kept"
    assert {p: _digest(p) for p in VEHICLES_DIR.glob("*/designs/*")} == before


def test_tune_refuses_the_outer_rnf_loop_before_training():
    with pytest.raises(ValueError, match="after `auv train`"):
        tuning.tune_all(channels=("depth",), variants=("rnf-pd", "rnf"), vehicle="remus100")


def test_train_refuses_a_diverged_excitation_and_saves_nothing(tmp_path):
    copy = _copy(tmp_path, "remus100", "mine")
    path = copy / "designs" / "tuned_gains.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["gains"]["rnf"]["yaw"] = {"kp": 0.01, "kd": 0.0}  # far too weak for remus100's unstable yaw
    path.write_text(yaml.safe_dump(doc))
    network = copy / "designs" / "rnf_yaw.npz"
    network.unlink()
    network.with_suffix(".yaml").unlink()
    with pytest.raises(training.TrainingError, match="diverged after .* samples.*--variants rnf-pd"):
        training.train_defaults(("yaw",), vehicle=str(copy), log=lambda *_: None)
    assert not network.exists() and not network.with_suffix(".yaml").exists()


def test_train_refuses_a_mostly_saturated_excitation():
    scn = suite.scenario_for("yaw", "random", {"kind": "rnf"}, 101, duration=5.0, vehicle="remus100")
    with pytest.raises(training.TrainingError, match="saturated the fins 80%"):
        training.check_excitation({"stable": True, "saturation_fraction": 0.8}, scn, 100)
    training.check_excitation({"stable": True, "saturation_fraction": 0.5}, scn, 100)


def test_shipped_networks_carry_their_provenance():
    for folder in ("paper", "remus100"):
        for net in (VEHICLES_DIR / folder / "designs").glob("rnf_*.npz"):
            doc = yaml.safe_load(net.with_suffix(".yaml").read_text())
            assert doc["made_by"] == "auv train" and doc["seed"] in suite.TUNING_SEEDS
            assert doc["excitation"]["stable"] is True
            assert doc["excitation"]["saturation_fraction"] <= training.MAX_EXCITATION_SATURATION


def test_suite_cli_leaves_out_or_refuses_kinds_without_designs(tmp_path, capsys):
    from auv_bringup.cli import main

    rc = main(["simulate", "--suite", "paper", "--vehicle", "paper-literal", "--controllers", "pid-tuned",
               "--out", str(tmp_path), "--quiet"])
    assert rc == 2 and "auv tune --vehicle paper-literal --variants plain" in capsys.readouterr().err
    rc = main(["simulate", "--suite", "paper", "--vehicle", "paper-literal", "--seeds", "1", "--duration", "2",
               "--out", str(tmp_path), "--quiet", "--jobs", "1"])
    err = capsys.readouterr().err
    assert rc == 0 and "left out pid-tuned" in err and "left out rnf" in err
    rows = json.loads((tmp_path / "suite.json").read_text())
    assert {r["controller"] for r in rows} == {"none", "pid-table3", "mpc", "oracle"}  # no design of their own
    assert all(math.isfinite(r["rmse"]) or not r["stable"] for r in rows)


def test_a_loop_shaped_rnf_pd_does_not_decay_and_the_papers_does():
    """The loop-shaped PD holds an unstable hull alone, so remus100's carries r_decay 0; the paper
    set keeps the paper's e^{−Rt}, R = 1e−4 1/s (its designs leave the default)."""
    from auv_experiments.loop_shaping import design_loop
    from auv_rnf_controller.designs import design
    from auv_rnf_controller.rnf import RnfConfig

    remus = load_params("remus100")
    assert design_loop(remus, "yaw", 0.05, 0.00035, integral=False).rnf_pd()["r_decay"] == 0.0
    for loop in ("yaw", "pitch"):
        assert design(remus, "rnf", loop, "")["r_decay"] == 0.0
        assert "r_decay" not in design(load_params("paper"), "rnf", loop, "")
    assert RnfConfig().r_decay == 1e-4
