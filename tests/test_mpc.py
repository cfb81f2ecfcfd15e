"""The deployable MPC (kind ``mpc``): the oracle's MPC on the Kalman filter's state and disturbance.

* Given the oracle's state and disturbance through its filter, it commands what the oracle commands
  (only where the state comes from differs), and never reads the true state.
* Beyond a preview shorter than its horizon it continues the reference at its last slope.
* Flown on the offline plant in the suite's noise and disturbances, in the loop of a kind that reads
  the fins and gets the default preview: stable, within 2 × the LQI on its estimate.
* Its kind reads the fins, not the true state, and asks for no preview of its own (the RNF's).
* ``fin_margin``: its range and the one-line error for a value outside it (and for a margin on the rudder,
  which has no fin moment); an MPC built with margin m is the one built on a scenario whose
  ``vehicle.design_overrides`` scale the channel's fin moment coefficient by m (same plan, same filter,
  the same commands in the loop); it scales that coefficient alone; and on the weak-rudder yaw plant
  (N_delta × 0.7) the kind's default holds the heading where margin 1 loses it; by default yaw plans with
  less rudder than designed, pitch and depth with the design's fin.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_experiments.closed_loop import run
from auv_experiments.scenario import scenario_from_dict
from auv_experiments.suite import scenario_for
from auv_graph.schema import ConfigError
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.estimator import KalmanFilter, filter_model
from auv_rnf_controller.mpc import EstimatedMpc
from auv_rnf_controller.mpc_kind import KIND
from auv_rnf_controller.oracle import Oracle, OracleSettings
from auv_vehicles.folder import PARAMS_FILE, VEHICLES_DIR
from auv_vehicles.params import load_params
from auv_vehicles.yaml_files import read_yaml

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
    assert KIND.parts({"kind": "mpc"}) == ("fins", "rates") and KIND.preview is None and KIND.role == "baseline"
    assert KIND.suite and KIND.parts({"kind": "mpc", "rates": True}) == ("fins", "rates")
    assert KIND.parts({"kind": "mpc", "rates": False}) == ("fins",)
    assert "estimator" in KIND.schema.fields and "horizon" in KIND.schema.fields
    with pytest.raises(ConfigError, match="disturbance_tau: unknown key"):
        KIND.build({"kind": "mpc", "disturbance_tau": 1.0}, "yaw", load_params("paper"), load_params("paper"), DT, 0.01)
    assert '"mpc = auv_rnf_controller.mpc_kind:KIND"' in (ROOT / "src/auv_rnf_controller/setup.py").read_text()


@pytest.mark.parametrize("value", [1e-6, 0.5, 1, 2.0])
def test_fin_margin_takes_a_number_in_zero_to_two(value):
    p = load_params("paper")
    assert KIND.build({"kind": "mpc", "fin_margin": value}, "yaw", p, p, DT, 0.01).p.values["N_delta"] == \
        pytest.approx(value * p.values["N_delta"], rel=1e-15)


@pytest.mark.parametrize("value", [0, 0.0, -0.5, 2.0000001, 3, math.nan, math.inf, "0.7", True, None, [0.7]])
def test_a_fin_margin_outside_it_is_one_line_naming_the_key_and_the_range(value):
    p = load_params("paper")
    with pytest.raises(ConfigError) as err:
        KIND.build({"kind": "mpc", "fin_margin": value}, "pitch", p, p, DT, 0.01)
    assert str(err.value) == f"controller.fin_margin: must be a finite number in (0, 2], got {value!r}"


def test_a_fin_margin_on_the_rudder_which_has_no_fin_moment_is_refused_in_one_line():
    p = load_params("paper")
    with pytest.raises(ConfigError) as err:
        KIND.build({"kind": "mpc", "fin_margin": 0.7}, "rudder", p, p, DT, 0.01)
    assert str(err.value).startswith("controller.fin_margin: the rudder channel's model has no fin moment")
    assert "\n" not in str(err.value) and str(err.value).endswith("got 0.7")
    assert KIND.build({"kind": "mpc", "fin_margin": 1.0}, "rudder", p, p, DT, 0.01).p == p


def _with_design(channel: str, coefficient: str, factor: float, controller: dict, duration: float):
    """The suite's nominal cell (sine, seed 1) with the design model's ``coefficient`` × ``factor`` set
    the way a scenario sets it: ``vehicle.design_overrides`` in the scenario's document."""
    doc = scenario_for(channel, "sine", controller, 1, duration=duration).to_dict()
    doc["vehicle"]["design_overrides"] = {"scale": {coefficient: factor}}
    return scenario_from_dict(doc, "suite")


@pytest.mark.parametrize("channel, coefficient, margin", [
    ("yaw", "N_delta", 0.6), ("yaw", "N_delta", 1.25), ("pitch", "M_delta", 0.6), ("depth", "M_delta", 0.8)])
