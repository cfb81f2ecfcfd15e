"""The governor's adapting limits (auv_rnf_controller.rate_adaptation) and where they come from.

The least squares is checked against its closed form (weighted normal equations, numpy's lstsq),
not against the module's own recursion; the watch by hand (an exponential decay, a linear
recovery); the survey against a weaker rudder by flying it with and without; the identified
folder against the capacity of the folder's own parameters.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from scipy.signal import cont2discrete

from auv_experiments.governor_study import fly, survey, turn_starts
from auv_experiments.scenario import scenario_from_dict
from auv_graph.scenario import ScenarioError
from auv_rnf_controller.control_loop import make_governor, make_loop, make_rate_adaptation
from auv_rnf_controller.governor import Governor
from auv_rnf_controller.rate_adaptation import (
    BAND_HI,
    DOWN_PER_S,
    RECOVER_DELAY_S,
    RECOVER_PER_S,
    ChannelRates,
    FirstOrderRls,
    RateAdaptation,
    RateWatch,
    SteadyGainEstimate,
)
from auv_vehicles.capacity import capacity, steady_gains
from auv_vehicles.folder import params_file
from auv_vehicles.identification.report import params_document
from auv_vehicles.params import load_params

DT = 0.05


def first_order_series(n: int, a: float, b: float, c: float, noise: float, seed: int) -> tuple[np.ndarray, ...]:
    """y[m+1] = a y[m] + b u[m] + c + e[m], u a random level held 1–8 samples, e white."""
    rng = np.random.default_rng(seed)
    u = np.repeat(rng.uniform(-1.0, 1.0, n), rng.integers(1, 9, n))[:n]
    y = np.zeros(n + 1)
    for m in range(n):
        y[m + 1] = a * y[m] + b * u[m] + c + noise * rng.standard_normal()
    return y, u


def feed(rls: FirstOrderRls, y: np.ndarray, u: np.ndarray) -> None:
    for m in range(len(u)):
        rls.update(y[m], u[m], y[m + 1])


def test_the_recursion_is_the_weighted_least_squares_closed_form():
    """With forgetting λ and prior P0, RLS minimises Σ λ^(N-1-m) e_m² + λ^N θᵀ P0⁻¹ θ: its normal equations."""
    y, u = first_order_series(600, 0.95, 0.04, 0.002, 1e-3, seed=3)
    lam, p0 = 0.99, 1e3
    rls = FirstOrderRls(lam, p0)
    feed(rls, y, u)
    X = np.column_stack([y[:-1], u, np.ones(len(u))])
    w = lam ** np.arange(len(u) - 1, -1, -1.0)
    A = (X * w[:, None]).T @ X + lam ** len(u) * np.eye(3) / p0
    theta = np.linalg.solve(A, (X * w[:, None]).T @ y[1:])
    np.testing.assert_allclose(rls.theta, theta, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(rls.P, np.linalg.inv(A) * lam ** 0, rtol=1e-5)


def test_a_known_first_order_gain_is_recovered_within_two_percent_and_as_lstsq_finds_it():
    a, b, c = 0.9, 0.05, 0.001
    y, u = first_order_series(4000, a, b, c, 1e-3, seed=7)
    rls = FirstOrderRls(1.0, 1e6)
    feed(rls, y, u)
    X = np.column_stack([y[:-1], u, np.ones(len(u))])
    la, lb, _ = np.linalg.lstsq(X, y[1:], rcond=None)[0]
    gain, rel = rls.steady_gain()
    assert gain == pytest.approx(lb / (1.0 - la), rel=1e-6)
    assert gain == pytest.approx(b / (1.0 - a), rel=0.02)
    assert abs(gain - b / (1.0 - a)) / (b / (1.0 - a)) < 4.0 * rel < 0.05  # its standard error says so too


def test_the_blocks_of_a_sampled_first_order_plant_give_its_dc_gain():
    """A continuous first-order plant (K = 0.4, T = 2 s), exact ZOH at the control step, a fin held
    0.5–4 s: the estimate's steady gain is the plant's K within 10 %. Not closer: the block means of a
    first-order plant are not exactly first order (a block's mean output depends on its own fin as
    well as the previous block's), which biases the gain low, by 6 % here."""
    K, T = 0.4, 2.0
    Ad, Bd, *_ = cont2discrete((np.array([[-1.0 / T]]), np.array([[K / T]]), np.eye(1), np.zeros((1, 1))), DT)
    rng = np.random.default_rng(11)
    holds = rng.integers(10, 81, 2000)
    fin = np.repeat(rng.uniform(-0.3, 0.3, holds.size), holds)[:12000]
    est = SteadyGainEstimate(DT, fin_limit=0.5, forgetting=1.0)
    y = 0.0
    for d in fin:
        est.add(y, d)
        y = float(Ad[0, 0] * y + Bd[0, 0] * d)
    gain, rel = est.rls.steady_gain()
    assert gain == pytest.approx(K, rel=0.1) and rel < 0.05


def paper_rates(channel: str = "yaw") -> ChannelRates:
    p = load_params("paper")
    turn, pitch = steady_gains(p)
    return ChannelRates(channel, turn if channel == "yaw" else pitch, capacity(p).limits(channel)[0],
                        p.fins.max_angle, p["u0"])


@pytest.mark.parametrize("channel", ["yaw", "depth"])
def test_garbage_is_ignored_and_counted_and_the_bounds_always_hold(channel):
    rates = paper_rates(channel)
    ad = RateAdaptation(rates, DT, floor=0.4, use_estimate=True)
    rng = np.random.default_rng(5)
    bad = 0
    for k in range(6000):
        values = rng.choice([math.nan, math.inf, -math.inf, 1e300, -1e300, 0.0, 0.3, -0.4], 4) \
            if k % 3 == 0 else rng.normal(0.0, [1.0, 1.0, 0.5, 1.0])
        bad += int(not all(map(math.isfinite, values[:3])))
        scale = ad.step(values[0], values[1], values[2], float(rng.choice([-1.0, 0.0, 1.0])), values[3])
        assert 0.4 <= scale <= 1.0
        st = ad.status()
        assert 0.4 * rates.design_rate <= st["governor_rate"] <= rates.design_rate
        assert math.isnan(st["estimate_rate"]) or 0.4 * rates.design_rate <= st["estimate_rate"] <= \
            BAND_HI * rates.design_rate
    assert np.all(np.isfinite(ad.estimate.rls.theta)) and np.all(np.isfinite(ad.estimate.rls.P))
    assert ad.watch.ignored >= bad > 0 and ad.status()["adapt_ignored"] >= bad


def test_a_sample_that_would_overflow_the_estimate_is_ignored_and_counted():
    rls = FirstOrderRls()
    y, u = first_order_series(50, 0.9, 0.05, 0.0, 1e-3, seed=1)
    feed(rls, y, u)
    theta, P = rls.theta.copy(), rls.P.copy()
    assert not rls.update(1e300, 0.1, -1e300) and rls.ignored == 1
    np.testing.assert_array_equal(rls.theta, theta)
    np.testing.assert_array_equal(rls.P, P)
    assert not rls.update(math.nan, 0.1, 0.0) and rls.ignored == 2 and rls.n == 50


def test_a_fin_held_at_its_limit_lowers_the_scale_exponentially_to_the_floor_and_no_further():
    watch = RateWatch(floor=0.5, fin_limit=0.4, lag_limit=1.0, dt=DT)
    for _ in range(40):  # the fin's 0.5 s average first reaches 90 % of the limit
        watch.step(0.4, 0.0, True)
    first = watch.scale
    for _ in range(20):
        watch.step(0.4, 0.0, True)
    assert watch.scale == pytest.approx(first * math.exp(-DOWN_PER_S * 20 * DT), rel=1e-12)
    for _ in range(2000):
        watch.step(-0.4, 0.0, True)
    assert watch.scale == 0.5 and watch.why == "fin saturated"


def test_a_fin_that_chatters_between_its_limits_is_not_saturated():
    watch = RateWatch(floor=0.4, fin_limit=0.4, lag_limit=1.0, dt=DT)
    for k in range(4000):
        watch.step(0.4 if k % 2 else -0.4, 0.0, True)
    assert watch.scale == 1.0


def test_a_growing_lag_lowers_the_scale_and_recovery_waits_for_room_in_motion():
    watch = RateWatch(floor=0.4, fin_limit=0.4, lag_limit=0.1, dt=DT)
    for k in range(100):
        watch.step(0.0, 0.1 + 0.001 * k, True)
    low = watch.scale
    assert low == pytest.approx(max(0.4, math.exp(-DOWN_PER_S * 99 * DT)), rel=1e-9)
    assert watch.why == "output lags the shaped reference"
    for _ in range(4000):  # room, at rest: no evidence of what a turn needs
        watch.step(0.0, 0.0, False)
    assert watch.scale == low
    n = int(RECOVER_DELAY_S / DT) + 200
    for _ in range(n):
        watch.step(0.0, 0.0, True)
    assert watch.scale == pytest.approx(low + RECOVER_PER_S * 201 * DT, abs=RECOVER_PER_S * DT * 1.01)


def test_a_governor_at_scale_one_shapes_bit_for_bit_as_before_and_a_lowered_one_still_stops_on_the_setpoint():
    a, b = Governor(0.1, 0.02, DT, angular=False), Governor(0.1, 0.02, DT, angular=False)
    a.start(0, 0.0)
    b.start(0, 0.0)
    b.scale_to(1.0)
    assert [a.window(k, [1.0])[0] for k in range(800)] == [b.window(k, [1.0])[0] for k in range(800)]
    gov = Governor(0.1, 0.02, DT, angular=False)
    gov.start(0, 0.0)
    s = []
    for k in range(3000):
        if k == 180:  # cruising at 0.1 at 0.65, 1 s before braking: the limits drop to 40 %
            gov.scale_to(0.4)
        s.append(gov.window(k, [1.0])[0])
    v = np.diff(s[179:]) / DT
    assert max(s) <= 1.0 + 0.02 * DT**2 and s[-1] == pytest.approx(1.0, abs=1e-9)
    assert np.max(np.abs(np.diff(v))) <= 0.02 * DT + 1e-12  # slowing down at the design acceleration ...
    assert np.max(np.abs(v[61:])) <= 0.04 + 1e-12  # ... to the lowered rate in (0.1 − 0.04) / 0.02 = 3 s
    with pytest.raises(ValueError, match="scale"):
        gov.scale_to(0.0)
    with pytest.raises(ValueError, match="scale"):
        gov.scale_to(1.5)


def test_the_key_is_checked_in_one_line_and_off_by_default():
    base = survey("pid-tuned", 1.0, adapt=False, duration=10.0).to_dict()
    assert make_rate_adaptation(scenario_from_dict(base).sub("yaw")) is None
    for value, match in [({"floor": 2.0}, r"reference.yaw.governor.floor: must be a finite number in \(0, 1\]"),
                         ({"adapt": "yes"}, "reference.yaw.governor.adapt: must be true or false"),
                         ({"adpt": True}, "reference.yaw.governor.adpt: unknown key; known: adapt, floor, estimate")]:
        doc = survey("pid-tuned", 1.0, adapt=False, duration=10.0).to_dict()
        doc["reference"]["yaw"]["governor"] = value
        with pytest.raises(ScenarioError, match=match) as err:
            scenario_from_dict(doc)
        assert "\n" not in str(err.value)
    one = {"channel": "yaw", "reference": {"kind": "sine", "amplitude": 0.1, "period": 60.0,
                                           "governor": {"adapt": True}},
           "controller": {"kind": "pid-tuned"}, "duration": 10.0}
    with pytest.raises(ScenarioError, match="reference.governor: only an absolute reference"):
        scenario_from_dict(one)


def test_without_the_key_the_status_has_no_adaptation_and_with_it_every_value():
    def first_status(adapt: bool) -> dict:
        loop = make_loop(survey("pid-tuned", 1.0, adapt, duration=1.0), strict=True, timeout=math.inf)
        return loop.loops["yaw"], loop.loops["depth"]

    yaw, depth = first_status(False)
    assert yaw.adaptation is None and depth.adaptation is None
    yaw, depth = first_status(True)
    keys = {"governor_rate", "governor_scale", "governor_watch", "governor_why", "estimate_gain",
            "estimate_rel_std", "estimate_rate", "estimate_used", "adapt_ignored"}
    assert set(yaw.adaptation.status()) == keys and depth.adaptation.rates.channel == "depth"


@pytest.fixture(scope="module")
def weak_rudder_flights():
    """The survey's first two turns (120 s and 180 s) on a rudder of 0.8 × the design's, with and without."""
    return {(kind, adapt): fly(kind, 0.8, adapt, seed=1, duration=240.0)
            for kind in ("rnf", "pid-tuned") for adapt in (False, True)}


@pytest.mark.parametrize("kind", ["rnf", "pid-tuned"])
def test_on_a_weaker_rudder_the_watch_lowers_the_turn_rate_and_the_heading_follows(weak_rudder_flights, kind):
    design, adapting = weak_rudder_flights[(kind, False)], weak_rudder_flights[(kind, True)]
    assert design.diverged  # the design's rate: the rudder saturates and the unstable hull runs away
    assert not adapting.diverged and adapting.ended == pytest.approx(239.95)
    assert 0.4 <= adapting.min_scale < 0.9
    assert any("governor: yaw rate" in e and "fin saturated" in e for e in adapting.events)
    worst = max(e for e in design.errors if not math.isnan(e))
    assert max(adapting.errors) < math.radians(3.0) < worst


def test_the_same_seed_gives_the_same_numbers():
    a, b = fly("pid-tuned", 0.8, True, seed=2, duration=150.0), fly("pid-tuned", 0.8, True, seed=2, duration=150.0)
    assert (a.errors, a.arrivals, a.min_scale, a.last_gain, a.events) == \
        (b.errors, b.arrivals, b.min_scale, b.last_gain, b.events)
    c = fly("pid-tuned", 0.8, True, seed=3, duration=150.0)
    assert c.last_gain != a.last_gain


def test_the_turns_are_where_the_heading_setpoint_changes():
    assert turn_starts(survey("rnf", 1.0, False)) == [120.0, 180.0, 300.0, 360.0, 480.0]


def identified_folder(tmp_path, values: dict[str, float]):
    """A vehicle folder whose params.yaml is written as `auv identify` writes it (its report module)."""
    prior = params_file("paper")
    doc = yaml.safe_load(prior.read_text())
    fits = {"steering": SimpleNamespace(plane=SimpleNamespace(name="steering", free=("N_v", "N_r", "Y_delta", "N_delta")),
                                        values=values, prior={k: 0.0 for k in values}, ci95=lambda k: 0.01),
            "dive": SimpleNamespace(plane=SimpleNamespace(name="dive", free=("M_q", "M_delta", "z_G")), values=values,
                                    prior={k: 0.0 for k in values}, ci95=lambda k: 0.01)}
    ident = SimpleNamespace(planes=fits, servo=None, fitted_on=["run1"], held_out_on="run2",
                            held_out={"steering": SimpleNamespace(fit={"yaw": 88.0}, horizon=1.0)})
    folder = tmp_path / "mysub" / "identified"
    folder.mkdir(parents=True)
    (folder / "params.yaml").write_text(yaml.safe_dump(params_document(doc, ident), sort_keys=False))
    return folder


def test_an_identified_folder_gives_the_governor_the_rates_of_its_identified_coefficients(tmp_path):
    """The design model of a folder `auv identify` wrote is the identified one, so its governor's limits are
    the capacity of the identified coefficients (the docs' test values), not of the prior's."""
    values = {"N_v": -395.15, "N_r": -314.17, "Y_delta": 85.263, "N_delta": -88.424,
              "M_q": -340.85, "M_delta": -61.623, "z_G": 0.032382}
    folder = identified_folder(tmp_path, values)
    p = load_params(str(folder))
    assert {k: p[k] for k in values} == pytest.approx(values)
    doc = survey("pid-tuned", 1.0, adapt=False, duration=10.0).to_dict()
    doc["vehicle"] = {"set": str(folder)}
    scn = scenario_from_dict(doc)
    for ch in ("yaw", "depth"):
        gov = make_governor(scn.sub(ch))
        assert (gov.rate, gov.accel) == capacity(p).limits(ch)
        assert gov.rate != pytest.approx(capacity(load_params("paper")).limits(ch)[0], rel=1e-3)
    turn, _ = steady_gains(p)
    assert make_governor(scn.sub("yaw")).rate == pytest.approx(abs(turn) * 0.5 * p.fins.max_angle, rel=1e-12)


@pytest.mark.ros
@pytest.mark.lockstep
@pytest.mark.timeout(240)
def test_the_adapting_governor_flies_the_same_over_dds_in_lockstep(tmp_path):
    """The node graph runs the same adaptation as the offline loop: a lockstep run of the survey's first
    turn on the weaker rudder equals the offline run bit for bit (the shaped reference the scale shapes
    included), and the controller logs the rate it lowered."""
    import json
    import subprocess

    from graph_util import VENV, params_file, ros_env

    from auv_experiments.closed_loop import run

    scn = survey("pid-tuned", 0.8, True, seed=1, duration=150.0)
    path = tmp_path / "adapting.yaml"
    path.write_text(yaml.safe_dump(scn.to_dict(), sort_keys=False))
    out, domain = tmp_path / "out", 130
    cmd = [str(VENV / "bin" / "auv"), "launch", str(path), "--mode", "lockstep", "--out", str(out),
           "--domain-id", str(domain), "--params-file", str(params_file(tmp_path))]
    proc = subprocess.run(cmd, env=ros_env(domain), capture_output=True, text=True, timeout=200)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "governor: yaw rate" in proc.stdout + proc.stderr
    offline = run(scn)
    assert json.loads((out / "metrics.json").read_text()) == json.loads(json.dumps(offline.metrics))
    series = np.load(out / "series.npz")
    for key, want in offline.series.items():
        np.testing.assert_array_equal(series[key], want, err_msg=key)
