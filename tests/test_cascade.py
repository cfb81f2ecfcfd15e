"""The depth cascade: the outer PID's pitch reference and its feedforward θ_ff = −ż_r/u₀
(ż = −u₀ θ: going deeper at ż_r needs the nose down by ż_r/u₀), given to the inner loop
at now and at every preview time."""

from __future__ import annotations

import math

import pytest

from auv_rnf_controller.base import ControlOutput, Measurements, Observation
from auv_rnf_controller.cascade import THETA_MAX, depth_cascade
from auv_rnf_controller.pid import PidGains
from auv_vehicles.params import load_params

DT = 0.05


class Inner:
    """A pitch controller that records what the cascade asks of it."""

    channel, dt = "pitch", DT

    def __init__(self) -> None:
        self.seen: list[Observation] = []

    def reset(self) -> None:
        self.seen.clear()

    def step(self, obs: Observation) -> ControlOutput:
        self.seen.append(obs)
        return ControlOutput(0.123, {"saturated": 0.0})


def _cascade(gains: PidGains, feedforward: bool) -> tuple:
    inner = Inner()
    return depth_cascade(gains, inner, load_params("paper"), DT, feedforward), inner


def test_feedforward_is_the_pitch_that_holds_the_reference_depth_rate():
    p = load_params("paper")
    rate = 0.1  # m/s down
    refs = [10.0 + rate * DT * i for i in range(6)]
    cascade, inner = _cascade(PidGains(kp=0.0), feedforward=True)
    out = cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=10.0), tuple(refs[1:])))
    want = -rate / p["u0"]
    assert inner.seen[0].ref == pytest.approx(want, rel=1e-9) and want < 0
    assert inner.seen[0].ref_preview == pytest.approx((want,) * 5, rel=1e-9)
    assert out.u == 0.123 and out.status["theta_ref"] == pytest.approx(want)


def test_without_feedforward_a_deeper_reference_asks_for_nose_down_through_the_outer_pid():
    cascade, inner = _cascade(PidGains(kp=0.1), feedforward=False)
    cascade.step(Observation(0, 0.0, 12.0, Measurements(depth=10.0), (12.0,) * 3))
    assert inner.seen[0].ref == pytest.approx(-0.1 * 2.0)  # 2 m too shallow: 0.2 rad nose down


def test_the_outer_pid_clamps_the_pitch_reference():
    cascade, inner = _cascade(PidGains(kp=10.0), feedforward=False)
    out = cascade.step(Observation(0, 0.0, 50.0, Measurements(depth=0.0), ()))
    assert inner.seen[0].ref == pytest.approx(-THETA_MAX) and out.status["outer_saturated"] == 1.0
    assert THETA_MAX == pytest.approx(math.radians(20.05), abs=1e-3)


def test_the_clamp_acts_after_the_feedforward_now_and_at_every_preview_time():
    """A reference diving at 1 m/s asks θ_ff = −1/u₀, past the 20° limit: θ_ref stays at it."""
    p = load_params("paper")
    refs = [10.0 + 1.0 * DT * i for i in range(6)]
    assert 1.0 / p["u0"] > THETA_MAX
    cascade, inner = _cascade(PidGains(kp=0.5), feedforward=True)
    out = cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=9.0), tuple(refs[1:])))
    assert inner.seen[0].ref == pytest.approx(-THETA_MAX)
    assert all(r == pytest.approx(-THETA_MAX) for r in inner.seen[0].ref_preview)
    assert out.status["outer_saturated"] == 1.0


def test_the_outer_integrator_sees_the_clamp_after_the_feedforward():
    """Feedforward alone saturates θ_ref; the integrator must not wind up behind it."""
    refs = [10.0 + 1.0 * DT * i for i in range(6)]
    gains = PidGains(kp=0.1, ki=0.05)
    cascade, _ = _cascade(gains, feedforward=True)
    for k in range(400):
        cascade.step(Observation(k, k * DT, refs[0], Measurements(depth=9.0), tuple(refs[1:])))
    # error +1 m for 20 s: without anti-windup I would reach ki·e·t = 1.0 rad
    assert abs(cascade.outer.i_term) < 0.2


def test_the_cascade_needs_a_depth_outer_pid_and_a_pitch_inner_loop():
    from auv_rnf_controller.cascade import DepthCascade
    from auv_rnf_controller.pid import Pid

    depth = Pid("depth", PidGains(kp=0.1), DT, THETA_MAX, -1.0)
    pitch = Pid("pitch", PidGains(kp=0.1), DT, THETA_MAX, -1.0)
    yaw_inner = Inner()
    yaw_inner.channel = "yaw"
    msg = r"^depth cascade needs an outer depth PID and an inner pitch controller$"
    with pytest.raises(ValueError, match=msg):
        DepthCascade(depth, yaw_inner, 2.0, False)
    with pytest.raises(ValueError, match=msg):
        DepthCascade(pitch, Inner(), 2.0, False)
    cascade = DepthCascade(depth, Inner(), 2.0, False)
    assert (cascade.channel, cascade.dt) == ("depth", DT)


def test_the_inner_loop_sees_the_vehicles_measurements():
    cascade, inner = _cascade(PidGains(kp=0.1), feedforward=False)
    meas = Measurements(pitch=0.02, depth=10.0, stern=0.1)
    cascade.step(Observation(3, 0.15, 12.0, meas, (12.0,) * 3))
    assert inner.seen[0].meas == meas and (inner.seen[0].k, inner.seen[0].t) == (3, 0.15)


