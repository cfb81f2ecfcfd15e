"""Time series of one control channel, rebuilt from a bag of the graph's topics.

Rows are the control steps: a row is kept for every stamp at which the bag holds the
measurement, the reference and the command (lockstep bags hold all three for every
step). Where ``sim/true_state`` is recorded, the output scored (``y_true``), the fin angle
and the linear-range flag are the noise-free ones, exactly what the offline loop
records; a bag without it (a real vehicle's) is scored on the measured output, and its
metrics say so (``scored_output``). Metrics are then
:func:`auv_graph.metrics.compute_metrics`, the same code as offline.

A bag that lacks samples of steps the run went through (a recorder that lost messages, a
chunk lost to corruption) is no record of the run: :class:`Record` counts what is missing,
and such a run is reported as an ``incomplete record (N samples missing)``, never as a
run that diverged, and gets no metrics (its numbers would be the lost data's, not the run's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auv_bag import losses, reindex
from auv_bag.metadata import BagMetadata
from auv_bag.reader import bag_metadata, iter_decoded
from auv_experiments.scenario import Scenario
from auv_graph.contract import TRUE_STATE_NAMES, absolute_reference, grid_index, step_ns, true_output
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
    return _series(_columns(bag, channel, ns, status_prefix, shaped), shaped)


def read_run(bag: str | Path, scn: Scenario, ns: str = "/auv", status_prefix: str = "",
             shaped: bool = False) -> tuple[dict[str, np.ndarray], Record]:
    """:func:`series_from_bag` of ``scn``'s channel, and how complete the bag's record of the run is."""
    cols = _columns(bag, scn.channel, ns, status_prefix, shaped)
    return _series(cols, shaped), _record(cols, shaped, scn, bag_metadata(bag))


def _columns(bag: str | Path, channel: str, ns: str, status_prefix: str,
             shaped: bool) -> dict[str, dict[int, float]]:
    """Each value the series is built from, by stamp [ns]."""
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
    return cols


def _needed(cols: dict[str, dict[int, float]], shaped: bool) -> dict[str, dict[int, float]]:
    """The columns every row needs a value of: measured output, reference, command, fin, scored output."""
    needed = {"y": cols["y"], "ref": cols["ref"], "u": cols["u"], "fin": cols["fin_true"] or cols["fin_meas"],
              "truth": cols["y_true"] or cols["y"]}
    return needed | ({"shaped": cols["shaped"]} if shaped else {})


def _series(cols: dict[str, dict[int, float]], shaped: bool) -> dict[str, np.ndarray]:
    needed = _needed(cols, shaped)
    fin, truth = needed["fin"], needed["truth"]
    stamps = sorted(set.intersection(*(set(c) for c in needed.values())))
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


@dataclass(frozen=True)
class Record:
    """How much of a run a bag holds: the control steps the plant's measurements span
    (first to last), the steps the scenario has, and per column of the series the steps in
    that span without their sample. ``closed`` says the recorder finished the bag itself
    and lost nothing it could count (its counts in metadata.yaml, none from reindex)."""

    first: int
    steps: int
    expected: int
    missing: dict[str, int]
    closed: bool

    @property
    def missing_samples(self) -> int:
        return sum(self.missing.values())

    @property
    def incomplete(self) -> str:
        """Why the bag is no record of the run ("" when it is one): samples missing, or a
        recording that ends before the run's last step with no recorder to vouch for it."""
        if self.missing_samples:
            return f"incomplete record ({self.missing_samples} samples missing)"
        if self.steps < self.expected and not self.closed:
            return f"incomplete record (the recording ends at step {self.first + self.steps} of {self.expected})"
        return ""

    @property
    def stopped_early(self) -> bool:
        """A complete record of a run that ended before its last step: the plant stopped it (diverged)."""
        return not self.incomplete and self.steps < self.expected


def _record(cols: dict[str, dict[int, float]], shaped: bool, scn: Scenario,
            meta: BagMetadata) -> Record:
    dt_ns = step_ns(scn.control_dt)
    measured = {grid_index(s, dt_ns) for s in set(cols["y"]) | set(cols["y_true"])}
    first, last = (min(measured), max(measured)) if measured else (0, -1)
    span = range(first, last + 1)
    missing = {}
    for name, col in _needed(cols, shaped).items():
        have = {grid_index(s, dt_ns) for s in col}
        missing[name] = sum(k not in have for k in span)
    counted = losses.recorded_losses(meta)
    closed = counted is not None and not any(counted.values()) and reindex.LOST_KEY not in meta.custom_data
    return Record(first, len(span), scn.steps, {k: v for k, v in missing.items() if v}, closed)


def track_from_bag(bag: str | Path, ns: str = "/auv") -> dict[float, tuple[float, float]]:
    """(north, east) [m] of ``state/depth`` by stamp [s]: the track over ground."""
    return {_stamp(msg) * 1e-9: (float(msg.point.x), float(msg.point.y))
            for _, msg in iter_decoded(bag, [_topic(ns, "state/depth")])}


def metrics_from_bag(bag: str | Path, scn: Scenario, ns: str = "/auv") -> dict:
    """The offline metrics of a recorded run, with the scenario's settle time and fin limit."""
    series, record = read_run(bag, scn, ns)
    return metrics_from_series(series, scn, record)


def metrics_from_series(s: dict[str, np.ndarray], scn: Scenario, record: Record) -> dict:
    """:func:`metrics_from_bag` of series already read (the times are put back on the grid).

    A run whose bag is no complete record of it gets no metrics, only what is missing: its
    ``record`` says ``incomplete record (N samples missing)``, and it is neither stable nor
    diverged. A complete record that ends early is a diverged run (the plant stops there).
    """
    scored = "true" if "y_true" in s else "measured"
    if record.incomplete:
        return {"record": record.incomplete, "missing_samples": record.missing_samples, "missing": record.missing,
                "diverged": False, "stable": None, "tracking": None, "rmse": None, "rmse_measured": None,
                "samples": int(s["t"].size), "scored_output": scored}
    s = dict(s)
    if s["t"].size:
        k = np.round(s["t"] / scn.control_dt).astype(np.int64)
        s["t"] = k * scn.control_dt
    nn = s["nn_pred_err"] if np.any(np.isfinite(s["nn_pred_err"])) else None
    met = compute_metrics(scn.channel, s["t"], s["ref"], s.get("y_true", s["y"]), s["u"], s["fin"],
                          scn.vehicle_params().fins.max_angle, scn.settle_time, record.stopped_early, nn,
                          y_measured=s["y"], in_range=s["in_range"] > 0.5,
                          shaped=absolute_reference(scn.reference))
    return {**met, "diverged": record.stopped_early, "scored_output": scored, "record": "complete",
            "missing_samples": 0}
