"""The governor's limits from what the vehicle shows while it flies: watched, and learned.

Why: the governor (:mod:`auv_rnf_controller.governor`) shapes a mission's setpoints within the
design model's capacity on half its fins (:mod:`auv_vehicles.capacity`). A vehicle whose fins do
less than the design model says (a weaker rudder, a fouled plane, a hull that is not the sheet's)
cannot follow that reference: its fins saturate and its output falls behind, and on a hull that
is open-loop unstable in yaw a saturated rudder is a heading lost. Two bounded parts lower the
governor's rate and acceleration (one factor, the *scale*, never below ``floor`` times the
design's and never above it):

* :class:`RateWatch` watches the loop. Each control step in which the fin command, averaged
  over :data:`FIN_TAU_S` (a first-order filter), is within :data:`SATURATED` of the fin limit, or
  the output lags the shaped reference by more than :data:`LAG_S` seconds of the design rate and
  the lag still grows, multiplies the scale by exp(−:data:`DOWN_PER_S` · dt): from 1 to 0.4 in
  about 3 s of trouble. Once the averaged command has stayed below :data:`ROOM` of the limit and
  the output has kept up for :data:`RECOVER_DELAY_S` *while the reference moved* (a straight leg
  shows nothing of what a turn needs), the scale grows back by :data:`RECOVER_PER_S` per second of
  such motion (0.4 to 1 in 120 s of turning): quick to yield, slow to ask again. The average
  tells a fin *held* at its limit (the vehicle needs more than it gives) from one that chatters
  between its limits (a depth loop's limit cycle, sensor noise through a derivative): on the
  shipped survey the tuned PID's stern planes touch a limit 28 % of the time while the depth
  follows.
* :class:`SteadyGainEstimate` learns the steady output per unit fin online: recursive least
  squares with forgetting :data:`FORGETTING` (a memory of :data:`MEMORY_S`) on the first-order
  structure y[m+1] = a y[m] + b δ[m] + c over blocks of :data:`BLOCK_S` (y: the block's mean turn
  rate from the heading, or its mean pitch; δ: the block's mean fin command, clipped to the fin
  limit), whose steady gain b / (1 − a) is the model's turn per unit rudder or pitch per unit stern
  plane. Through the capacity's own rule (:func:`auv_vehicles.capacity.turn_rate_for`,
  :func:`~auv_vehicles.capacity.depth_rate_for`) it gives a rate, clamped to the band
  [``floor``, :data:`BAND_HI`] times the design's. The governor takes it only once it is known:
  :data:`MEMORY_S` of data, a relative standard error below :data:`TRUST_REL_STD`, and the design
  model's sign.

The governor's scale is the smaller of the two. Non-finite inputs are ignored and counted, never
propagated; the same inputs give the same numbers (nothing here is random).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_rnf_controller.base import wrap_angle
from auv_vehicles.capacity import depth_rate_for, turn_rate_for

FIN_TAU_S = 0.5
"""[s] Time constant of the fin command's average that the watch judges."""
SATURATED = 0.9
"""An averaged fin command at this share of the fin limit (or more) is saturated."""
ROOM = 0.7
"""An averaged fin command below this share of the fin limit leaves the fins room."""
LAG_S = 2.0
"""[s] The output lags when it is more than this many seconds of the design rate behind the shaped reference."""
DOWN_PER_S = 0.3
"""[1/s] The scale's exponential decrease per second of saturation or growing lag."""
RECOVER_DELAY_S = 10.0
"""[s] Room on the fins and no lag for this long before the scale grows back."""
RECOVER_PER_S = 0.005
"""[1/s] The scale's linear growth per second once it recovers."""
BLOCK_S = 0.25
"""[s] The estimate's sample: the mean output and fin over this many seconds of control steps."""
MEMORY_S = 120.0
"""[s] The estimate's memory (its forgetting factor's time constant)."""
FORGETTING = 1.0 - BLOCK_S / MEMORY_S
"""The least-squares forgetting factor per block."""
P0 = 1e3
"""The initial parameter covariance (times the unit matrix): a prior that says nothing."""
P_MAX = 1e6
"""A covariance trace above this stops the forgetting (no wind-up while nothing excites the model)."""
TRUST_REL_STD = 0.2
"""The estimate sets the governor only while its steady gain's relative standard error is below this."""
BAND_HI = 2.0
"""The estimated rate is clamped to [floor, BAND_HI] times the design rate."""
LOG_CHANGE = 0.1
"""A scale that moved this much (relative) since the last logged one is logged again."""


