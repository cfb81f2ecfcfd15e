"""The tuning procedure's pieces that need no tuning run: variants and where their gains go."""

from __future__ import annotations

from auv_experiments import tuning
from auv_experiments.suite import scenario_for
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.tuned_gains import load_tuned_gains


def test_each_variant_scores_its_own_controller():
    g = {"kp": 0.3, "ki": 0.1, "kd": 0.1, "kff_rate": 0.4, "preview_steps": 6}
    assert tuning._controller({"depth_outer": g}, "rnf") == {"kind": "rnf", "outer": g}
    assert tuning._controller({"yaw": g}, "ff") == {"kind": "pid-tuned-ff", "gains": {"yaw": g}}
    assert tuning._controller({"yaw": g}, "plain")["kind"] == "pid-tuned"


def test_the_rnf_cascade_uses_the_outer_gains_tuned_around_it():
    gains = load_tuned_gains()["gains"]
    want = gains["rnf"]["depth_outer"] if "depth_outer" in gains.get("rnf", {}) else gains["ff"]["depth_outer"]
    ctrl = make_scenario_controller(scenario_for("depth", "sine", {"kind": "rnf"}, 1, duration=5.0))
    got = ctrl.outer.gains
    assert (got.kp, got.ki, got.kd) == (want["kp"], want["ki"], want["kd"])
    over = {"kp": 0.5, "ki": 0.2, "kd": 0.1}
    ctrl = make_scenario_controller(scenario_for("depth", "sine", {"kind": "rnf", "outer": over}, 1, duration=5.0))
    assert (ctrl.outer.gains.kp, ctrl.outer.gains.ki, ctrl.outer.gains.kd) == (0.5, 0.2, 0.1)
