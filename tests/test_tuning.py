"""The tuning procedure's pieces that need no tuning run: variants and where their gains go."""

from __future__ import annotations

import pytest

from auv_experiments import tuning
from auv_experiments.suite import scenario_for
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.designs import load_tuned_gains
from auv_vehicles.params import load_params

PAPER = load_params("paper")


def test_each_variant_scores_its_own_controller():
    g = {"kp": 0.3, "ki": 0.1, "kd": 0.1, "kff_rate": 0.4, "preview_steps": 6}
    assert tuning._controller({"depth_outer": g}, "rnf") == {"kind": "rnf", "outer": g}
    assert tuning._controller({"yaw": g}, "ff") == {"kind": "pid-tuned-ff", "gains": {"yaw": g}}
    assert tuning._controller({"yaw": g}, "plain")["kind"] == "pid-tuned"


def test_the_rnf_cascade_uses_the_outer_gains_tuned_around_it():
    want = load_tuned_gains(PAPER)["gains"]["rnf"]["depth_outer"]
    ctrl = make_scenario_controller(scenario_for("depth", "sine", {"kind": "rnf"}, 1, duration=5.0))
    got = ctrl.outer.gains
    assert (got.kp, got.ki, got.kd) == (want["kp"], want["ki"], want["kd"])
    over = {"kp": 0.5, "ki": 0.2, "kd": 0.1}
    ctrl = make_scenario_controller(scenario_for("depth", "sine", {"kind": "rnf", "outer": over}, 1, duration=5.0))
    assert (ctrl.outer.gains.kp, ctrl.outer.gains.ki, ctrl.outer.gains.kd) == (0.5, 0.2, 0.1)


def test_the_objective_scores_every_tuning_plant_and_no_study_plant():
    from auv_experiments.study import FACTORS, PERTURBATIONS
    from auv_experiments.suite import EVAL_SEEDS, TUNING_SEEDS

    for channel, plants in tuning.TUNING_PLANTS.items():
        scns = tuning.tuning_scenarios(channel, {"kind": "pid-tuned"}, duration=5.0)
        assert len(scns) == len(plants) * 2 * len(TUNING_SEEDS)
        assert {s.seed for s in scns} == set(TUNING_SEEDS) and not set(EVAL_SEEDS) & {s.seed for s in scns}
        study = [{c: f} for c in PERTURBATIONS.get(channel, ()) for f in FACTORS]
        assert not any(p in study for p in plants)
    assert len(tuning.TUNING_PLANTS["yaw"]) == 3 and {} in tuning.TUNING_PLANTS["yaw"]


def test_the_objective_penalises_instability_and_fin_chatter():
    amp = tuning._amplitude("yaw")
    ok = {"stable": True, "rmse": 0.01, "fin_rate_rms": 0.0}
    chatter = {"stable": True, "rmse": 0.01, "fin_rate_rms": 1.5 * tuning.FIN_RATE_SOFT_MAX}
    lost = {"stable": False, "rmse": 0.01, "fin_rate_rms": 0.0}
    assert tuning.objective("yaw", [ok]) == 0.01
    assert tuning.objective("yaw", [chatter]) == 0.015
    assert tuning.objective("yaw", [ok, lost]) == (0.01 + 10 * amp) / 2


def test_lqi_weights_come_from_the_vehicles_tuned_file():
    from auv_rnf_controller.lqi_kind import lqi_weights

    doc = load_tuned_gains(PAPER)["gains"]["lqi"]
    for ch in ("rudder", "yaw", "pitch", "depth"):
        w = lqi_weights(ch, PAPER)
        assert all(getattr(w, k) == v for k, v in doc[ch].items())
    assert tuning._controller({"yaw": {"q_output": 5.0}}, "lqi", "yaw") == {"kind": "lqi",
                                                                           "weights": {"q_output": 5.0}}


def test_the_tuning_runs_carry_the_suite_moments_times_the_margin():
    """10 N·m × 1.15 on the paper set; remus100's 1.457 and 1.102 N·m × 1.15; the rest as the suite's."""
    from auv_experiments.suite import disturbance_for

    for vehicle, (yaw, pitch) in {"paper": (11.5, 11.5), "remus100": (1.6754, 1.2673)}.items():
        scn = tuning.tuning_scenarios("depth", {"kind": "pid-tuned"}, duration=5.0, vehicle=vehicle)[0]
        got, suite = scn.disturbance, disturbance_for(vehicle)
        assert got["yaw_moment_sigma"] == pytest.approx(yaw, abs=5e-4)
        assert got["pitch_moment_sigma"] == pytest.approx(pitch, abs=5e-4)
        assert {k: v for k, v in got.items() if "moment_sigma" not in k} == \
            {k: v for k, v in suite.items() if "moment_sigma" not in k}


def test_validation_seeds_are_none_the_search_or_any_evaluation_flies():
    from auv_experiments.sixdof_evaluation import UNSEEN_SEEDS
    from auv_experiments.suite import EVAL_SEEDS, TUNING_SEEDS

    seeds = set(tuning.VALIDATION_SEEDS)
    assert len(seeds) == 10 and not seeds & (set(TUNING_SEEDS) | set(EVAL_SEEDS) | set(UNSEEN_SEEDS))


@pytest.mark.parametrize("tries", [2, 3])
def test_a_design_that_loses_validation_runs_is_softened_until_it_loses_none(monkeypatch, tries):
    """The paper set's open-loop unstable yaw under an LQI 30 × its hand start: the rudder saturates and
    the heading runs away on most validation runs (30 s runs, 2 seeds); each softening divides the
    kind's ``soften`` weights by √10 and leaves the rate weight. With a budget of exactly the two
    softenings it needs, and with one more that it must not use (it stops at the first that loses none)."""
    monkeypatch.setattr(tuning, "VALIDATION_SEEDS", (104, 105))
    monkeypatch.setattr(tuning, "VALIDATION_TRIES", tries)
    lines = []
    start = {"q_output": 3000.0, "q_rate": 1.0, "q_integral": 300.0}
    kept, check = tuning.validated("yaw", "yaw", "lqi", {}, start, 1, lines.append, "paper", duration=30.0)
    assert kept == pytest.approx({"q_output": 300.0, "q_rate": 1.0, "q_integral": 30.0})
    assert check == {"seeds": [104, 105], "runs": 12, "lost": 0, "softened": 2, "lost_before": check["lost_before"]}
    lost = [int(line.rsplit(": ", 1)[1].split(" of ")[0]) for line in lines]
    assert len(lost) == 3 and lost[0] == check["lost_before"] > lost[1] > lost[2] == 0
