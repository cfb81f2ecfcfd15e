"""Run metrics (DESIGN.md §7), measured after a settling time, from time series alone.

The same function serves the offline loop, the node graph and bags, so a metric means
the same thing wherever it is computed.
"""

from __future__ import annotations

import math

import numpy as np

# A run whose error exceeds this is not "tracking" whatever its RMSE says [rad or m].
UNSTABLE_ERROR = {"rudder": math.radians(45), "yaw": math.pi / 2, "pitch": math.radians(45), "depth": 50.0}


def tracking_error(channel: str, ref: np.ndarray, y: np.ndarray) -> np.ndarray:
    """ref − y, wrapped to [−π, π) for yaw."""
    e = np.asarray(ref, float) - np.asarray(y, float)
    return (e + np.pi) % (2 * np.pi) - np.pi if channel == "yaw" else e


def _step_metrics(t: np.ndarray, ref: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Overshoot [%] and 2 % settling time for a single-step reference, else empty."""
    levels = np.unique(np.round(ref, 12))
    if levels.size != 2:
        return {}
    r0, r1 = ref[0], ref[-1]
    span = r1 - r0
    if span == 0:
        return {}
    k0 = int(np.argmax(ref != r0))
    after = (y[k0:] - r0) / span
    overshoot = max(0.0, float(after.max() - 1.0) * 100.0)
    outside = np.nonzero(np.abs(after - 1.0) > 0.02)[0]
    settle = float(t[k0 + outside[-1]] - t[k0]) if outside.size else 0.0
    return {"overshoot_pct": overshoot, "settling_time": settle}


def compute_metrics(channel: str, t, ref, y, u, fin, u_max: float, settle_time: float,
                    diverged: bool = False, nn_pred_err=None) -> dict[str, float | bool]:
    """rmse, iae, max_abs_error, effort ∫u², fin-rate RMS, saturation fraction, stable, NN RMSE."""
    t, ref, y, u, fin = (np.asarray(a, float) for a in (t, ref, y, u, fin))
    e = tracking_error(channel, ref, y)
    keep = t >= settle_time
    if keep.sum() < 2:
        keep = np.ones_like(t, bool)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    ek = e[keep]
    # A diverged run stops early, so its error over the samples it has would flatter it.
    finite = bool(np.all(np.isfinite(ek))) and not diverged
    fin_rate = np.diff(fin[keep]) / dt if dt > 0 else np.zeros(1)
    out: dict[str, float | bool] = {
        "rmse": float(np.sqrt(np.mean(ek**2))) if finite else math.inf,
        "iae": float(np.sum(np.abs(ek)) * dt),
        "max_abs_error": float(np.max(np.abs(ek))) if finite else math.inf,
        "control_effort": float(np.sum(u[keep] ** 2) * dt),
        "fin_rate_rms": float(np.sqrt(np.mean(fin_rate**2))) if fin_rate.size else 0.0,
        "saturation_fraction": float(np.mean(np.abs(fin[keep]) >= 0.999 * u_max)),
        "samples": int(keep.sum()),
        "duration": float(t[-1] - t[0]) if t.size else 0.0,
    }
    out["stable"] = bool(not diverged and finite and out["max_abs_error"] < UNSTABLE_ERROR[channel])
    if nn_pred_err is not None:
        p = np.asarray(nn_pred_err, float)[keep]
        p = p[np.isfinite(p)]
        out["nn_pred_rmse"] = float(np.sqrt(np.mean(p**2))) if p.size else math.nan
    out.update(_step_metrics(t, ref, y))
    return out
