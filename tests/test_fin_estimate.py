"""A driver without fin feedback (``fin_feedback: false``): the controller estimates the fin
angles from its own commands through the servo model, checked against the simulator's servo."""

from __future__ import annotations

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.suite import DISTURBANCE, scenario_for
from auv_graph.scenario import ScenarioError
from auv_plant_sim.servo import FinServos
from auv_rnf_controller.control_loop import make_loop
from auv_rnf_controller.fin_model import FinEstimate
from auv_vehicles.params import load_params


def test_the_estimate_steps_as_the_simulators_servo_through_its_rate_limit_and_saturation():
    fins = load_params("paper").fins
    est, servo = FinEstimate(fins, 0.01, 5), FinServos(fins)
    rng = np.random.default_rng(4)
    for cmd in rng.uniform(-0.8, 0.8, size=(300, 2)):  # beyond ±25°: saturated, and rate-limited
        est.advance((float(cmd[0]), float(cmd[1])))
        for _ in range(5):
            servo.step(cmd, 0.01)
        assert est.part()[:2] == (servo.angle[0], servo.angle[1])
    est.advance((float("nan"), 0.1))
    assert np.isfinite(est.part()[0])


@pytest.mark.parametrize("kind", ["pid-tuned", "rnf"])
def test_without_fin_noise_the_estimate_flies_the_run_of_the_measured_fins(kind):
    quiet = {k: v for k, v in DISTURBANCE.items() if k != "noise_fins"}
    scn = scenario_for("yaw", "random", {"kind": kind}, 3, duration=60.0)
    scn = type(scn)(**{**scn.__dict__, "disturbance": quiet})
    a, b = run(scn), run(scn, fin_feedback=False)
    np.testing.assert_array_equal(a.series["u"], b.series["u"])


def test_with_fin_noise_the_run_differs_but_stays_stable_and_waits_for_no_fin_topic():
    depth = scenario_for("depth", "sine", {"kind": "rnf"}, 3, duration=10.0)
    assert make_loop(depth, strict=True, timeout=1.0, fin_feedback=False).parts == ("attitude", "depth")
    assert "fins" in make_loop(depth, strict=True, timeout=1.0).parts
    scn = scenario_for("yaw", "sine", {"kind": "pid-tuned"}, 3, duration=120.0)
    b = run(scn, fin_feedback=False)
    assert b.metrics["stable"] and not np.array_equal(run(scn).series["u"], b.series["u"])


def test_the_rudder_channel_cannot_do_without_its_fin():
    scn = scenario_for("rudder", "sine", {"kind": "pid-tuned"}, 3, duration=10.0)
    with pytest.raises(ScenarioError, match="needs state/fins"):
        make_loop(scn, strict=True, timeout=1.0, fin_feedback=False)
    assert make_loop(scenario_for("yaw", "sine", {"kind": "lqi"}, 3, duration=10.0), strict=True, timeout=1.0,
                     fin_feedback=False).fin_estimate is None  # the LQI reads no fin
