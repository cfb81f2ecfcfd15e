"""The record of a run against a vehicle's driver, from the controller's side.

A driver has no simulator to log the run, so the controller keeps it: each step it answered,
the measurement set it was given (``state/*``, as received), the reference it flew to (the
shaped or datum-relative one, in the measurement's frame: ``ref`` of its status) and the
command it sent. At the end it is the same :class:`auv_graph.run_record.RunResult` (or
:class:`~auv_graph.run_record.VehicleResult`) the plant writes, scored on the measured output
(``scored_output: measured``: a driver has no true state), with the same
:func:`auv_graph.run_record.score`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_graph.contract import fin_index
from auv_graph.run_record import SERIES, RunResult, VehicleResult, score
from auv_graph.scenario import Scenario

OUTPUT = {"yaw": ("attitude", 2), "pitch": ("attitude", 1), "depth": ("depth", 2), "rudder": ("fins", 0)}
"""Where each channel's output is in the measurement parts (attitude: roll, pitch, yaw; depth:
north, east, z; fins: rudder, stern)."""
SHARED = {"yaw": ("attitude", 2), "pitch": ("attitude", 1), "depth": ("depth", 2), "rudder": ("fins", 0),
          "stern": ("fins", 1)}
"""The measured quantities every row carries (NaN where the driver sends no such part)."""
PENDING_SETS = 64
"""Measurement sets kept until their answer (older ones are dropped: never answered)."""


def _shared(parts: dict[str, tuple[float, ...]]) -> list[float]:
    return [parts[p][i] if p in parts else math.nan for p, i in SHARED.values()]


class MeasuredRecord:
    """The answered steps of a run, one row per channel: stamp, ref, y, u, fin, NN error, the
    commanded reference of a shaped one, and the measured quantities. The series' ``t`` is from
    the first answered step (so the scenario's settle time applies as offline); metrics.json's
    ``start_ns`` is that step's stamp."""

    def __init__(self, scn: Scenario) -> None:
        self.scn = scn
        self.prefix = {ch: f"{ch}." if scn.vehicle_mode else "" for ch in scn.channels}
        self.pending: dict[int, dict[str, tuple[float, ...]]] = {}
        self.rows: dict[str, list[tuple[float, ...]]] = {ch: [] for ch in scn.channels}
        self.track: list[tuple[float, float]] = []

    def measured(self, stamp_ns: int, part: str, values: Sequence[float]) -> None:
        """A measurement part as it came (before any check: only answered sets become rows)."""
        self.pending.setdefault(stamp_ns, {})[part] = tuple(values)
        if len(self.pending) > PENDING_SETS:
            del self.pending[min(self.pending)]

    def answered(self, stamp_ns: int, fins: tuple[float, float], status: dict) -> None:
        """The command for the set stamped ``stamp_ns`` and its status: a row per channel."""
        parts = self.pending.pop(stamp_ns, None)
        if parts is None:
            return
        for ch in self.scn.channels:
            part, i = OUTPUT[ch]
            p = self.prefix[ch]
            ref = status.get(f"{p}ref")
            if part not in parts or not isinstance(ref, float):
                return
            f = fin_index(ch)
            fin = parts["fins"][f] if "fins" in parts else fins[f]
            nn = status.get(f"{p}nn_pred_err", math.nan)
            ref_cmd = status.get(f"{p}ref_cmd", math.nan)
            self.rows[ch].append((stamp_ns, ref, parts[part][i], fins[f], fin,
                                  nn if isinstance(nn, float) else math.nan,
                                  ref_cmd if isinstance(ref_cmd, float) else math.nan, *_shared(parts)))
        if "depth" in parts:
            self.track.append(parts["depth"][:2])

    @property
    def steps(self) -> int:
        return min(len(r) for r in self.rows.values())

    def result(self, u_max: float) -> RunResult | VehicleResult:
        """The run as the plant's record is (series, metrics.json, scenario), scored on what was
        measured; ``u_max``: the fin limit the commands kept to (the driver's)."""
        results = {ch: self._channel(ch, u_max) for ch in self.scn.channels}
        if not self.scn.vehicle_mode:
            return results[self.scn.channel]
        n = self.steps
        track = np.asarray(self.track[:n], float).reshape(-1, 2)
        return VehicleResult(self.scn, results, {"north": track[:, 0], "east": track[:, 1]},
                             scored_output="measured")

    def _channel(self, ch: str, u_max: float) -> RunResult:
        sub = self.scn.sub(ch)
        kept = self.rows[ch][:self.steps]
        start_ns = kept[0][0] if kept else 0
        t = np.array([(r[0] - start_ns) * 1e-9 for r in kept])
        rows = np.asarray([r[1:] for r in kept], float).reshape(-1, 6 + len(SHARED))
        ref, y, u, fin, nn, ref_cmd = rows[:, :6].T
        s = {"t": t, "ref": ref, "y": y, "y_true": y, "in_range": np.ones(t.size), "u": u, "fin": fin,
             **dict(zip(SHARED, rows[:, 6:].T, strict=True)), "nn_pred_err": nn}
        s = {k: s[k] for k in SERIES}
        if np.any(np.isfinite(ref_cmd)):
            s["ref_cmd"] = ref_cmd
        metrics = score(sub, s, u_max, diverged=False, scored_output="measured",
                        extra={"steps": int(t.size), "fallback_steps": 0, "rejected_commands": 0,
                               "start_ns": int(start_ns)})
        return RunResult(sub, s, metrics)
