"""Run metrics (DESIGN.md §7), measured after a settling time, from time series alone.

The same function serves the offline loop, the node graph and bags, so a metric means
the same thing wherever it is computed.
"""

from __future__ import annotations

import math

import numpy as np

STABILITY_FLOOR = {"rudder": math.radians(1.0), "yaw": math.radians(2.0), "pitch": math.radians(1.0),
                   "depth": 0.5}
"""The error floor of the stability and tracking tests per channel [rad or m]: what noise,
disturbances and a constant reference may leave however well a loop works."""
STABLE_MULTIPLE = 2.0
"""Stable: after the settling time |e| never exceeds this many reference amplitudes plus the floor."""
TRACKING_FRACTION = 0.2
"""Tracking: the RMSE is at most this fraction of the reference's RMS deviation plus the floor."""
SHAPED_MULTIPLE = 5.0
"""Tracking a shaped (absolute) reference: every error after the settling time within this many
floors (10° of heading, 2.5 m of depth). The governor shaped it within the vehicle's rates, so a
loop that follows it stays near it whatever the mission's span; a fraction of that span (a
survey's 180° turns) would call a loop 90° behind its turns tracking."""
SATURATED_GROWTH = 0.5
"""Saturation-driven growth: the fins saturated over more than this fraction of the last third."""
LINEAR_RANGE = {"v": 1.0, "r": math.radians(20.0), "q": math.radians(20.0), "theta": math.radians(30.0)}
"""The linear models' range (|v| m/s, |r|, |q| rad/s, |θ| rad): past it small-angle and
constant-speed assumptions fail (sin θ off by 5 % at 30°), so a run that goes there says
nothing about the real vehicle. True-state order [v, r, ψ, q, θ, z, δr, δs]."""
_RANGE_INDEX = {"yaw": ((0, "v"), (1, "r")), "pitch": ((3, "q"), (4, "theta")), "depth": ((3, "q"), (4, "theta")),
                "rudder": ()}


def in_linear_range(channel: str, true_state) -> bool:
    """Whether the plane a channel controls is inside :data:`LINEAR_RANGE` at a true state."""
    return all(abs(true_state[i]) <= LINEAR_RANGE[name] for i, name in _RANGE_INDEX[channel])


def tracking_error(channel: str, ref: np.ndarray, y: np.ndarray) -> np.ndarray:
    """ref − y, wrapped to [−π, π) for yaw."""
    e = np.asarray(ref, float) - np.asarray(y, float)
    return (e + np.pi) % (2 * np.pi) - np.pi if channel == "yaw" else e


def step_response(t: np.ndarray, ref: np.ndarray, y: np.ndarray, band: float = 0.02,
                  angular: bool = False) -> dict[str, float]:
    """Overshoot [%] and settling time [s] of the response ``y`` to a reference with one step
    (two levels), else empty.

    Overshoot: how far ``y`` goes past the new level, in % of the step; settling time: from
    the step to the last sample outside ``band`` × the step around the new level (0 if none;
    NaN if the last sample is outside: not settled). ``angular`` (headings): the step is
    the turn to the new heading that the (unwrapped) response ends nearest, so a 180° step is
    measured on the side the vehicle turned, and a driver's wrapped yaw reads the same.
    """
    t, ref, y = np.asarray(t, float), np.asarray(ref, float), np.asarray(y, float)
    levels = np.unique(np.round(ref, 12))
    if levels.size != 2:
        return {}
    r0, r1 = ref[0], ref[-1]
    span = (r1 - r0 + np.pi) % (2 * np.pi) - np.pi if angular else r1 - r0
    if span == 0:
        return {}
    k0 = int(np.argmax(ref != r0))
    moved = y[k0:] - r0
    if angular:  # continuous through ±π; the step is the turn (span + 2πn) the response ends nearest
        moved = np.unwrap(moved)
        span = span + 2 * np.pi * np.round((moved[-1] - span) / (2 * np.pi))
    after = moved / span
    overshoot = max(0.0, float(after.max() - 1.0) * 100.0)
    outside = np.nonzero(np.abs(after - 1.0) > band)[0]
    if outside.size and outside[-1] == after.size - 1:
        return {"overshoot_pct": overshoot, "settling_time": math.nan}
    settle = float(t[k0 + outside[-1]] - t[k0]) if outside.size else 0.0
    return {"overshoot_pct": overshoot, "settling_time": settle}


def _rms(a: np.ndarray) -> float:
    """Root mean square of a non-empty array (every caller's is: see :func:`stability`)."""
    return float(np.sqrt(np.mean(a**2)))