class RateWatch:
    """The scale the loop's saturation and lag allow (module docstring), in [``floor``, 1]."""

    def __init__(self, floor: float, fin_limit: float, lag_limit: float, dt: float) -> None:
        if not (0.0 < floor <= 1.0 and fin_limit > 0.0 and lag_limit > 0.0 and dt > 0.0):
            raise ValueError(f"rate watch: floor {floor} in (0, 1], fin limit {fin_limit}, lag {lag_limit} "
                             f"and dt {dt} > 0 required")
        self.floor, self.fin_limit, self.lag_limit, self.dt = floor, fin_limit, lag_limit, dt
        self.alpha = min(1.0, dt / FIN_TAU_S)
        self.fin = 0.0
        self.scale = 1.0
        self.quiet_s = 0.0
        self.last_lag = math.nan
        self.why = "design"
        self.ignored = 0

    def step(self, fin: float, lag: float, moving: bool) -> float:
        """One control step: the fin command [rad] (clipped to the limit), how far the output is behind the shaped
        reference along its motion [rad or m; < 0: ahead] and whether the reference moves. Returns the scale."""
        if not (math.isfinite(fin) and math.isfinite(lag)):
            self.ignored += 1
            return self.scale
        self.fin += self.alpha * (min(max(fin, -self.fin_limit), self.fin_limit) - self.fin)
        saturated = abs(self.fin) >= SATURATED * self.fin_limit
        lagging = lag > self.lag_limit and lag >= self.last_lag
        self.last_lag = lag
        if saturated or lagging:
            self.scale = max(self.floor, self.scale * math.exp(-DOWN_PER_S * self.dt))
            self.quiet_s = 0.0
            self.why = "fin saturated" if saturated else "output lags the shaped reference"
            return self.scale
        room = abs(self.fin) < ROOM * self.fin_limit and lag <= self.lag_limit
        if not room:
            self.quiet_s = 0.0
        elif moving:
            self.quiet_s += self.dt
        if moving and self.quiet_s >= RECOVER_DELAY_S and self.scale < 1.0:
            self.scale = min(1.0, self.scale + RECOVER_PER_S * self.dt)
            self.why = "fins have room: recovering"
        return self.scale


class FirstOrderRls:
    """Recursive least squares with forgetting on y[m+1] = a y[m] + b u[m] + c (θ = [a, b, c])."""

    def __init__(self, forgetting: float = FORGETTING, p0: float = P0) -> None:
        if not 0.0 < forgetting <= 1.0:
            raise ValueError(f"forgetting factor must be in (0, 1], got {forgetting}")
        self.lam = forgetting
        self.theta = np.zeros(3)
        self.P = np.eye(3) * p0
        self.sigma2 = 0.0
        self.weight = 0.0
        self.n = 0
        self.ignored = 0

    def update(self, y: float, u: float, y_next: float) -> bool:
        """One sample; a non-finite one, or one so large that the update would overflow, is ignored and
        counted (False), the estimate left as it was."""
        if not (math.isfinite(y) and math.isfinite(u) and math.isfinite(y_next)):
            self.ignored += 1
            return False
        phi = np.array([y, u, 1.0])
        weight = self.lam * self.weight + 1.0
        with np.errstate(over="ignore", invalid="ignore"):
            theta, P, after = self._updated(phi, y_next)
            sigma2 = self.sigma2 + (np.float64(after) ** 2 - self.sigma2) / weight
        if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(P)) and np.isfinite(sigma2)):
            self.ignored += 1
            return False
        self.theta, self.P, self.sigma2, self.weight = theta, P, float(sigma2), weight
        self.n += 1
        return True

    def _updated(self, phi: np.ndarray, y_next: float) -> tuple[np.ndarray, np.ndarray, float]:
        """θ and P after the sample (φ, y_next), and its residual after the update."""
        Pphi = self.P @ phi
        gain = Pphi / (self.lam + float(phi @ Pphi))
        theta = self.theta + gain * (y_next - float(phi @ self.theta))
        lam = self.lam if float(np.trace(self.P)) < P_MAX else 1.0
        P = (self.P - np.outer(gain, Pphi)) / lam
        return theta, 0.5 * (P + P.T), y_next - float(phi @ theta)

    def steady_gain(self) -> tuple[float, float]:
        """b / (1 − a) and its relative standard error (delta method on σ² P); NaN before a sample."""
        a, b, _ = self.theta
        if self.n == 0 or a == 1.0:
            return math.nan, math.nan
        g = b / (1.0 - a)
        jac = np.array([b / (1.0 - a) ** 2, 1.0 / (1.0 - a), 0.0])
        var = self.sigma2 * float(jac @ self.P @ jac)
        rel = math.sqrt(max(var, 0.0)) / abs(g) if g != 0.0 else math.inf
        return float(g), rel


