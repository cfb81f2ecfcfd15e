"""The governor's adapting limits (auv_rnf_controller.rate_adaptation) and where they come from.

The least squares is checked against its closed form (weighted normal equations, numpy's lstsq),
not against the module's own recursion; the watch by hand (an exponential decay, a linear
recovery); the survey against a weaker rudder by flying it with and without; the identified
folder against the capacity of the folder's own parameters.
"""

from __future__ import annotations

import math
import warnings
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
    ident = SimpleNamespace(planes=fits, servo=None, fitted_on=["run1"], held_out_on="run2", disturbance_from=(),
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
        assert gov.rate != pytest.approx(capacity(load_params("paper")).limits(ch)[0], rel=5e-3)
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
    out, domain = tmp_path / "out", 58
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


def hand_rates(channel: str, design_gain: float = 1.0) -> ChannelRates:
    """Round numbers: fin limit 0.4 rad, speed 2 m/s; the design rate by the capacity's rule, by hand:
    yaw ½ · 0.4 · |1| = 0.2 rad/s; depth 2 · min(½ · 0.4 · |1|, 15°) = 0.4 m/s."""
    return ChannelRates(channel, design_gain, 0.2 if channel == "yaw" else 0.4, 0.4, 2.0)


def test_the_rate_of_a_steady_gain_is_the_capacitys_rule_on_half_the_fin():
    yaw, depth = hand_rates("yaw"), hand_rates("depth")
    assert yaw.rate(-0.5) == pytest.approx(0.5 * 0.5 * 0.4)  # a turn of 0.5 rad/s per rad, either sign
    assert depth.rate(0.5) == pytest.approx(2.0 * 0.5 * 0.5 * 0.4)  # 0.1 rad of pitch at 2 m/s
    assert depth.rate(-4.0) == pytest.approx(2.0 * math.radians(15.0))  # the pitch capped at 15°


def fly_blocks(ad: RateAdaptation, a: float, b: float, blocks: int, seed: int = 4) -> list[tuple]:
    """A first-order plant at the estimate's block level: the output (the yaw's turn rate, the depth's
    pitch) y[m+1] = a y[m] + b δ[m], the fin δ[m] and y[m] held over each 0.25 s block (5 steps); the
    heading integrates the turn rate, across ±π. Shaped reference = output, at rest: the watch sees
    nothing. Returns (scale, why, status) after each block."""
    rng = np.random.default_rng(seed)
    y, heading, after = 0.0, 3.0, []
    if ad.angular:
        ad.step(0.0, 0.0, 0.0, 0.0, heading)  # the first heading gives no turn rate yet
    for _ in range(blocks):
        d = float(rng.uniform(-0.2, 0.2))
        for _ in range(5):
            heading = float(np.angle(np.exp(1j * (heading + y * DT))))
            ad.step(0.0, 0.0, d, 0.0, heading if ad.angular else y)
        y = a * y + b * d
        after.append((ad.scale, ad.why, ad.status()))
    return after


@pytest.mark.parametrize("channel", ["yaw", "depth"])
def test_a_trusted_estimate_sets_the_scale_once_its_memory_is_full(channel):
    # Steady gain 0.25 / (1 − 0.5) = 0.5 against the design's 1: by the rule above half the design rate
    # (found within 2 ‰: the least squares' prior, P0, still pulls it a little toward 0).
    ad = RateAdaptation(hand_rates(channel), DT, floor=0.4, use_estimate=True)
    after = fly_blocks(ad, 0.5, 0.25, 500)
    scale, why, st = after[399]  # 100 s of blocks: known, but less than the 120 s memory
    assert st["estimate_gain"] == pytest.approx(0.5, rel=5e-3) and st["estimate_rel_std"] < 0.2
    assert st["estimate_rate"] == pytest.approx(0.5 * ad.rates.design_rate, rel=5e-3)
    assert (scale, st["estimate_used"], why) == (1.0, 0.0, "design")
    st = ad.status()
    assert ad.scale == pytest.approx(0.5, rel=5e-3) and st["estimate_used"] == 1.0 and ad.why == "estimate"
    assert st["governor_rate"] == pytest.approx(0.5 * ad.rates.design_rate, rel=5e-3)
    assert st["governor_watch"] == 1.0 and st["governor_scale"] == ad.scale and st["adapt_ignored"] == \
        (1.0 if channel == "yaw" else 0.0)  # the yaw's first heading, which has no turn rate


@pytest.mark.parametrize("b, scale, rate_share", [(0.05, 0.4, 0.4), (1.5, 1.0, BAND_HI)])
def test_the_estimated_rate_is_clamped_to_the_band(b, scale, rate_share):
    # Gain 0.1 (a fifth of the design rate: below the floor 0.4) or 3 (three times it: above BAND_HI).
    ad = RateAdaptation(hand_rates("yaw"), DT, floor=0.4, use_estimate=True)
    fly_blocks(ad, 0.5, b, 500)
    assert ad.status()["estimate_rate"] == pytest.approx(rate_share * 0.2)
    assert ad.scale == pytest.approx(scale) and ad.status()["estimate_used"] == 1.0


@pytest.mark.parametrize("design_gain, use_estimate", [(-1.0, True), (1.0, False)])
def test_an_estimate_of_the_other_sign_or_one_not_asked_for_leaves_the_design(design_gain, use_estimate):
    ad = RateAdaptation(hand_rates("yaw", design_gain), DT, floor=0.4, use_estimate=use_estimate)
    fly_blocks(ad, 0.5, 0.25, 500)
    assert ad.status()["estimate_gain"] == pytest.approx(0.5, rel=5e-3)
    assert (ad.scale, ad.status()["estimate_used"], ad.why) == (1.0, 0.0, "design")


@pytest.mark.parametrize("channel, shaped, output, direction, lags", [
    ("yaw", 1.0, 0.0, 0.1, True),       # 1 rad behind along the motion (the lag limit: 2 s · 0.2 = 0.4)
    ("yaw", 1.0, 0.0, -0.1, False),     # 1 rad ahead of a reference moving the other way
    ("yaw", 0.3, 0.0, 0.1, False),      # 0.3 rad behind: within the limit
    ("yaw", 0.0, 1.0, 0.0, True),       # at rest: how far off, either side
    ("yaw", 3.1, -3.1, 0.1, False),     # 0.08 rad ahead across ±π, not 6.2 behind
    ("depth", 3.1, -3.1, 0.1, True),    # a depth does not wrap: 6.2 m behind (limit 0.8 m)
    ("depth", 0.0, 1.0, -0.1, True),    # 1 m below a reference rising: behind it
])
def test_the_lag_is_measured_along_the_references_motion(channel, shaped, output, direction, lags):
    ad = RateAdaptation(hand_rates(channel), DT, floor=0.4, use_estimate=False)
    for _ in range(3):  # a lag counts from its second step on: it must not shrink
        ad.step(shaped, output, 0.0, direction, 0.0)
    assert ad.scale == pytest.approx(math.exp(-DOWN_PER_S * 2 * DT) if lags else 1.0, rel=1e-12)
    assert ad.why == ("output lags the shaped reference" if lags else "design")


def test_recovery_needs_the_reference_to_move_and_a_non_finite_output_is_ignored():
    ad = RateAdaptation(hand_rates("yaw"), DT, floor=0.4, use_estimate=False)
    for _ in range(60):
        ad.step(0.0, 0.0, 0.4, 0.1, 0.0)  # the fin held at its limit
    low = ad.scale
    assert low < 1.0 and ad.why == "fin saturated"
    for _ in range(int(2 * RECOVER_DELAY_S / DT)):
        ad.step(0.0, 0.0, 0.0, 0.0, 0.0)  # room, at rest
    assert ad.scale == low
    for _ in range(int(RECOVER_DELAY_S / DT) + 10):
        ad.step(0.0, 0.0, 0.0, -0.1, 0.0)  # room, moving (either way)
    assert low < ad.scale <= low + 11 * RECOVER_PER_S * DT + 1e-12 and ad.why == "fins have room: recovering"
    before = ad.status()["adapt_ignored"]
    assert ad.step(math.nan, 0.0, 0.0, 0.1, 0.0) == ad.scale and ad.status()["adapt_ignored"] == before + 1


def test_a_scale_change_is_reported_once_it_moves_a_tenth_of_the_last_reported():
    ad = RateAdaptation(hand_rates("yaw"), DT, floor=0.4, use_estimate=False)
    reported = []
    for scale in (1.0, 0.95, 0.85, 0.8, 0.76, 0.84, 0.85, 0.625, 0.5625):
        ad.scale = scale
        reported.append(ad.changed())
    # 1 → 0.95 is 5 %; 0.85 is 15 %: reported; then from 0.85: 0.8 (6 %), 0.76 (10.6 %); from 0.76: 0.84
    # (10.5 %); from 0.84: 0.85 (1 %), 0.625 (26 %); from 0.625 (5/8): 0.5625 (9/16) is exactly a tenth.
    assert reported == [False, False, True, False, True, True, False, True, True]
    assert ad.logged == 0.5625


def hand_watch() -> RateWatch:
    """dt 0.5 s = the fin average's time constant, so the average is the last fin itself; limit 1."""
    return RateWatch(floor=0.4, fin_limit=1.0, lag_limit=1.0, dt=0.5)


def test_the_watchs_thresholds_by_hand():
    w = hand_watch()
    w.step(0.9, 0.0, True)  # exactly SATURATED of the limit: saturated
    low = math.exp(-DOWN_PER_S * 0.5)
    assert w.scale == low and w.why == "fin saturated"
    w = hand_watch()
    for _ in range(3):
        w.step(0.0, 1.0, True)  # a lag exactly at the limit does not count, however long
    assert w.scale == 1.0 and w.why == "design"


def recovery_steps(w: RateWatch, fin: float, lags: list[float], moving: bool = True) -> list[float]:
    """The scale after each step of ``lags``, the first step before them saturating the fin (so the scale drops)."""
    w.step(1.0, 0.0, True)
    return [w.step(fin, lag, moving) for lag in lags]


def test_recovery_starts_exactly_after_the_delay_of_room_in_motion():
    # After the saturated step a fin at 0.8 (below 0.9, not below ROOM 0.7) restarts the count; then
    # 20 steps of 0.5 s with room: 10 s, so the 20th step recovers by RECOVER_PER_S · 0.5.
    w = hand_watch()
    w.step(1.0, 0.0, True)
    low = w.step(0.8, 0.0, True)
    s = [w.step(0.0, 0.0, True) for _ in range(21)]
    assert s[:19] == [low] * 19
    assert s[19] == pytest.approx(low + RECOVER_PER_S * 0.5, rel=1e-12)
    assert s[20] == pytest.approx(low + 2 * RECOVER_PER_S * 0.5, rel=1e-12)
    assert w.why == "fins have room: recovering"


@pytest.mark.parametrize("fin, lags, room", [
    (0.7, [0.0] * 30, False),                          # exactly ROOM of the limit: no room
    (0.69, [1.0] * 30, True),                          # a lag exactly at the limit leaves room
    (0.0, [3.0 - 0.05 * k for k in range(30)], False),  # beyond the limit, shrinking: not lagging, no room
])
def test_room_is_below_both_limits(fin, lags, room):
    s = recovery_steps(hand_watch(), fin, lags)
    assert (s[-1] > s[1]) == room and s[-1] >= s[1]


def test_room_on_another_fin_limit_is_a_share_of_it():
    w = RateWatch(floor=0.4, fin_limit=0.5, lag_limit=1.0, dt=0.5)  # room below 0.35, saturated from 0.45
    s = recovery_steps(w, 0.4, [0.0] * 30)
    assert s[-1] == s[0]


def test_a_watch_recovers_to_the_design_and_no_further_and_at_the_design_says_so():
    w = hand_watch()
    s = recovery_steps(w, 0.0, [0.0] * 200)  # 0.86 back to 1 at 0.0025 a step: 56 steps after the delay
    assert s[-1] == 1.0 and max(s) == 1.0
    w = hand_watch()
    for _ in range(100):
        w.step(0.0, 0.0, True)
    assert (w.scale, w.why) == (1.0, "design")


def test_a_trust_limit_exactly_reached_is_not_trusted():
    # θ = (a, b, c) = (0, 1, 0): gain b / (1 − a) = 1; with P = I its delta-method variance is
    # σ² (b² + 1) = 2 σ², so σ² = 0.02 gives a relative standard error of √0.04 = 0.2: the limit.
    ad = RateAdaptation(hand_rates("yaw", 2.0), DT, floor=0.4, use_estimate=True)
    rls = ad.estimate.rls
    rls.theta, rls.P, rls.n = np.array([0.0, 1.0, 0.0]), np.eye(3), 480
    for sigma2, used in [(0.02, False), (0.0199, True)]:
        rls.sigma2 = sigma2
        assert ad.step(0.0, 0.0, 0.0, 0.0, 0.0) == 1.0  # gain 1 → 0.2 rad/s: the design rate of a gain of 1
        assert ad.status()["estimate_used"] == float(used)


def test_an_estimate_sample_that_would_overflow_is_counted_in_the_status():
    # Depth: two blocks of pitch 0, one of 1e300, one of 0. The update into the 1e300 block overflows
    # its squared residual: ignored, the one sample the status counts. The update out of it has an
    # infinite regressor, so a zero gain: taken, and the estimate stays as it was (all zero).
    ad = RateAdaptation(hand_rates("depth"), DT, floor=0.4, use_estimate=True)
    for pitch in [0.0] * 10 + [1e300] * 5 + [0.0] * 5:
        ad.step(0.0, 0.0, 0.1, 0.0, pitch)
    assert ad.status()["adapt_ignored"] == 1.0 and ad.estimate.rls.n == 2
    assert list(ad.estimate.rls.theta) == [0.0, 0.0, 0.0]


def test_before_its_first_step_an_adaptation_reports_the_design():
    st = RateAdaptation(hand_rates("yaw"), DT, floor=0.4, use_estimate=True).status()
    nan = {k for k, v in st.items() if isinstance(v, float) and math.isnan(v)}
    assert nan == {"estimate_gain", "estimate_rel_std", "estimate_rate"}  # nothing learned yet
    assert {k: v for k, v in st.items() if k not in nan} == {
        "governor_rate": 0.2, "governor_scale": 1.0, "governor_watch": 1.0, "governor_why": "design",
        "estimate_used": 0.0, "adapt_ignored": 0.0}


@pytest.mark.parametrize("floor, fin_limit, lag_limit, dt", [
    (0.0, 1.0, 1.0, 0.05), (1.5, 1.0, 1.0, 0.05), (0.5, 0.0, 1.0, 0.05), (0.5, 1.0, 0.0, 0.05),
    (0.5, 1.0, 1.0, 0.0),
])
def test_a_watch_refuses_a_floor_outside_0_1_and_limits_or_a_step_that_are_not_positive(floor, fin_limit,
                                                                                         lag_limit, dt):
    with pytest.raises(ValueError, match="rate watch: floor"):
        RateWatch(floor, fin_limit, lag_limit, dt)


def test_a_watch_with_the_floor_at_one_never_lowers_and_a_long_step_averages_no_further_than_the_fin():
    w = RateWatch(floor=1.0, fin_limit=1.0, lag_limit=1.0, dt=0.05)  # (0, 1]: 1 is a floor
    for _ in range(100):
        w.step(1.0, 0.0, True)
    assert w.scale == 1.0 and w.why == "fin saturated"
    w = RateWatch(floor=0.4, fin_limit=1.0, lag_limit=1.0, dt=1.0)  # dt twice the average's time constant
    assert w.step(0.5, 0.0, True) == 1.0 and w.fin == 0.5  # the average is the fin, not past it


@pytest.mark.parametrize("forgetting", [0.0, 1.5])
def test_a_forgetting_factor_outside_0_1_is_refused(forgetting):
    with pytest.raises(ValueError, match="forgetting factor must be in"):
        FirstOrderRls(forgetting)


def test_the_residual_variance_is_the_forgetting_weighted_mean_of_the_after_update_residuals():
    # Reference: θ_m from the weighted normal equations of the samples up to m (as in the closed-form
    # test above), the residual of sample m after it, e_m = y_{m+1} − φ_mᵀ θ_m, and
    # σ² = Σ λ^(N−1−m) e_m² / Σ λ^(N−1−m).
    y, u = first_order_series(40, 0.9, 0.05, 0.01, 1e-2, seed=8)
    lam, p0 = 0.9, 1e3
    rls = FirstOrderRls(lam, p0)
    X = np.column_stack([y[:-1], u, np.ones(len(u))])
    e = []
    for m in range(len(u)):
        assert rls.update(y[m], u[m], y[m + 1]) is True
        w = lam ** np.arange(m, -1, -1.0)
        A = (X[: m + 1] * w[:, None]).T @ X[: m + 1] + lam ** (m + 1) * np.eye(3) / p0
        theta = np.linalg.solve(A, (X[: m + 1] * w[:, None]).T @ y[1 : m + 2])
        e.append(y[m + 1] - X[m] @ theta)
    w = lam ** np.arange(len(u) - 1, -1, -1.0)
    assert rls.sigma2 == pytest.approx(float(w @ np.square(e) / w.sum()), rel=1e-6)


def test_the_relative_standard_error_is_the_delta_methods_with_a_numerical_jacobian():
    rls = FirstOrderRls()
    rls.theta, rls.sigma2, rls.n = np.array([0.6, 0.2, 0.05]), 0.01, 10
    L = np.array([[1.0, 0.0, 0.0], [0.3, 2.0, 0.0], [-0.2, 0.1, 0.5]])
    rls.P = L @ L.T
    h = 1e-6
    def gain(th):
        return th[1] / (1.0 - th[0])
    jac = np.array([(gain(rls.theta + h * d) - gain(rls.theta - h * d)) / (2 * h) for d in np.eye(3)])
    g, rel = rls.steady_gain()
    assert g == pytest.approx(0.5)
    assert rel == pytest.approx(math.sqrt(0.01 * jac @ rls.P @ jac) / 0.5, rel=1e-6)


def test_a_steady_gain_is_known_from_the_first_sample_and_not_for_a_unit_root_or_a_zero_gain_trusted():
    rls = FirstOrderRls()
    assert all(math.isnan(v) for v in rls.steady_gain())  # no sample yet
    rls.update(1.0, 0.5, 1.2)
    assert all(math.isfinite(v) for v in rls.steady_gain())  # one sample: a (poor) estimate
    rls.theta = np.array([1.0, 0.2, 0.0])  # an integrator: no steady gain
    assert all(math.isnan(v) for v in rls.steady_gain())
    rls.theta, rls.sigma2 = np.array([0.5, 0.0, 0.0]), 0.0  # no gain at all: never trusted
    assert rls.steady_gain() == (0.0, math.inf)


def test_overflowing_samples_are_each_counted_quietly():
    rls = FirstOrderRls()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # ignored means no numpy overflow warning either
        assert not rls.update(1e300, 0.1, -1e300) and not rls.update(1e300, 0.1, -1e300)
        assert not rls.update(1e200, 1e200, 1e200)
    assert rls.ignored == 3 and rls.n == 0


def test_a_covariance_at_the_wind_up_limit_is_no_longer_forgotten():
    rls = FirstOrderRls(0.5)
    rls.P = np.diag([4e5, 4e5, 2e5])  # trace exactly P_MAX = 1e6
    rls.update(0.0, 0.0, 0.0)  # excites only the constant: its entry shrinks, the others stay
    assert rls.P[0, 0] == 4e5 and rls.P[1, 1] == 4e5
    rls = FirstOrderRls(0.5)
    for _ in range(100):  # nothing excites a or b: their variance doubles each sample until the trace passes 1e6
        rls.update(0.0, 0.0, 0.0)
    assert 1e6 <= np.trace(rls.P) < 2.1e6


def test_the_estimates_blocks_are_the_means_of_their_samples_and_a_bad_sample_restarts_one():
    est = SteadyGainEstimate(DT, fin_limit=0.4)  # 5 samples a block
    for _ in range(4):
        est.add(1.0, 0.1)
    assert est.previous is None
    est.add(1.0, 0.1)
    assert est.previous == pytest.approx((1.0, 0.1))
    for _ in range(5):
        est.add(2.0, 0.2)
    assert est.previous == pytest.approx((2.0, 0.2)) and est.rls.n == 1
    est.add(math.nan, 0.1)
    est.add(3.0, math.inf)
    assert est.ignored == 2 and est.previous is None  # a gap: the next block has no predecessor
    for _ in range(5):
        est.add(3.0, 0.3)
    assert est.previous == pytest.approx((3.0, 0.3)) and est.rls.n == 1
    one = SteadyGainEstimate(0.25, fin_limit=0.4)  # the control step is the block: one sample each
    one.add(1.0, 0.1)
    one.add(2.0, 0.2)
    assert one.previous == (2.0, 0.2) and one.rls.n == 1


@pytest.mark.parametrize("channel, gain", [("yaw", 0), ("depth", 1)])
def test_a_channels_adaptation_starts_from_its_own_steady_gain_and_the_design_speed(channel, gain):
    """The yaw channel's design gain is the turn gain, the depth channel's the pitch gain (capacity's
    steady_gains of the design model); the design rate is the capacity's rate limit (not its acceleration
    limit), the forward speed the design model's u0; the estimate is used by default (``estimate`` true)."""
    sub = survey("pid-tuned", 1.0, True, duration=1.0).sub(channel)
    p = sub.design_params()
    adaptation = make_rate_adaptation(sub)
    rates = adaptation.rates
    assert rates.channel == channel and rates.design_gain == steady_gains(p)[gain] and rates.u0 == p["u0"]
    assert steady_gains(p)[0] != steady_gains(p)[1]
    rate, accel = capacity(p).limits(channel)
    assert rates.design_rate == rate != accel and adaptation.use_estimate is True