def stability(channel: str, ref: np.ndarray, e: np.ndarray, fin: np.ndarray, u_max: float,
              finite: bool, in_range: bool, shaped: bool = False) -> dict[str, bool | float]:
    """``stable`` and ``tracking`` of the samples after the settling time (docs/metrics.md).

    Stable: the run stayed finite and inside the linear range, its error stayed within
    :data:`STABLE_MULTIPLE` reference amplitudes (half the peak-to-peak) plus the floor,
    and the error did not grow over the run while the fins sat at their limit.
    Tracking: stable, and the RMSE is at most :data:`TRACKING_FRACTION` of the
    reference's RMS deviation from its mean plus the floor; for a ``shaped`` reference (a
    mission's, the governor's output), every error within :data:`SHAPED_MULTIPLE` floors
    (``tracking_bound``).
    """
    floor = STABILITY_FLOOR[channel]
    amplitude = 0.5 * float(np.ptp(ref)) if ref.size else 0.0
    bound = STABLE_MULTIPLE * amplitude + floor
    third = max(len(e) // 3, 1)
    saturated_late = float(np.mean(np.abs(fin[-third:]) >= 0.999 * u_max)) if fin.size else 0.0
    growing = saturated_late > SATURATED_GROWTH and _rms(e[-third:]) > _rms(e[:third])
    # Empty e (a run that diverged before its first sample) is never finite: neither the max
    # nor the RMS of an empty array is taken (`and` stops first, and saturated_late is 0).
    bounded = finite and float(np.max(np.abs(e))) <= bound
    stable = bool(bounded and in_range and not growing)
    if shaped:
        tracking_bound = SHAPED_MULTIPLE * floor
        tracking = bool(stable and float(np.max(np.abs(e))) <= tracking_bound)
    else:
        tracking = bool(stable and _rms(e) <= TRACKING_FRACTION * (_rms(ref - np.mean(ref)) + floor))
    return {"stable": stable, "tracking": tracking, "error_bound": bound, "saturated_growth": bool(growing),
            "in_linear_range": bool(in_range), **({"tracking_bound": tracking_bound} if shaped else {})}


def compute_metrics(channel: str, t, ref, y, u, fin, u_max: float, settle_time: float,
                    diverged: bool = False, nn_pred_err=None, y_measured=None,
                    in_range=None, shaped: bool = False) -> dict[str, float | bool]:
    """rmse, iae, max_abs_error, effort ∫u², fin-rate RMS, saturation fraction, stable, tracking, NN RMSE.

    ``y`` is the output scored: the true output where it is known. ``y_measured`` (what
    the controller saw) adds ``rmse_measured`` beside it. ``in_range`` holds, per
    sample, whether the state was inside :data:`LINEAR_RANGE` (None: not known). ``shaped``:
    ``ref`` is a governor's shaping of an absolute setpoint (tracking: :func:`stability`).
    """
    t, ref, y, u, fin = (np.asarray(a, float) for a in (t, ref, y, u, fin))
    e = tracking_error(channel, ref, y)
    keep = t >= settle_time
    if keep.sum() < 2:
        keep = np.ones_like(t, bool)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    ek = e[keep]
    # A diverged run stops early, so its error over the samples it has would flatter it.
    finite = bool(np.all(np.isfinite(ek))) and not diverged
    out: dict[str, float | bool] = {
        "rmse": float(np.sqrt(np.mean(ek**2))) if finite else math.inf,
        "iae": float(np.sum(np.abs(ek)) * dt),
        "max_abs_error": float(np.max(np.abs(ek))) if finite else math.inf,
        "control_effort": float(np.sum(u[keep] ** 2) * dt),
        "fin_rate_rms": _rms(np.diff(fin[keep]) / dt) if dt > 0 else 0.0,
        "saturation_fraction": float(np.mean(np.abs(fin[keep]) >= 0.999 * u_max)),
        "samples": int(keep.sum()),
        "duration": float(t[-1] - t[0]) if t.size else 0.0,
    }
    if y_measured is not None:
        em = tracking_error(channel, ref, y_measured)[keep]
        out["rmse_measured"] = float(np.sqrt(np.mean(em**2))) if finite and np.all(np.isfinite(em)) else math.inf
    ranged = True if in_range is None else bool(np.all(in_range))
    out.update(stability(channel, ref[keep], ek, fin[keep], u_max, finite, ranged, shaped))
    if nn_pred_err is not None:
        p = np.asarray(nn_pred_err, float)[keep]
        p = p[np.isfinite(p)]
        out["nn_pred_rmse"] = float(np.sqrt(np.mean(p**2))) if p.size else math.nan
    out.update(step_response(t, ref, y, angular=channel == "yaw"))
    return out