class SteadyGainEstimate:
    """The channel's steady output per unit fin from its blocks (module docstring)."""

    def __init__(self, dt: float, fin_limit: float, forgetting: float = FORGETTING) -> None:
        self.steps = max(1, round(BLOCK_S / dt))
        self.fin_limit = fin_limit
        self.rls = FirstOrderRls(forgetting)
        self.sums = [0.0, 0.0]
        self.count = 0
        self.previous: tuple[float, float] | None = None
        self.ignored = 0

    def add(self, y: float, fin: float) -> None:
        """One control step's output sample (turn rate [rad/s] or pitch [rad]) and fin command [rad]."""
        if not (math.isfinite(y) and math.isfinite(fin)):
            self.ignored += 1
            self.sums, self.count, self.previous = [0.0, 0.0], 0, None
            return
        self.sums[0] += y
        self.sums[1] += min(max(fin, -self.fin_limit), self.fin_limit)
        self.count += 1
        if self.count < self.steps:
            return
        block = (self.sums[0] / self.count, self.sums[1] / self.count)
        if self.previous is not None:
            self.rls.update(self.previous[0], self.previous[1], block[0])
        self.previous, self.sums, self.count = block, [0.0, 0.0], 0

    @property
    def memory_full(self) -> bool:
        """The estimate has seen a whole memory of blocks."""
        return self.rls.n * BLOCK_S >= MEMORY_S


@dataclass
class ChannelRates:
    """What turns a channel's steady gain into its governor rate: the design's gain and rate, the fin
    limit and the forward speed (depth)."""

    channel: str
    design_gain: float
    design_rate: float
    fin_limit: float
    u0: float

    def rate(self, gain: float) -> float:
        """The rate the capacity's rule gives for steady gain ``gain``."""
        if self.channel == "yaw":
            return turn_rate_for(gain, self.fin_limit)
        return depth_rate_for(gain, self.fin_limit, self.u0)


class RateAdaptation:
    """One shaped channel's adapting limits: :class:`RateWatch` and :class:`SteadyGainEstimate`,
    the governor's scale the smaller of theirs, bounded to [``floor``, 1]."""

    def __init__(self, rates: ChannelRates, dt: float, floor: float, use_estimate: bool) -> None:
        self.rates, self.dt, self.floor, self.use_estimate = rates, dt, floor, use_estimate
        self.watch = RateWatch(floor, rates.fin_limit, LAG_S * rates.design_rate, dt)
        self.estimate = SteadyGainEstimate(dt, rates.fin_limit)
        self.angular = rates.channel == "yaw"
        self.last_output = math.nan
        self.scale = 1.0
        self.logged = 1.0
        self.why = "design"
        self.est_rate = math.nan
        self.est_used = False

    def step(self, shaped: float, output: float, fin: float, direction: float, model_output: float) -> float:
        """One control step: the shaped reference and the measured output (absolute), the fin command
        [rad], the governor's direction of motion (its velocity; 0 at rest) and the estimate's
        output (the heading [rad] on yaw, the pitch [rad] on depth). Returns the governor's scale."""
        e = shaped - output if math.isfinite(shaped) and math.isfinite(output) else math.nan
        if self.angular and math.isfinite(e):
            e = wrap_angle(e)
        lag = abs(e) if direction == 0.0 else math.copysign(1.0, direction) * e
        watch = self.watch.step(fin, lag, direction != 0.0)
        self.estimate.add(self._model_sample(model_output), fin)
        est = self._estimated_scale()
        self.scale = min(watch, est)
        self.why = self.watch.why if watch <= est else "estimate"
        return self.scale

    def _model_sample(self, value: float) -> float:
        """The estimate's output sample: on yaw the turn rate from consecutive headings, on depth the pitch."""
        if not self.angular:
            return value
        both = math.isfinite(value) and math.isfinite(self.last_output)
        rate = wrap_angle(value - self.last_output) / self.dt if both else math.nan
        self.last_output = value
        return rate

    def _estimated_scale(self) -> float:
        """The estimate's share of the design rate in [floor, 1], or 1 while it is not yet trusted."""
        g, rel = self.estimate.rls.steady_gain()
        design = self.rates.design_rate
        self.est_rate = min(max(self.rates.rate(g), self.floor * design), BAND_HI * design) if math.isfinite(g) \
            else math.nan
        self.est_used = (self.use_estimate and self.estimate.memory_full and rel < TRUST_REL_STD
                         and g * self.rates.design_gain > 0.0)
        return min(1.0, self.est_rate / design) if self.est_used else 1.0

    def changed(self) -> bool:
        """The scale moved by :data:`LOG_CHANGE` (relative) since it was last reported (then noted)."""
        if abs(self.scale - self.logged) < LOG_CHANGE * self.logged:
            return False
        self.logged = self.scale
        return True

    def status(self) -> dict[str, float | str]:
        """The adaptation's controller/status values (SI; the rate in rad/s or m/s)."""
        g, rel = self.estimate.rls.steady_gain()
        return {"governor_rate": self.rates.design_rate * self.scale, "governor_scale": self.scale,
                "governor_watch": self.watch.scale, "governor_why": self.why,
                "estimate_gain": g, "estimate_rel_std": rel, "estimate_rate": self.est_rate,
                "estimate_used": float(self.est_used),
                "adapt_ignored": float(self.watch.ignored + self.estimate.ignored + self.estimate.rls.ignored)}
