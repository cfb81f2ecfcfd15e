"""The reference governor: an absolute setpoint shaped into a reference the vehicle can fly.

A mission's heading and depth setpoints jump (90° turns, 10 m dives). The governor turns
them into the reference the controller tracks: it starts at the measured output when the
loop first runs and moves toward the commanded setpoint at most at ``rate``, speeding up
and slowing down at most at ``accel`` (a trapezoidal rate profile, the time-optimal one
under these two limits), so it arrives without overshoot (beyond accel·dt², the
discretisation's). The limits are the vehicle's
capacity on half its fins (:mod:`auv_vehicles.capacity`). An adapting loop
(:mod:`auv_rnf_controller.rate_adaptation`) may lower both by one factor, :meth:`Governor.scale_to`
(never above the design's); braking is always allowed at the design acceleration, so a limit
lowered while the reference brakes still stops it on the setpoint, without overshoot. Headings take the short way
round (errors wrapped to [−π, π)); the shaped heading itself is continuous (not wrapped).

Each shaped sample s(j) is computed once, in grid order, from the commanded sample at j
as the controller holds it then, so a preview window r(t_k) … r(t_k+P) is the same
whenever it is asked for, and the same offline, in lockstep and in realtime.
"""

from __future__ import annotations

import math

from auv_rnf_controller.base import wrap_angle


class Governor:
    """Rate- and acceleration-limited shaping of one channel's setpoint (module docstring)."""

    def __init__(self, rate: float, accel: float, dt: float, angular: bool) -> None:
        if not (rate > 0 and accel > 0 and dt > 0 and math.isfinite(rate + accel + dt)):
            raise ValueError(f"governor limits must be finite and > 0: rate {rate}, accel {accel}, dt {dt}")
        self.rate, self.accel, self.dt, self.angular = rate, accel, dt, angular
        self.design_rate, self.design_accel = rate, accel
        self.scale = 1.0
        self.x = math.nan
        self.v = 0.0
        self.last = -1
        self.started = False
        self.values: dict[int, float] = {}

    def start(self, k: int, y0: float) -> None:
        """The loop runs from step k with the vehicle at output y0, at rest in the reference's sense."""
        self.x, self.v, self.last, self.started = float(y0), 0.0, k - 1, True
        self.values.clear()

    def scale_to(self, scale: float) -> None:
        """Rate and acceleration at ``scale`` (in (0, 1]) times the design's, for the samples not yet shaped."""
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"governor scale must be in (0, 1], got {scale}")
        self.scale = scale
        self.rate, self.accel = self.design_rate * scale, self.design_accel * scale

    def _advance(self, target: float) -> float:
        e = target - self.x
        if self.angular:
            e = wrap_angle(e)
        step = self.accel * self.dt
        # The fastest speed from which braking at `accel`, one step at a time, stops within |e|.
        brake = math.sqrt(0.25 * step * step + 2.0 * self.accel * abs(e)) - 0.5 * step
        want = math.copysign(min(self.rate, brake, abs(e) / self.dt), e)
        stop = self.design_accel * self.dt  # slowing down: at the design acceleration
        lo = self.v - (stop if self.v > 0.0 else step)
        hi = self.v + (stop if self.v < 0.0 else step)
        self.v = min(max(want, lo), hi)
        self.x += self.v * self.dt
        return self.x

    def window(self, k: int, commanded: list[float]) -> list[float]:
        """s(k) … s(k+P) for the commanded samples c(k) … c(k+P); needs :meth:`start` first."""
        if not self.started:
            raise RuntimeError("the governor has not started: call start(k, y0) first")
        for j in range(self.last + 1, k + len(commanded)):
            self.values[j] = self._advance(commanded[min(max(j - k, 0), len(commanded) - 1)])
        self.last = max(self.last, k + len(commanded) - 1)
        for j in [j for j in self.values if j < k]:
            del self.values[j]
        return [self.values[j] for j in range(k, k + len(commanded))]
