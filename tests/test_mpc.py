"""The deployable MPC (kind ``mpc``): the oracle's MPC on the Kalman filter's state and disturbance.

* Given the oracle's state and disturbance through its filter, it commands what the oracle commands
  (only where the state comes from differs), and never reads the true state.
* Beyond a preview shorter than its horizon it continues the reference at its last slope.
* Flown on the offline plant in the suite's noise and disturbances, in the loop of a kind that reads
  the fins and gets the default preview: stable, within 2 × the LQI on its estimate.
* Its kind reads the fins, not the true state, and asks for no preview of its own (the RNF's).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.suite import scenario_for
from auv_graph.schema import ConfigError
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.estimator import KalmanFilter, filter_model
from auv_rnf_controller.mpc import EstimatedMpc
from auv_rnf_controller.mpc_kind import KIND
from auv_rnf_controller.oracle import Oracle, OracleSettings
from auv_vehicles.params import load_params

DT = 0.05
ROOT = Path(__file__).resolve().parents[1]


def _mpc(channel: str, p) -> EstimatedMpc:
    return EstimatedMpc(channel, p, DT, KalmanFilter(filter_model(p, channel, DT)))


@pytest.mark.parametrize("channel, plane, z, w", [
    ("yaw", "steer", (0.01, 0.002, 0.05, 0.01), {"N_ext": 4.0}),
    ("depth", "dive", (0.003, -0.02, 1.0, -0.01), {"M_ext": -3.0, "w_c": 0.02}),
    ("pitch", "dive", (0.003, 0.04, 0.0, 0.02), {"M_ext": 2.0}),
])
def test_on_the_oracles_state_and_disturbance_it_commands_what_the_oracle_commands(channel, plane, z, w):
    p = load_params("paper")
    mpc, oracle = _mpc(channel, p), Oracle(channel, p, DT)
    x = np.zeros(len(mpc.estimator.model.states))
    n = mpc.n
    x[:n] = z[:n] if channel != "pitch" else (z[0], z[1], z[3])
    for d, value in w.items():
        x[mpc.estimator.model.states.index(d)] = value
    mpc.estimator.x = x
    mpc.estimator.step = lambda u, meas: x  # the filter's answer, as if it had estimated them
    oracle.w_hat = np.array([w.get(name, 0.0) for name in {"yaw": ("Y_ext", "N_ext"), "pitch": ("M_ext",),
                                                              "depth": ("M_ext", "w_c")}[channel]])
    oracle._update_disturbance = lambda z: None
    fins = (x[n - 1], 0.0) if channel == "yaw" else (0.0, x[n - 1])
    plant = np.array(z[:3], float) if channel != "pitch" else np.array((z[0], z[1], 0.0))
    ts = {"steer": plant if plane == "steer" else np.zeros(3), "dive": plant if plane == "dive" else np.zeros(3),
          "fins": np.array(fins)}
    ref = (0.1 + 0.001 * np.arange(1, 61)).tolist()
    u_oracle = oracle.step(Observation(0, 0.0, 0.1, Measurements(), tuple(ref), ts)).u
    u_mpc = mpc.step(Observation(0, 0.0, 0.1, Measurements(), tuple(ref))).u
    assert u_mpc == pytest.approx(u_oracle, rel=1e-9, abs=1e-12)
    assert abs(u_mpc) > 1e-4


def test_beyond_a_short_preview_the_reference_goes_on_at_its_last_slope():
    """A ramp at 0.01 per step, 10 samples: the 60-step plan sees the whole ramp (the oracle holds r_10);
    a heading near −π seen from +π is unwrapped first, then continued."""
    p = load_params("paper")
    mpc, oracle = _mpc("depth", p), Oracle("depth", p, DT)
    obs = Observation(0, 0.0, 1.0, Measurements(), tuple(1.0 + 0.01 * k for k in range(1, 11)))
    np.testing.assert_allclose(mpc.references(obs, 1.0), 1.0 + 0.01 * np.arange(1, 61), rtol=1e-12)
    assert oracle.references(obs, 1.0)[-1] == pytest.approx(1.1)
    yaw = _mpc("yaw", p)
    heading = Observation(0, 0.0, -math.pi + 0.01, Measurements(), tuple(-math.pi + 0.01 + 0.001 * k for k in range(1, 11)))
    r = yaw.references(heading, math.pi - 0.01)
    np.testing.assert_allclose(np.diff(r), 0.001, rtol=1e-9)
    assert r[0] == pytest.approx(math.pi + 0.011, rel=1e-12)
    one = mpc.references(Observation(0, 0.0, 1.0, Measurements(), (1.02,)), 1.0)
    np.testing.assert_allclose(one, 1.0 + 0.02 * np.arange(1, 61), rtol=1e-12)


def test_its_settings_and_plant_step_are_the_oracles_it_is_built_with():
    """Given a horizon, weights and a plant step of its own, it plans with the oracle's matrices for
    them (the oracle built with the same), not with the defaults."""
    p = load_params("paper")
    settings = OracleSettings(horizon=24, moves=8, r_move=0.05)
    mpc = EstimatedMpc("depth", p, DT, KalmanFilter(filter_model(p, "depth", DT)), settings, plant_dt=0.025)
    oracle = Oracle("depth", p, DT, settings, plant_dt=0.025)
    assert mpc.substeps == oracle.substeps == 2
    np.testing.assert_array_equal(mpc.Phi, oracle.Phi)
    np.testing.assert_array_equal(mpc.K, oracle.K)


@pytest.mark.parametrize("length", [0, 2, 59])
def test_a_preview_of_none_two_or_all_but_one_samples_goes_on_at_its_last_slope(length):
    """No preview: the reference held over the 60 steps; two samples of a ramp at 0.01 per step, or 59:
    the same ramp over the whole plan (the slope of the last two samples)."""
    p = load_params("paper")
    mpc = _mpc("depth", p)
    obs = Observation(0, 0.0, 1.0, Measurements(), tuple(1.0 + 0.01 * k for k in range(1, length + 1)))
    want = np.full(60, 1.0) if length == 0 else 1.0 + 0.01 * np.arange(1, 61)
    np.testing.assert_allclose(mpc.references(obs, 1.0), want, rtol=1e-12)


@pytest.mark.parametrize("channel", ["yaw", "depth"])
def test_it_flies_the_suites_noise_on_its_filter_alone(channel):
    scn = scenario_for(channel, "sine", {"kind": "lqi"}, 1, duration=120.0)  # the loop: fins, preview 10
    assert "true_state" not in scn.measurement_parts() and scn.preview_steps == 10
    ctrl = KIND.build({"kind": "mpc"}, channel, scn.vehicle_params(), scn.design_params(), scn.control_dt,
                      scn.plant_dt)
    mpc = run(scn, controller=ctrl).metrics
    lqi = run(scn).metrics
    assert mpc["stable"] and ctrl.estimator.counts["skipped_updates"] == 0
    assert mpc["rmse"] < 2.0 * lqi["rmse"], (mpc["rmse"], lqi["rmse"])


def test_its_kind_reads_the_fins_and_the_default_preview_and_checks_its_section():
    assert KIND.parts({"kind": "mpc"}) == ("fins",) and KIND.preview is None and KIND.role == "baseline" and not KIND.suite
    assert KIND.parts({"kind": "mpc", "rates": True}) == ("fins", "rates")
    assert "estimator" in KIND.schema.fields and "horizon" in KIND.schema.fields
    with pytest.raises(ConfigError, match="disturbance_tau: unknown key"):
        KIND.build({"kind": "mpc", "disturbance_tau": 1.0}, "yaw", load_params("paper"), load_params("paper"), DT, 0.01)
    assert '"mpc = auv_rnf_controller.mpc_kind:KIND"' in (ROOT / "src/auv_rnf_controller/setup.py").read_text()
