"""The RNF's measured rates (issue 30, item 4; ``rates: true``): the gyro's rate about the channel's
axis (r on yaw, q on pitch and depth) as a second exogenous signal of the NARMA-L2 sub-networks f
and g, read from the ``state/rates`` part, with networks of their own (``rnf_<channel>_rates.npz``).

With the setting off nothing changes: the same parts, the same φ, the shipped networks. The φ the
controller hands its network is checked against the tapped delay line written out by hand on a
tiny network, not against the module's own feature code.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from auv_experiments.suite import scenario_for
from auv_graph.scenario import ScenarioError, kind_needs
from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.designs import network_file
from auv_rnf_controller.kinds import kind as get_kind
from auv_rnf_controller.narma_l2 import NarmaL2
from auv_rnf_controller.rnf import Recorder, RnfConfig, RnfController, pretrain
from auv_rnf_controller.rnf_factory import make_inner
from auv_vehicles.folder import VEHICLES_DIR
from auv_vehicles.params import load_params

DT = 0.05


# ----- the setting ------------------------------------------------------------------------------
def test_rates_is_off_by_default_and_a_flag():
    assert RnfConfig().rates is False
    assert RnfConfig(rates=True).rates is True
    for bad in ("yes", 1, None):
        with pytest.raises(ValueError, match="rnf.rates") as exc:
            RnfConfig(rates=bad)
        assert "\n" not in str(exc.value)


@pytest.mark.parametrize("channel", ["yaw", "pitch", "depth"])
def test_rates_is_accepted_on_the_channels_with_a_body_rate(channel):
    assert RnfConfig(channel=channel, rates=True).network_config().n_exo == 2


def test_rates_on_the_rudder_channel_is_refused_in_one_line():
    with pytest.raises(ValueError, match="rnf.rates: the rudder channel has no body rate") as exc:
        RnfConfig(channel="rudder", rates=True)
    assert "\n" not in str(exc.value)
    with pytest.raises((ScenarioError, ValueError), match="rudder channel has no body rate"):
        scn = scenario_for("rudder", "sine", {"kind": "rnf", "rates": True}, 1, duration=1.0)
        make_inner(dict(scn.controller), "rudder", scn.design_params(), DT)


def test_the_scenario_check_refuses_a_rates_that_is_not_a_flag():
    with pytest.raises(ScenarioError, match="rates"):
        scenario_for("yaw", "sine", {"kind": "rnf", "rates": "yes"}, 1, duration=1.0)


# ----- the kind's parts -------------------------------------------------------------------------
def test_the_kind_reads_the_gyro_only_with_rates_true():
    assert kind_needs({"kind": "rnf"}).parts == ("fins",)
    assert kind_needs({"kind": "rnf", "rates": False}).parts == ("fins",)
    assert kind_needs({"kind": "rnf", "rates": True}).parts == ("fins", "rates")
    assert "rates" not in scenario_for("yaw", "sine", {"kind": "rnf"}, 1, duration=1.0).measurement_parts()
    for ch in ("yaw", "pitch", "depth"):
        assert "rates" in scenario_for(ch, "sine", {"kind": "rnf", "rates": True}, 1, duration=1.0).measurement_parts()


# ----- the network's inputs ---------------------------------------------------------------------
def _tiny(rates: bool, seed: int = 4) -> tuple[RnfConfig, NarmaL2]:
    """Two lags of each signal, d = 1, the network every step, no learning, no normalisation."""
    cfg = RnfConfig(channel="yaw", n_y=2, n_u=2, n_r=2, n_hidden=2, d=1, nn_period=1, online=False, rates=rates,
                    u_nn_max=0.1, du_nn_max=0.1)
    net = NarmaL2(cfg.network_config(), seed=seed)
    return cfg, net


def _fly(cfg: RnfConfig, net: NarmaL2, rs: np.ndarray) -> tuple[list[np.ndarray], list[dict], np.ndarray]:
    """Steps the controller on seeded headings with yaw rates ``rs``; the φ its network was given each
    step, the statuses and the headings."""
    ctrl = RnfController(cfg, 1.0, network=net)
    seen = []
    control = ctrl.network.control

    def spy(phi, *args, **kw):
        seen.append(np.array(phi, dtype=float))
        return control(phi, *args, **kw)

    ctrl.network.control = spy
    rng = np.random.default_rng(7)
    ys = 0.01 * np.cumsum(rng.standard_normal(rs.size))
    status = []
    for k, (y, r) in enumerate(zip(ys, rs, strict=True)):
        out = ctrl.step(Observation(k=k, t=k * DT, ref=0.02, meas=Measurements(yaw=y, rudder=0.0, r=r),
                                    ref_preview=(0.02,) * 10))
        status.append(out.status)
    return seen, status, ys


def _by_hand(ys, status, rs, rates: bool) -> list[np.ndarray]:
    """φ(k) for n_y = n_u = n_r = 2, increments, no heading level: [Δy(k), u_NN(k−1), u_r(k), Δu_r(k)]
    and, with rates, [r(k), Δr(k)] after them."""
    vr = [s["u_r"] for s in status]
    vnn = [s["u_nn"] for s in status]
    out = []
    for k in range(1, len(ys)):
        row = [ys[k] - ys[k - 1], vnn[k - 1], vr[k], vr[k] - vr[k - 1]]
        if rates:
            row += [rs[k], rs[k] - rs[k - 1]]
        out.append(np.array(row))
    return out


@pytest.mark.parametrize("rates", [False, True])
def test_the_networks_inputs_are_the_delay_lines_written_out(rates):
    rs = 0.02 * np.random.default_rng(11).standard_normal(12)
    cfg, net = _tiny(rates)
    seen, status, ys = _fly(cfg, net, rs)
    want = _by_hand(ys, status, rs, rates)
    assert len(seen) == len(want)
    for got, w in zip(seen, want, strict=True):
        np.testing.assert_allclose(got, w, rtol=0, atol=1e-15)


def test_with_rates_off_the_gyro_changes_nothing():
    """Off: the rate the set may carry (NaN where it holds none, any value where it does) reaches no
    input; on: a different rate gives a different φ and a different command."""
    cfg, net = _tiny(False)
    base = _fly(cfg, net, np.full(12, math.nan))
    other = _fly(cfg, net, 0.05 * np.arange(12.0))
    for a, b in zip(base[0], other[0], strict=True):
        np.testing.assert_array_equal(a, b)
    assert [s["u_nn"] for s in base[1]] == [s["u_nn"] for s in other[1]]
    cfg, net = _tiny(True)
    one, two = _fly(cfg, net, np.zeros(12)), _fly(cfg, net, 0.05 * np.arange(12.0))
    assert not np.array_equal(one[0][-1], two[0][-1])
    assert [s["u_nn"] for s in one[1]] != [s["u_nn"] for s in two[1]]


def test_rates_off_keeps_the_shipped_structure_and_rates_on_refuses_the_shipped_network():
    p = load_params("paper")
    for loop in ("yaw", "pitch"):
        shipped = NarmaL2.load(network_file(p, loop))
        cfg = RnfConfig(channel=loop)
        assert shipped.config == cfg.network_config() and shipped.config.n_exo == 1
        RnfController(cfg, 1.0, network=shipped)
        with pytest.raises(ValueError, match="does not match the settings"):
            RnfController(RnfConfig(channel=loop, rates=True), 1.0, network=shipped)
        assert network_file(p, loop, rates=True) != network_file(p, loop)


def test_pretrain_puts_the_rate_record_among_the_inputs():
    """The level column of the rate's delay line is normalised on the rate record sampled at the
    NN instants, the rows the dataset holds (from the first complete φ to d before the end)."""
    rng = np.random.default_rng(5)
    n = 400
    y, u_r, u, w = (0.01 * rng.standard_normal(n) for _ in range(4))
    cfg = RnfConfig(channel="pitch", rates=True)
    net = pretrain(cfg, y, u_r, u, 1.0, n_iter=2, rates=w)
    start = max(cfg.n_y, cfg.n_u, cfg.n_r) - 1
    sampled = w[::cfg.nn_period]
    rows = sampled[start:sampled.size - cfg.d]
    assert net.config.n_exo == 2
    assert net.phi_mean[-cfg.n_r] == pytest.approx(float(np.mean(rows)), rel=1e-12)
    assert net.phi_scale[-cfg.n_r] == pytest.approx(float(np.std(rows)), rel=1e-12)
    plain = pretrain(RnfConfig(channel="pitch"), y, u_r, u, 1.0, n_iter=2)
    assert plain.config.n_features == net.config.n_features - cfg.n_r


# ----- a missing rates part -----------------------------------------------------------------------
def test_a_missing_rate_is_refused_with_what_to_give():
    cfg, net = _tiny(True)
    ctrl = RnfController(cfg, 1.0, network=net)
    with pytest.raises(ValueError, match="rates: true reads the gyro's r") as exc:
        ctrl.step(Observation(k=0, t=0.0, ref=0.0, meas=Measurements(yaw=0.0, rudder=0.0), ref_preview=(0.0,) * 10))
    assert "'rates' part" in str(exc.value) and "\n" not in str(exc.value)
    rec = Recorder(RnfController(RnfConfig(channel="pitch", rates=True, mode="excite"), 1.0))
    with pytest.raises(ValueError, match="gyro's q"):
        rec.step(Observation(k=0, t=0.0, ref=0.0, meas=Measurements(pitch=0.0, stern=0.0), ref_preview=(0.0,)))


def test_pretrain_refuses_a_rates_record_that_does_not_match_the_setting():
    y = np.zeros(100)
    with pytest.raises(ValueError, match="pretrain: rates"):
        pretrain(RnfConfig(channel="yaw", rates=True), y, y, y, 1.0, n_iter=1)
    with pytest.raises(ValueError, match="pretrain: rates"):
        pretrain(RnfConfig(channel="yaw"), y, y, y, 1.0, n_iter=1, rates=y)


def test_a_vehicle_without_the_rates_network_names_the_command(tmp_path):
    copy = tmp_path / "mine"
    shutil.copytree(VEHICLES_DIR / "paper", copy)
    for f in (copy / "designs").glob("rnf_*_rates.*"):
        f.unlink()
    p = load_params(str(copy))
    make_inner({"kind": "rnf"}, "yaw", p, DT)
    with pytest.raises(ValueError, match=r"--channels yaw --rates") as exc:
        make_inner({"kind": "rnf", "rates": True}, "yaw", p, DT)
    assert "reads the gyro" in str(exc.value)
    with pytest.raises(ValueError, match=r"--channels pitch --rates"):
        get_kind("rnf").build({"kind": "rnf", "rates": True}, "depth", p, p, DT, 0.01)


def test_flown_in_a_loop_without_the_rates_part_it_stops_with_the_message():
    """The kind's controller with ``rates: true`` in the loop of a scenario whose set has no rates
    (a plain ``rnf`` scenario: the plant publishes none) is refused at its first network step."""
    from auv_experiments.closed_loop import run

    scn = scenario_for("yaw", "sine", {"kind": "rnf"}, 1, duration=1.0)
    assert "rates" not in scn.measurement_parts()
    p = scn.design_params()
    ctrl = get_kind("rnf").build({"kind": "rnf", "rates": True}, "yaw", p, p, DT, 0.01)
    with pytest.raises(ValueError, match="the measurement holds none"):
        run(scn, controller=ctrl)


@pytest.mark.parametrize("channel", ["yaw", "depth"])
def test_the_kind_flies_its_rates_networks_with_the_gyro_in_the_loop(channel):
    import dataclasses

    from auv_experiments.closed_loop import run
    from auv_experiments.suite import GYRO

    scn = scenario_for(channel, "random", {"kind": "rnf", "rates": True}, 1, duration=10.0)
    scn = dataclasses.replace(scn, disturbance={**scn.disturbance, **GYRO}, settle_time=2.0)
    m = run(scn).metrics
    assert math.isfinite(m["rmse"]) and m["stable"]