def test_feedforward_follows_a_changing_depth_rate_at_every_preview_time():
    """z_r = 10 + a t²/2 (a = 0.02 m/s²): the forward difference over dt is ż = a (t + dt/2), so
    θ_ff(t_i) = −a (t_i + dt/2)/u₀; the last preview time, with no sample after it, keeps the one
    before. Kp = 0: θ_ref is θ_ff alone."""
    p = load_params("paper")
    a, n = 0.02, 5
    refs = [10.0 + 0.5 * a * (i * DT) ** 2 for i in range(n + 1)]
    cascade, inner = _cascade(PidGains(kp=0.0), feedforward=True)
    cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=10.0), tuple(refs[1:])))
    want = [-a * (min(i, n - 1) * DT + DT / 2) / p["u0"] for i in range(n + 1)]
    assert inner.seen[0].ref == pytest.approx(want[0], rel=1e-6)
    assert inner.seen[0].ref_preview == pytest.approx(tuple(want[1:n]) + (want[n - 1],), rel=1e-6)
    # One preview sample is enough for a rate; none gives no feedforward.
    cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=10.0), (refs[1],)))
    assert inner.seen[1].ref == pytest.approx(want[0], rel=1e-6)
    cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=10.0), ()))
    assert inner.seen[2].ref == 0.0


def test_without_feedforward_a_moving_reference_gives_feedback_alone():
    refs = [10.0 + 0.1 * DT * i for i in range(4)]  # diving at 0.1 m/s, 1 m too shallow
    cascade, inner = _cascade(PidGains(kp=0.1), feedforward=False)
    cascade.step(Observation(0, 0.0, refs[0], Measurements(depth=9.0), tuple(refs[1:])))
    assert inner.seen[0].ref == pytest.approx(-0.1) and inner.seen[0].ref_preview == pytest.approx((-0.1,) * 3)


@pytest.mark.parametrize(("u0", "nose"), [(0.5, -1.0), (-1.0, 1.0)])
def test_the_outer_sign_follows_the_surge_speed(u0, nose):
    """ż = −u₀ θ: ahead (u₀ > 0) going deeper needs the nose down, astern (u₀ < 0) up."""
    inner = Inner()
    p = load_params("paper", {"set": {"u0": u0}})
    cascade = depth_cascade(PidGains(kp=0.1), inner, p, DT, feedforward=False)
    cascade.step(Observation(0, 0.0, 12.0, Measurements(depth=10.0), ()))
    assert inner.seen[0].ref == pytest.approx(nose * 0.2)


def test_a_rate_limited_feedforward_ramps_from_zero_at_its_rate():
    """A depth ramp from rest at ż_r = 0.2 m/s asks θ_ff = −0.1 rad at once (u₀ = 2); with a limit
    of 0.1 rad/s the feedforward (no feedback: Kp = 0) is −0.005·(k + 1), the preview each step
    further, until it reaches −0.1; without one it is −0.1 from the first step."""
    rate, slope, u0 = 0.1, 0.2, load_params("paper")["u0"]
    inner = Inner()
    cascade = depth_cascade(PidGains(kp=0.0), inner, load_params("paper"), DT, True, ff_rate_max=rate)
    for k in range(30):
        refs = [slope * (k + i) * DT for i in range(4)]
        cascade.step(Observation(k=k, t=k * DT, ref=refs[0], meas=Measurements(depth=refs[0]),
                                 ref_preview=tuple(refs[1:])))
    full = -slope / u0
    for k, obs in enumerate(inner.seen):
        assert obs.ref == pytest.approx(max(full, -rate * DT * (k + 1)), abs=1e-12)
        assert obs.ref_preview == pytest.approx([max(full, -rate * DT * (k + 2 + i)) for i in range(3)], abs=1e-12)
    free, inner_free = _cascade(PidGains(kp=0.0), True)
    free.step(Observation(k=0, t=0.0, ref=0.0, meas=Measurements(depth=0.0), ref_preview=(slope * DT,)))
    assert inner_free.seen[0].ref == pytest.approx(full)
    cascade.reset()
    assert cascade.ff_prev is None


def test_remus100s_feedforward_limit_keeps_its_sine_start_in_the_linear_range(tmp_path):
    """remus100's designs limit the feedforward (`auv tune --variants cascade-ff`), the LQI's
    reference pitch too; a copy of its folder without that entry leaves the linear range in the
    first seconds of a depth sine (the feedforward's first pitch step), the shipped designs do not."""
    import yaml

    from auv_experiments.closed_loop import run
    from auv_experiments.suite import scenario_for
    from auv_vehicles.folder import copy_vehicle

    dest = tmp_path / "nolimit"
    copy_vehicle("remus100", dest)
    gains_path = dest / "designs" / "tuned_gains.yaml"
    doc = yaml.safe_load(gains_path.read_text())
    assert doc["gains"]["ff"]["cascade"]["ff_rate_max"] == pytest.approx(math.radians(1.3505), rel=1e-3)
    for variant in ("ff", "rnf", "lqi"):
        del doc["gains"][variant]["cascade"]
    gains_path.write_text(yaml.safe_dump(doc))
    for kind in ("pid-tuned-ff", "rnf", "lqi"):
        with_limit = run(scenario_for("depth", "sine", {"kind": kind}, 1, duration=20.0, vehicle="remus100"))
        without = run(scenario_for("depth", "sine", {"kind": kind}, 1, duration=20.0, vehicle=str(dest)))
        assert with_limit.series["in_range"].min() == 1.0, kind
        assert without.series["in_range"].min() == 0.0, kind


@pytest.mark.parametrize("rate", [0.0, -1.0, math.nan])
def test_a_feedforward_rate_limit_must_be_positive(rate):
    with pytest.raises(ValueError, match="ff_rate_max must be > 0 rad/s"):
        depth_cascade(PidGains(kp=1.0), Inner(), load_params("paper"), DT, True, ff_rate_max=rate)
