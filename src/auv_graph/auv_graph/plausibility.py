"""Plausibility gates: what a vehicle's measurements, references and fin commands can be.

Finite is not plausible enough: a yaw of 1e30 rad is finite, and drives any controller to
full rudder. A gate here rejects

* a value outside its **range** (:func:`bounds`: attitude angles by their definition,
  depth from the surface to the deepest rated AUVs, fins by the vehicle's servo limit, the
  gyro's pitch and yaw rates by ``RATE_MARGIN`` × the vehicle's fastest pitch and turn, plus
  ``NOISE_SIGMAS`` × its noise and bias);
* a value that moved further since the last accepted one than the vehicle can move it
  (**rate**): ``RATE_MARGIN`` × the quantity's rate bound × the time between the two
  stamps, plus ``NOISE_SIGMAS`` × √2 × its sensor-noise standard deviation. The rate
  bounds come from the vehicle's parameters (:func:`rate_bounds`). Headings are compared
  on the circle, so a driver that wraps its yaw to [−π, π) passes;
* a **stamp** in the future or older than the caller's timeout, and a **frame id** other
  than the contract's (the caller checks those: :func:`stamp_problem`).

The caller counts and reports a rejection and never uses the value. A gate never locks a
loop out: the rate allowance grows with the time since the last accepted value, and
:meth:`Gate.reset` (after a measurement timeout) takes the next in-range value as new.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from auv_graph.schema import number
from auv_vehicles.capacity import FIN_SHARE, capacity
from auv_vehicles.params import VehicleParams

RATE_MARGIN = 4.0
"""Factor on a rate bound: the bounds are the vehicle's own (full fins, no current), and a
current or a wave can add to them; garbage is off by orders of magnitude."""
NOISE_SIGMAS = 6.0
"""Sensor-noise standard deviations a step may add to a measurement's change."""
FIN_MARGIN = 0.2
"""Share of the fin angle limit a measured fin may read beyond it (sensor offset, noise)."""
COMMAND_FACTOR = 2.0
"""A fin command beyond this many times the angle limit is no controller's (the servo
saturates the ones within it, as it would on the vehicle)."""
YAW_RANGE = 200.0 * math.pi
"""Largest |yaw| [rad] a measurement may report: a simulator's unwrapped heading after a
hundred turns (a driver reports [−π, π))."""
DEPTH_RANGE = (-100.0, 6000.0)
"""Depth [m, down +]: 100 m above the run's datum (the paper's depths are deviations from
an operating depth) to the deepest rated AUVs."""
STAMP_SKEW_S = 0.1
"""Most a realtime stamp may lie ahead of the receiver's clock (clocks of two machines)."""
LOCKSTEP_LEAD_STEPS = 100
"""Lockstep (sim time, no common clock): most control steps a stamp may lie beyond the
newest one answered (the plant steps one at a time; a missed step skips one)."""
MEASURED = ("roll", "pitch", "yaw", "depth", "rudder", "stern")
NOISE_KEYS = {"yaw": "noise_yaw", "pitch": "noise_pitch", "depth": "noise_depth",
              "rudder": "noise_fins", "stern": "noise_fins"}
"""The disturbance section's sensor-noise entry of each measured quantity."""
_NOISE = number(0.0, "sensor noise standard deviation (SI)", lo=0.0)
"""Checked here too: a driver's graph may have no plant package to check the disturbance section."""


@dataclass(frozen=True)
class Bound:
    """Range [lo, hi], rate bound [unit/s] (inf: none) and noise std of one quantity."""

    lo: float
    hi: float
    rate: float = math.inf
    noise: float = 0.0
    angular: bool = False

    def allowed_change(self, dt: float) -> float:
        return RATE_MARGIN * self.rate * max(dt, 0.0) + NOISE_SIGMAS * math.sqrt(2.0) * self.noise


def rate_bounds(p: VehicleParams) -> dict[str, float]:
    """Fastest yaw, pitch, depth and fin rates of the vehicle on its own [rad/s, m/s].

    Yaw: the steady turn rate on full rudder (:func:`auv_vehicles.capacity.capacity` gives
    it on the share ``FIN_SHARE``). Pitch: full stern planes against the pitch damping,
    |M_δ| δ_max / |M_q| (the restoring moment only slows it). Depth: the forward speed u₀
    (ż = −u₀ sin θ at most). Fins: the servo's rate limit.
    """
    fins = p.fins
    return {"yaw": capacity(p).turn_rate / FIN_SHARE,
            "pitch": abs(p["M_delta"]) * fins.max_angle / abs(p["M_q"]),
            "depth": abs(p["u0"]), "rudder": fins.max_rate, "stern": fins.max_rate}


