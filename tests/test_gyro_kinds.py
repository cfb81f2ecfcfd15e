"""Kinds that read the gyro (issue 30, item 1): ``rates: true`` puts ``state/rates`` in the
measurement set of the ``lqi`` and ``mpc`` kinds, their Kalman filter reads the rate about the
channel's axis (r on yaw, q on pitch and depth), the controller's gate judges the rates, and
the plant publishes them.

What the gyro is worth is measured here on the paper's yaw plane: the deployable MPC with it
against the same MPC without it and against the oracle (true state, true plant, the whole
horizon's reference), same seed, a gyro with noise and a turn-on bias.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.suite import scenario_for
from auv_graph.contract import Measurements
from auv_graph.plausibility import NOISE_SIGMAS, RATE_MARGIN, bounds, rate_bounds
from auv_graph.scenario import ScenarioError, kind_needs
from auv_rnf_controller.base import Observation
from auv_rnf_controller.control_loop import ControlLoop, to_measurements
from auv_rnf_controller.estimator import KalmanFilter, NoiseModel, filter_model
from auv_rnf_controller.kinds import kind as get_kind
from auv_vehicles.params import load_params

GYRO = {"noise_gyro": 0.001, "gyro_bias": 0.001}
"""[rad/s] The gyro of the runs below: its noise per sample and turn-on bias (the filter's defaults)."""
DT = 0.05


DEFAULT_PARTS = {"lqi": ("fins",), "mpc": ("fins", "rates")}
"""What each kind reads beyond its channel's parts when its section says nothing of ``rates``: the LQI no
gyro, the deployable MPC the gyro (every AUV's IMU has one; ``rates: false`` for a vehicle without)."""


@pytest.mark.parametrize("kind", ["lqi", "mpc"])
def test_rates_true_puts_the_gyro_in_the_set_and_the_plant_publishes_it(kind):
    assert kind_needs({"kind": kind}).parts == DEFAULT_PARTS[kind]
    assert kind_needs({"kind": kind, "rates": False}).parts == ("fins",)
    assert kind_needs({"kind": kind, "rates": True}).parts == ("fins", "rates")
    scn = scenario_for("yaw", "sine", {"kind": kind, "rates": True}, 1, duration=1.0)
    assert scn.measurement_parts() == ("attitude", "fins", "rates")
    assert scn.publish_order(("attitude", "depth", "fins", "rates")) == ("attitude", "fins", "rates", "depth")
    assert scn.publish_order() == ("attitude", "fins", "depth")


@pytest.mark.parametrize("spec, channel, said", [
    ({"kind": "lqi", "rates": True}, "rudder", "the rudder channel's filter reads no body rate"),
    ({"kind": "mpc", "rates": True}, "rudder", "the rudder channel's filter reads no body rate"),
    ({"kind": "lqi", "rates": True, "state": "true"}, "yaw", "rates: true needs the filter (state: estimated)"),
    ({"kind": "mpc", "rates": "yes"}, "yaw", "rates"),
])
def test_a_gyro_the_kind_cannot_read_is_refused_in_one_line(spec, channel, said):
    with pytest.raises((ScenarioError, ValueError)) as exc:
        scn = scenario_for(channel, "sine", spec, 1, duration=1.0)
        get_kind(spec["kind"]).build(spec, channel, scn.vehicle_params(), scn.design_params(), DT, 0.01)
    assert said in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("kind, channel, field", [("lqi", "yaw", "r"), ("lqi", "depth", "q"), ("mpc", "pitch", "q")])
def test_the_filter_reads_the_rate_about_the_channels_axis(kind, channel, field):
    """p, q, r all different: the filter's state after each step is a twin filter's stepped on the
    same command with z = [the channel's measurements, the rate named by ``field``]."""
    p = load_params("paper")
    ctrl = get_kind(kind).build({"kind": kind, "rates": True}, channel, p, p, DT, 0.01)
    twin = KalmanFilter(filter_model(p, channel, DT, NoiseModel(), rates=True, plant_dt=0.01))
    assert "rate" in ctrl.estimator.model.measured
    rng = np.random.default_rng(3)
    for k in range(20):
        m = Measurements(0.0, *rng.normal(0.0, 0.01, 2), 0.1 * rng.normal(), *rng.normal(0.0, 0.01, 2),
                         p=0.3, q=0.02 * rng.normal(), r=0.02 * rng.normal())
        u = ctrl.u_last if kind == "lqi" else ctrl.u_prev
        from_meas = {"yaw": [m.yaw, m.rudder], "pitch": [m.pitch, m.stern], "depth": [m.pitch, m.depth, m.stern]}
        x = twin.step(u, np.array(from_meas[channel] + [getattr(m, field)]))
        ctrl.step(Observation(k=k, t=k * DT, ref=0.0, meas=m, ref_preview=(0.0,) * 10))
        np.testing.assert_allclose(ctrl.estimator.x, x, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("spec", [{"kind": "lqi"}, {"kind": "lqi", "rates": False}, {"kind": "mpc", "rates": False}],
                         ids=["lqi-default", "lqi-false", "mpc-false"])
def test_without_rates_the_filter_reads_no_gyro_even_where_the_set_has_one(spec):
    """``rates: false`` (the LQI's default): the filter's z is the channel's measurements alone (two on
    yaw), whatever the Measurements carry in p, q, r (NaN where the set holds no rates, a value where it does)."""
    p = load_params("paper")
    ctrl = get_kind(spec["kind"]).build(spec, "yaw", p, p, DT, 0.01)
    assert "rate" not in ctrl.estimator.model.measured
    for k, r in enumerate((math.nan, 0.05)):
        ctrl.step(Observation(k=k, t=k * DT, ref=0.0, meas=Measurements(yaw=0.01, rudder=0.0, r=r), ref_preview=(0.0,) * 10))
        assert ctrl.estimator.innovation.size == 2 and ctrl.estimator.counts["dropped_measurements"] == 0


def test_the_mpc_reads_the_gyro_by_default_where_its_channel_has_a_rate_and_not_on_the_rudder():
    p = load_params("paper")
    for channel in ("yaw", "pitch", "depth"):
        assert "rate" in get_kind("mpc").build({"kind": "mpc"}, channel, p, p, DT, 0.01).estimator.model.measured
    assert "rate" not in get_kind("mpc").build({"kind": "mpc"}, "rudder", p, p, DT, 0.01).estimator.model.measured


def test_the_gate_judges_the_rates_a_channel_reads_and_nan_rates_are_refused():
    """The yaw channel's set holds attitude and rates: a yaw rate beyond RATE_MARGIN × the fastest
    turn plus NOISE_SIGMAS × (noise + bias) is refused and counted; a NaN roll rate too (every rate
    of the part must be finite); a pitch rate the yaw channel does not use may be anything finite."""
    p = load_params("paper")
    limits = bounds(p, GYRO)
    edge = RATE_MARGIN * rate_bounds(p)["yaw"] + NOISE_SIGMAS * 0.002
    assert limits["yaw_rate"].hi == pytest.approx(edge) and limits["yaw_rate"].lo == pytest.approx(-edge)
    assert limits["pitch_rate"].hi == pytest.approx(RATE_MARGIN * rate_bounds(p)["pitch"] + NOISE_SIGMAS * 0.002)

    class Seen:
        def __init__(self):
            self.seen = []

        def reset(self):
            pass

        def step(self, obs):
            self.seen.append(obs.meas)
            from auv_rnf_controller.base import ControlOutput
            return ControlOutput(0.01, {})

    ctrl = Seen()
    loop = ControlLoop(ctrl, "yaw", DT, int(DT * 1e9), 0, strict=True, parts=("attitude", "rates"), timeout=0.5,
                       limits=limits)
    for k in range(6):
        loop.add_reference(k, 0.0)
    rates = [(0.0, 0.0, 0.01), (0.0, 0.0, 1.001 * edge), (math.nan, 0.0, 0.01), (0.0, 50.0, -0.999 * edge)]
    for k, r in enumerate(rates):
        loop.add_part(k * int(DT * 1e9), "attitude", (0.0, 0.0, 0.0), 0.0)
        loop.add_part(k * int(DT * 1e9), "rates", r, 0.0)
    assert [m.r for m in ctrl.seen] == [0.01, -0.999 * edge]
    assert ctrl.seen[1].q == 50.0 and loop.counts["rejected_measurements"] == 2
    assert to_measurements({"rates": (1.0, 2.0, 3.0)})[6:] == (1.0, 2.0, 3.0)


def _yaw(spec: dict, seed: int = 1, duration: float = 120.0):
    scn = scenario_for("yaw", "sine", spec, seed, duration=duration)
    return run(dataclasses.replace(scn, disturbance={**scn.disturbance, **GYRO}))


def test_the_gyro_brings_the_deployable_mpc_within_one_and_a_half_of_the_oracle_on_yaw():
    """Paper set, yaw sine, seed 1, 120 s, the suite's disturbances and sensor noise and a gyro
    of 0.001 rad/s noise and bias: on heading and fin angle alone the MPC's estimate of the yaw
    moment lags (0.37° here, 3.8 × the oracle's 0.098°); with the yaw rate (the kind's default) it is 0.11°, 1.11 × (the
    kind's default fin_margin, 0.7 on yaw; with margin 1: 0.44° and 0.14°)."""
    plain, gyro, oracle = (float(_yaw(s).metrics["rmse"]) for s in (
        {"kind": "mpc", "rates": False}, {"kind": "mpc"}, {"kind": "oracle"}))
    assert gyro < 0.4 * plain
    assert gyro < 1.5 * oracle
    assert math.degrees(gyro) == pytest.approx(0.11, abs=0.01)
