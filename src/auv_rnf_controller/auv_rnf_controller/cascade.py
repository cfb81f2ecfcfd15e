"""Depth through a cascade: an outer depth PID sets the pitch reference of an inner controller.

ż = −u₀ θ, so going deeper needs the nose down: the outer loop's plant sign is −1 and its
output, the pitch reference, is clamped to ±``theta_max``. With ``feedforward`` the pitch
that holds the reference depth rate, θ_ff = −ż_r/u₀, is added at every preview time, so
an inner controller that looks ahead (the RNF's y_r(k+d)) gets a meaningful preview.
The clamp acts after the feedforward (the outer PID takes θ_ff as its bias), so the pitch
reference never passes ±theta_max and the outer integrator sees that clamp.

With a ``ff_rate_max`` (a vehicle's design) the feedforward moves at most that fast, from 0 at
the start, at every preview time too: a sine's first feedforward, θ_ff(0) = −ż_r(0)/u₀, is
otherwise a pitch step (10° on remus100) that the inner loop overshoots past the linear range.
The feedback part is not limited (the outer loop's own bandwidth is its design).
"""

from __future__ import annotations

import math
from dataclasses import replace

from auv_rnf_controller.base import Controller, ControlOutput, Observation
from auv_rnf_controller.pid import Pid, PidGains
from auv_vehicles.params import VehicleParams

THETA_MAX = 0.35  # rad: pitch reference limit of the depth cascade (20°)


class DepthCascade:
    """Controller protocol on the depth channel; the inner controller runs on pitch."""

    def __init__(self, outer: Pid, inner: Controller, u0: float, feedforward: bool,
                 ff_rate_max: float = math.inf) -> None:
        if outer.channel != "depth" or inner.channel != "pitch":
            raise ValueError("depth cascade needs an outer depth PID and an inner pitch controller")
        if not ff_rate_max > 0:
            raise ValueError(f"depth cascade: ff_rate_max must be > 0 rad/s, got {ff_rate_max}")
        self.channel, self.dt = "depth", inner.dt
        self.outer, self.inner, self.u0, self.feedforward = outer, inner, u0, feedforward
        self.max_step = ff_rate_max * self.dt
        self.ff_prev: float | None = None

    def reset(self) -> None:
        self.outer.reset()
        self.inner.reset()
        self.ff_prev = None

    def _theta_ff(self, refs: tuple[float, ...], i: int) -> float:
        if not self.feedforward or len(refs) < 2:
            return 0.0
        j = min(i, len(refs) - 2)
        return -(refs[j + 1] - refs[j]) / (self.dt * self.u0)

    def _feedforward(self, refs: tuple[float, ...], n: int) -> list[float]:
        """θ_ff now and at each of ``n`` preview times, each within ``max_step`` per step of the
        feedforward before it (the first: of the last step's, 0 at the start)."""
        ff = [self._theta_ff(refs, i) for i in range(n + 1)]
        if not math.isfinite(self.max_step):
            return ff
        prev = 0.0 if self.ff_prev is None else self.ff_prev
        out = []
        for v in ff:
            prev = min(max(v, prev - self.max_step), prev + self.max_step)
            out.append(prev)
        self.ff_prev = out[0]
        return out

    def step(self, obs: Observation) -> ControlOutput:
        refs = (obs.ref,) + tuple(obs.ref_preview)
        ffs = self._feedforward(refs, len(obs.ref_preview))
        ff = ffs[0]
        correction = self.outer.step(obs, bias=ff / self.outer.sign)
        theta_ref = correction.u
        feedback = correction.status["unclamped"] - ff
        lim = self.outer.u_max
        preview = tuple(min(max(feedback + ffs[i + 1], -lim), lim) for i in range(len(obs.ref_preview)))
        inner_obs = replace(obs, ref=theta_ref, ref_preview=preview)
        out = self.inner.step(inner_obs)
        status = dict(out.status)
        status["theta_ref"] = theta_ref
        status["outer_saturated"] = correction.status["saturated"]  # a Pid always reports it
        return ControlOutput(out.u, status)



def depth_cascade(outer_gains: PidGains, inner: Controller, p: VehicleParams, dt: float,
                  feedforward: bool, ff_rate_max: float = math.inf) -> DepthCascade:
    """Outer depth PID (plant sign −1: deeper needs nose down) around an inner pitch controller."""
    outer = Pid("depth", outer_gains, dt, THETA_MAX, -1.0 if p["u0"] > 0 else 1.0)
    return DepthCascade(outer, inner, p["u0"], feedforward, ff_rate_max)