def bounds(p: VehicleParams, disturbance: Mapping | None = None) -> dict[str, Bound]:
    """The gate's bound of every measured quantity, for vehicle ``p`` and the sensor noise of
    a disturbance section (``noise_yaw`` … ``noise_fins``; none: noise-free)."""
    rates, noise = rate_bounds(p), dict(disturbance or {})
    sigma = {k: _NOISE.check(noise.get(key, 0.0), f"disturbance.{key}") for k, key in NOISE_KEYS.items()}
    fin = p.fins.max_angle * (1.0 + FIN_MARGIN)
    gyro = NOISE_SIGMAS * (_NOISE.check(noise.get("noise_gyro", 0.0), "disturbance.noise_gyro")
                           + _NOISE.check(noise.get("gyro_bias", 0.0), "disturbance.gyro_bias"))
    return {"roll": Bound(-math.pi, math.pi),
            **{f"{axis}_rate": Bound(-RATE_MARGIN * rates[axis] - gyro, RATE_MARGIN * rates[axis] + gyro)
               for axis in ("pitch", "yaw")},
            "pitch": Bound(-math.pi / 2, math.pi / 2, rates["pitch"], sigma["pitch"]),
            "yaw": Bound(-YAW_RANGE, YAW_RANGE, rates["yaw"], sigma["yaw"], angular=True),
            "depth": Bound(*DEPTH_RANGE, rates["depth"], sigma["depth"]),
            **{f: Bound(-fin - NOISE_SIGMAS * sigma[f], fin + NOISE_SIGMAS * sigma[f], rates[f], sigma[f])
               for f in ("rudder", "stern")}}


def _change(b: Bound, value: float, previous: float) -> float:
    d = value - previous
    return (d + math.pi) % (2.0 * math.pi) - math.pi if b.angular else d


class Gate:
    """Range and rate checks of named values against the last accepted ones."""

    def __init__(self, limits: Mapping[str, Bound]) -> None:
        self.limits = dict(limits)
        self.last: dict[str, tuple[int, float]] = {}

    def problem(self, stamp_ns: int, values: Mapping[str, float]) -> str | None:
        """Why the values stamped ``stamp_ns`` are implausible (the first reason), or None."""
        for name, v in values.items():
            b = self.limits[name]
            if not math.isfinite(v):
                return f"{name} = {v} is not finite"
            if not b.lo <= v <= b.hi:
                return f"{name} = {v:.6g} outside its range [{b.lo:.6g}, {b.hi:.6g}]"
            prev = self.last.get(name)
            if prev is None or math.isinf(b.rate):
                continue
            dt = (stamp_ns - prev[0]) * 1e-9
            change, allowed = _change(b, v, prev[1]), b.allowed_change(dt)
            if abs(change) > allowed:
                return (f"{name} moved {change:+.6g} in {dt:.3g} s, more than the vehicle can "
                        f"({allowed:.6g})")
        return None

    def accept(self, stamp_ns: int, values: Mapping[str, float]) -> None:
        for name, v in values.items():
            self.last[name] = (stamp_ns, v)

    def reset(self) -> None:
        """Forget the accepted values: the next in-range ones are taken as they come."""
        self.last.clear()


def command_problem(max_angle: float, fins: tuple[float, float]) -> str | None:
    """Why a fin command (rudder, stern) [rad] is no controller's, for fins that travel
    ±``max_angle`` [rad], or None."""
    limit = COMMAND_FACTOR * max_angle
    for name, v in zip(("rudder", "stern"), fins, strict=True):
        if not math.isfinite(v):
            return f"{name} command {v} is not finite"
        if abs(v) > limit:
            return f"{name} command {v:.6g} rad beyond {COMMAND_FACTOR:g} x the fin limit ({limit:.4g} rad)"
    return None


def stamp_problem(stamp_ns: int, clock_ns: int | None, max_age_s: float, newest_ns: int | None,
                  dt_ns: int) -> str | None:
    """Why a stamp is implausible, or None.

    Realtime (``clock_ns`` the receiver's clock): ahead of it by more than ``STAMP_SKEW_S``,
    or older than ``max_age_s``. Lockstep (``clock_ns`` None: sim time, no common clock):
    more than ``LOCKSTEP_LEAD_STEPS`` steps beyond ``newest_ns`` (the newest stamp answered;
    None: the run's start, 0).
    """
    if clock_ns is not None:
        ahead = (stamp_ns - clock_ns) * 1e-9
        if ahead > STAMP_SKEW_S:
            return f"stamp {ahead:.3f} s in the future"
        if -ahead > max_age_s:
            return f"stamp {-ahead:.3f} s old (more than {max_age_s:g} s)"
        return None
    lead = (stamp_ns - (newest_ns or 0)) / dt_ns
    if lead > LOCKSTEP_LEAD_STEPS:
        return f"stamp {lead:.0f} steps beyond the newest answered (at most {LOCKSTEP_LEAD_STEPS})"
    return None
