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
from auv_rnf_controller.fin_model import FinEstimate, servo_constants, servo_path
from auv_vehicles.params import FinLimits, load_params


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


def test_the_servo_constants_by_hand():
    amax, dmax, alpha = servo_constants(FinLimits(max_angle=0.5, max_rate=2.0, time_constant=0.1), 0.01)
    assert (amax, dmax) == (0.5, 0.02)
    assert alpha == pytest.approx(0.09516258196404048, rel=1e-15)  # 1 − e^(−0.1)


@pytest.mark.parametrize(("delta", "cmd", "dmax", "path"), [
    (0.0, 0.4, 0.1, [0.1, 0.2, 0.3]),  # rate-limited: 0.1 a step, though the lag asks for 0.2, 0.15
    (0.0, 0.4, 1.0, [0.2, 0.3, 0.35]),  # the lag alone: half the way each step
    (0.0, 0.9, 1.0, [0.25, 0.375, 0.4375]),  # the command clipped to 0.5 first
    (0.0, -0.9, 1.0, [-0.25, -0.375, -0.4375]),
    (0.0, -0.4, 0.1, [-0.1, -0.2, -0.3]),
    (0.6, 0.6, 1.0, [0.5, 0.5, 0.5]),  # from beyond the limit: 0.55, clipped again
    (-0.6, -0.6, 1.0, [-0.5, -0.5, -0.5]),
])
def test_a_servo_path_by_hand(delta, cmd, dmax, path):
    np.testing.assert_allclose(servo_path(delta, cmd, 3, 0.5, dmax, 0.5), path, rtol=0, atol=1e-15)


def test_the_estimate_by_hand_and_as_the_fins_part():
    limits = FinLimits(max_angle=0.5, max_rate=10.0, time_constant=0.1)
    est = FinEstimate(limits, 0.1 * np.log(2.0), 3)  # a lag factor of one half, 3 plant steps a command
    assert est.part() == (0.0, 0.0, 0.0)
    est.advance((0.4, -0.9))
    np.testing.assert_allclose(est.part(), (0.35, -0.4375, 0.0), rtol=0, atol=1e-12)
    assert est.part()[2] == 0.0
    est.advance((0.4, float("inf")))  # a non-finite command leaves its fin where it is
    np.testing.assert_allclose(est.part(), (0.39375, -0.4375, 0.0), rtol=0, atol=1e-12)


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
    true_lqi = scenario_for("yaw", "sine", {"kind": "lqi", "state": "true"}, 3, duration=10.0)
    assert make_loop(true_lqi, strict=True, timeout=1.0, fin_feedback=False).fin_estimate is None  # reads no fin
    lqi = scenario_for("yaw", "sine", {"kind": "lqi"}, 3, duration=10.0)  # its filter reads the fin: estimated
    assert make_loop(lqi, strict=True, timeout=1.0, fin_feedback=False).fin_estimate is not None