def test_a_fin_margin_is_the_design_model_a_scenario_scales_its_fin_moment_in(channel, coefficient, margin):
    """Built with margin m on the nominal design, and with margin 1 on a scenario whose design overrides scale
    the coefficient by m: the same plan (K, Φ, Γ), the same filter (F, G, Q) and, flown 10 s on the same
    nominal plant and seed, the same command at every step. Margin 1 on the nominal design is another MPC."""
    by_margin = scenario_for(channel, "sine", {"kind": "mpc", "fin_margin": margin}, 1, duration=10.0)
    by_design = _with_design(channel, coefficient, margin, {"kind": "mpc", "fin_margin": 1.0}, 10.0)
    unscaled = scenario_for(channel, "sine", {"kind": "mpc", "fin_margin": 1.0}, 1, duration=10.0)
    assert by_margin.design_params() == unscaled.design_params() != by_design.design_params()
    a, b, c = (make_scenario_controller(s) for s in (by_margin, by_design, unscaled))
    for name in ("K", "Phi", "Gam", "Gw"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for name in ("F", "G", "Q"):
        np.testing.assert_array_equal(getattr(a.estimator.model, name), getattr(b.estimator.model, name), err_msg=name)
    assert not np.array_equal(a.K, c.K) and not np.array_equal(a.estimator.model.G, c.estimator.model.G)
    u_margin, u_design = (np.asarray(run(s).series["u"]) for s in (by_margin, by_design))
    np.testing.assert_array_equal(u_margin, u_design)
    assert not np.array_equal(u_margin, np.asarray(run(unscaled).series["u"]))


@pytest.mark.parametrize("channel, coefficient", [("yaw", "N_delta"), ("pitch", "M_delta"), ("depth", "M_delta")])
def test_a_fin_margin_scales_its_channels_fin_moment_coefficient_alone(channel, coefficient):
    """The plan's model against the nominal set: only that coefficient differs, by the margin; the fin's
    limits and the true plant it was handed are the nominal ones."""
    p = load_params("paper")
    mpc = KIND.build({"kind": "mpc", "fin_margin": 0.55}, channel, p, p, DT, 0.01)
    changed = {k for k, v in mpc.p.values.items() if v != p.values[k]}
    assert changed == {coefficient}
    assert mpc.p.values[coefficient] == pytest.approx(0.55 * p.values[coefficient], rel=1e-15)
    assert mpc.p.fins == p.fins and set(mpc.p.values) == set(p.values)
    assert p == load_params("paper")


WEAK_RUDDER = 60.0
"""[s] of the suite's yaw random cell, seed 1, on N_delta × 0.7: margin 1 loses the heading within it."""


def test_on_the_weak_rudder_plant_the_default_margin_holds_the_yaw_margin_one_loses():
    """What the key is for: yaw random, seed 1, the true rudder moment × 0.7 (the adaptivity study's
    N_delta × 0.7), 60 s, without the gyro (where the margin was chosen). Planning with the design model's
    rudder (margin 1) the heading leaves the range; the kind's default (a section with no fin_margin) holds
    it to the end, and both hold the nominal plant."""
    no_gyro = {"kind": "mpc", "rates": False}
    runs = {(m, f): run(scenario_for("yaw", "random", no_gyro | ({} if m is None else {"fin_margin": m}), 1,
                                     {"N_delta": f}, WEAK_RUDDER)).metrics
            for m in (1.0, None) for f in (0.7, 1.0)}
    assert not runs[(1.0, 0.7)]["stable"] and runs[(1.0, 0.7)]["duration"] < WEAK_RUDDER - 1.0
    assert runs[(None, 0.7)]["stable"] and runs[(None, 0.7)]["duration"] == pytest.approx(WEAK_RUDDER, abs=0.1)
    assert runs[(None, 1.0)]["stable"] and runs[(1.0, 1.0)]["stable"]


def test_by_default_yaw_plans_with_less_rudder_than_designed_and_pitch_and_depth_with_the_designs_fin():
    p = load_params("paper")
    yaw = KIND.build({"kind": "mpc"}, "yaw", p, p, DT, 0.01).p
    assert {k for k, v in yaw.values.items() if v != p.values[k]} == {"N_delta"}
    assert 0.0 < yaw.values["N_delta"] / p.values["N_delta"] < 1.0
    for channel in ("pitch", "depth"):
        assert KIND.build({"kind": "mpc"}, channel, p, p, DT, 0.01).p == p


def _with_heave(tmp_path: Path, m_w: float) -> Path:
    """remus100 with a Munk moment M_w: its design model's dive plane has heave (docs/physics.md)."""
    doc = read_yaml(VEHICLES_DIR / "remus100" / PARAMS_FILE)
    doc["parameters"]["M_w"] = {"value": m_w, "unit": "N*s", "source": "test"}
    folder = tmp_path / f"heave-{m_w}"
    folder.mkdir()
    (folder / PARAMS_FILE).write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    return folder


@pytest.mark.parametrize("m_w, dive_grows", [(None, False), (2.0, False), (36.8494, True)])
def test_by_default_a_plane_that_is_open_loop_unstable_plans_with_less_fin_and_a_stable_one_with_the_designs(
        tmp_path, m_w, dive_grows):
    """The default margin follows the design model's stability, judged here by python-control's poles:
    remus100's yaw (+0.99 1/s) and, with the 6-DOF hull's identified M_w = 36.8 N·s, its dive plane
    (the pitch–heave pair at +0.41 1/s) plan with 0.7 of the fin moment; remus100's own dive plane, and
    the same with a small M_w = 2 N·s (stable), with the design's."""
    import control as ct

    from auv_rnf_controller.design_model import channel_model

    p = load_params("remus100" if m_w is None else str(_with_heave(tmp_path, m_w)))
    for channel in ("yaw", "pitch", "depth"):
        A, B, _, idx = channel_model(p, channel)
        n = len(idx)
        grows = max(ct.ss(A[:n, :n], np.zeros((n, 1)), np.eye(n), 0).poles().real) > 1e-6
        assert grows == (channel == "yaw" or dive_grows), (m_w, channel)
        coefficient = "N_delta" if channel == "yaw" else "M_delta"
        planned = KIND.build({"kind": "mpc"}, channel, p, p, DT, 0.01).p.values[coefficient]
        assert planned / p.values[coefficient] == pytest.approx(0.7 if grows else 1.0, rel=1e-12), (m_w, channel)
