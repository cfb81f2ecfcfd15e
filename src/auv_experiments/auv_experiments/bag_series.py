"""Time series of one control channel, rebuilt from a bag of the graph's topics.

Rows are the control steps: a row is kept for every stamp at which the bag holds the
measurement, the reference and the command (lockstep bags hold all three for every
step). Where ``sim/true_state`` is recorded, the output scored (``y_true``), the fin angle
and the linear-range flag are the noise-free ones, exactly what the offline loop
records; a bag without it (a real vehicle's) is scored on the measured output, and its
metrics say so (``scored_output``). Metrics are then
:func:`auv_graph.metrics.compute_metrics`, the same code as offline.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from auv_bag.reader import iter_decoded
from auv_experiments.scenario import Scenario
from auv_graph.contract import TRUE_STATE_NAMES, true_output
from auv_graph.metrics import compute_metrics, in_linear_range

_FIN_AXIS = {"rudder": "x", "yaw": "x", "pitch": "y", "depth": "y"}
_TRUE_FIN = {"rudder": "rudder", "yaw": "rudder", "pitch": "stern", "depth": "stern"}


def _stamp(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _topic(ns: str, name: str) -> str:
    return f"{ns.rstrip('/')}/{name}" if ns else f"/{name}"


def _output(channel: str, topic: str, msg, ns: str) -> float | None:
    if channel == "depth" and topic == _topic(ns, "state/depth"):
        return float(msg.point.z)
    if channel == "rudder" and topic == _topic(ns, "state/fins"):
        return float(msg.vector.x)
    if topic == _topic(ns, "state/attitude") and channel in ("yaw", "pitch"):
        return float(msg.vector.z if channel == "yaw" else msg.vector.y)
    return None


def _status_value(msg, key: str) -> float:
    for status in msg.status:
        for kv in status.values:
            if kv.key == key:
                try:
                    return float(kv.value)
                except ValueError:
                    return math.nan
    return math.nan


def series_from_bag(bag: str | Path, channel: str, ns: str = "/auv", status_prefix: str = "",
                    shaped: bool = False) -> dict[str, np.ndarray]:
    """t, ref, y, in_range, u, fin, nn_pred_err and (with sim/true_state) y_true per control step.

    ``status_prefix`` is the channel's prefix in a vehicle-mode status (``"yaw."``). A
    ``shaped`` (absolute) reference's ``ref`` is the governor's, from the status, and
    ``ref_cmd`` the commanded setpoint from the reference topic, as offline.
    """
    cols: dict[str, dict[int, float]] = {k: {} for k in ("ref", "y", "u", "fin_meas", "fin_true", "nn",
                                                            "y_true", "in_range", "shaped")}
    ref_topic, cmd_topic = _topic(ns, f"reference/{channel}"), _topic(ns, "cmd/fins")
    axis = _FIN_AXIS[channel]
    for raw, msg in iter_decoded(bag):
        topic = raw.topic
        if topic == ref_topic:
            cols["ref"][_stamp(msg)] = float(msg.point.x)
        elif topic == cmd_topic:
            cols["u"][_stamp(msg)] = float(getattr(msg.vector, axis))
        elif topic == _topic(ns, "sim/true_state"):
            x = [float(msg.position[list(msg.name).index(n)]) for n in TRUE_STATE_NAMES]
            stamp = _stamp(msg)
            cols["fin_true"][stamp] = x[TRUE_STATE_NAMES.index(_TRUE_FIN[channel])]
            cols["y_true"][stamp] = true_output(channel, x)
            cols["in_range"][stamp] = float(in_linear_range(channel, x))
        elif topic == _topic(ns, "controller/status"):
            cols["nn"][_stamp(msg)] = _status_value(msg, f"{status_prefix}nn_pred_err")
            if shaped:
                cols["shaped"][_stamp(msg)] = _status_value(msg, f"{status_prefix}ref")
        else:
            if topic == _topic(ns, "state/fins"):
                cols["fin_meas"][_stamp(msg)] = float(getattr(msg.vector, axis))
            y = _output(channel, topic, msg, ns)
            if y is not None:
                cols["y"][_stamp(msg)] = y
    fin = cols["fin_true"] or cols["fin_meas"]
    truth = cols["y_true"] or cols["y"]
    stamps = sorted(set(cols["y"]) & set(cols["ref"]) & set(cols["u"]) & set(fin) & set(truth)
                    & (set(cols["shaped"]) if shaped else set(cols["y"])))
    out = {
        "t": np.array([s * 1e-9 for s in stamps]),
        "ref": np.array([(cols["shaped"] if shaped else cols["ref"])[s] for s in stamps]),
        "y": np.array([cols["y"][s] for s in stamps]),
        "in_range": np.array([cols["in_range"].get(s, 1.0) for s in stamps]),
        "u": np.array([cols["u"][s] for s in stamps]),
        "fin": np.array([fin[s] for s in stamps]),
        "nn_pred_err": np.array([cols["nn"].get(s, math.nan) for s in stamps]),
    }
    if cols["y_true"]:
        out["y_true"] = np.array([truth[s] for s in stamps])
    if shaped:
        out["ref_cmd"] = np.array([cols["ref"][s] for s in stamps])
    return out


def track_from_bag(bag: str | Path, ns: str = "/auv") -> dict[float, tuple[float, float]]:
    """(north, east) [m] of ``state/depth`` by stamp [s]: the track over ground."""
    return {_stamp(msg) * 1e-9: (float(msg.point.x), float(msg.point.y))
            for _, msg in iter_decoded(bag, [_topic(ns, "state/depth")])}


def metrics_from_bag(bag: str | Path, scn: Scenario, ns: str = "/auv") -> dict:
    """The offline metrics of a recorded run, with the scenario's settle time and fin limit."""
    return metrics_from_series(series_from_bag(bag, scn.channel, ns), scn)


def metrics_from_series(s: dict[str, np.ndarray], scn: Scenario) -> dict:
    """:func:`metrics_from_bag` of series already read (the times are put back on the grid)."""
    s = dict(s)
    if s["t"].size:
        k = np.round(s["t"] / scn.control_dt).astype(np.int64)
        s["t"] = k * scn.control_dt
    nn = s["nn_pred_err"] if np.any(np.isfinite(s["nn_pred_err"])) else None
    diverged = s["t"].size < scn.steps
    scored = "true" if "y_true" in s else "measured"
    met = compute_metrics(scn.channel, s["t"], s["ref"], s.get("y_true", s["y"]), s["u"], s["fin"],
                          scn.vehicle_params().fins.max_angle, scn.settle_time, diverged, nn,
                          y_measured=s["y"], in_range=s["in_range"] > 0.5)
    return {**met, "scored_output": scored}
