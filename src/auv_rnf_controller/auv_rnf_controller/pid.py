"""PID with clamp, back-calculation anti-windup, filtered derivative on the measurement.

In the spirit of ros2_control's control_toolbox PID, every limit spelled out:

* ``v = Kp·e + I + D`` with e = r − y (wrapped for yaw) and D the derivative of −y,
  low-pass filtered with time constant ``Kd/(Kp·N)`` (N = ``derivative_filter``);
* the output is clamped to ±``u_max``;
* back-calculation anti-windup: ``I ← I + dt·(Ki·e + (v_ach − v)/Tt)`` with tracking time
  Tt (default √(Ti·Td), Ti/2 without derivative, dt without a proportional term), so the integrator stops winding
  while the fins are saturated. v_ach is what the fin can reach this step: the clamped
  output, further held within ``max_rate·dt`` of the measured fin angle when the PID
  drives a fin (its rate limit saturates the loop as surely as its angle limit);
* ``bias`` (a cascade's feedforward) is added before the clamp, so the output never
  passes ±u_max however large the feedforward;
* optional reference feedforward for a fair comparison with the RNF (which sees
  y_r(k+d)): the error uses the reference ``preview_steps`` samples ahead, and
  ``kff_rate`` times the reference rate is added;
* the command is ``plant_sign · v_sat`` (see :mod:`auv_rnf_controller.base`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_graph.schema import ConfigError, Section, integer, number
from auv_rnf_controller.base import ControlOutput, Observation, channel_error, wrap_angle


@dataclass(frozen=True)
class PidGains:
    kp: float
    ki: float = 0.0
    kd: float = 0.0
    derivative_filter: float = 10.0  # N: derivative filter bandwidth = N·Kp/Kd
    tracking_time: float | None = None  # Tt [s]; None for the default
    preview_steps: int = 0
    kff_rate: float = 0.0

    @classmethod
    def from_dict(cls, d: dict, where: str = "pid") -> PidGains:
        """From a mapping (a scenario's gains, the tuned gains file); ConfigError names a bad key's path."""
        out = PID_GAINS.check(d, where)
        if out.get("kp") is None:
            raise ConfigError(f"{where}.kp: required (the proportional gain)")
        return cls(**out)


PID_GAINS = Section({
    "kp": number(None, "proportional gain [u per unit of error]", lo=0.0),
    "ki": number(0.0, "integral gain [u per unit of error·s]", lo=0.0),
    "kd": number(0.0, "derivative gain [u per unit of error/s]", lo=0.0),
    "derivative_filter": number(10.0, "N: derivative filter bandwidth N·Kp/Kd", lo=0.0, lo_open=True),
    "tracking_time": number(None, "anti-windup tracking time Tt (null: sqrt(Ti·Td), or Ti/2)", "s", lo=0.0,
                            lo_open=True, nullable=True),
    "preview_steps": integer(0, "reference samples the error looks ahead", lo=0, hi=1000),
    "kff_rate": number(0.0, "reference-rate feedforward gain", lo=0.0),
}, "PID gains")
"""PID gains as a config section (scenario ``gains``, ``outer``, the tuned gains file)."""


class Pid:
    """Discrete PID for one channel; implements the Controller protocol."""

    def __init__(self, channel: str, gains: PidGains, dt: float, u_max: float, plant_sign: float,
                 max_rate: float | None = None) -> None:
        """``max_rate`` [rad/s]: the fin's rate limit when the output drives a fin (None: it does not)."""
        if not dt > 0:
            raise ValueError(f"pid: dt must be > 0 s, got {dt}")
        self.channel, self.dt, self.u_max, self.sign = channel, dt, u_max, plant_sign
        self.max_step = max_rate * dt if max_rate is not None else math.inf
        self._set_gains(gains)
        self.reset()

    def _set_gains(self, g: PidGains) -> None:
        """The gains, and the tracking time and derivative filter constant they imply."""
        self.gains = g
        ti = g.kp / g.ki if g.ki > 0 else math.inf
        td = g.kd / g.kp if g.kp > 0 else 0.0
        if g.tracking_time is not None:
            self.tt = g.tracking_time
        elif ti == 0.0:
            self.tt = self.dt  # Kp = 0: no Ti to scale by; saturated, I stays one step's integration past the reach
        elif math.isfinite(ti):
            self.tt = math.sqrt(ti * td) if td > 0 else ti / 2.0
        else:
            self.tt = math.inf
        self.tf = td / g.derivative_filter if td > 0 else 0.0

    def reset(self) -> None:
        self.i_term = 0.0
        self.d_term = 0.0
        self.y_prev: float | None = None
        self.e_last = 0.0
        self.rate_last = 0.0

    def retune(self, gains: PidGains) -> None:
        """New gains from the next step on, bumpless: the integrator takes up the jump the new
        proportional, derivative and feedforward terms would make on the last step's error,
        measured rate and reference rate, so the output goes on from where it was.

        The derivative filter's state is rescaled to the new Kd (it is linear in Kd). Without an
        integral term (Ki = 0 before or after) there is nothing to take the jump up: the output
        steps by ΔKp·e (and the derivative's change); I, if any, is then held as it is.
        """
        old = self.gains
        if gains.preview_steps != old.preview_steps:
            raise ValueError("pid: preview_steps cannot change in flight (the reference window is fixed at start)")
        d_new = self.d_term * gains.kd / old.kd if old.kd > 0 else 0.0
        if old.ki > 0 and gains.ki > 0:
            self.i_term += ((old.kp - gains.kp) * self.e_last + (self.d_term - d_new)
                            + (old.kff_rate - gains.kff_rate) * self.rate_last)
        self.d_term = d_new
        self._set_gains(gains)

    def _reference(self, obs: Observation) -> tuple[float, float]:
        """Reference used in the error (possibly previewed) and its rate."""
        n = self.gains.preview_steps
        seq = (obs.ref,) + tuple(obs.ref_preview)
        r = seq[min(n, len(seq) - 1)]
        rate = (seq[1] - seq[0]) / self.dt if len(seq) > 1 else 0.0
        self.rate_last = rate
        return r, rate

    def _derivative(self, y: float) -> float:
        if self.y_prev is None or self.gains.kd == 0.0:
            self.y_prev = y
            return 0.0
        dy = y - self.y_prev
        if self.channel == "yaw":
            dy = wrap_angle(dy)
        self.y_prev = y
        raw = -self.gains.kd * dy / self.dt
        a = self.dt / (self.tf + self.dt)
        self.d_term += a * (raw - self.d_term)
        return self.d_term

    def _reachable(self, v_sat: float, obs: Observation) -> float:
        """The part of v_sat the fin can reach within one step of its measured angle."""
        if not math.isfinite(self.max_step):
            return v_sat
        fin = obs.meas.rudder if self.channel in ("rudder", "yaw") else obs.meas.stern
        if not math.isfinite(fin):
            return v_sat
        lo, hi = fin - self.max_step, fin + self.max_step
        u = self.sign * v_sat
        return self.sign * (lo if u < lo else hi if u > hi else u)

    def step(self, obs: Observation, bias: float = 0.0) -> ControlOutput:
        g = self.gains
        y = obs.meas.output(self.channel)
        r, rate = self._reference(obs)
        e = channel_error(self.channel, r, y)
        self.e_last = e
        d = self._derivative(y)
        v = g.kp * e + self.i_term + d + g.kff_rate * rate + bias
        v_sat = min(max(v, -self.u_max), self.u_max)
        v_ach = self._reachable(v_sat, obs)
        if g.ki > 0:
            back = (v_ach - v) / self.tt if math.isfinite(self.tt) else 0.0
            self.i_term += self.dt * (g.ki * e + back)
        return ControlOutput(self.sign * v_sat, {"saturated": float(v_ach != v), "error": e,
                                                 "unclamped": self.sign * v})
