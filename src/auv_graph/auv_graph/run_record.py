"""The record of a run, the same for an offline run and a graph run: its series, its
metrics.json, and the files they are written to.

The plant node writes it at the end of a graph run from the series it logged; the
offline loop writes it from the same series; the report rebuilds the metrics from a bag
with the same :func:`auv_graph.metrics.compute_metrics`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_graph.contract import absolute_reference
from auv_graph.metrics import compute_metrics
from auv_graph.scenario import Scenario

SERIES = ("t", "ref", "y", "y_true", "in_range", "u", "fin", "yaw", "pitch", "depth", "rudder", "stern",
          "nn_pred_err")
"""y: the measured output (what the controller saw); y_true: the noise-free output the
metrics score; in_range: 1 where the channel's plane was inside the linear range."""
TRACK = ("north", "east")
"""Vehicle mode's track over ground [m, NED], measured, beside the channels' series."""
VEHICLE_SHARED = ("t", "yaw", "pitch", "depth", "rudder", "stern")
"""Series a vehicle-mode run holds once (the measurements), not once per channel."""


@dataclass
class RunResult:
    scenario: Scenario
    series: dict[str, np.ndarray]
    metrics: dict
    status_counts: dict = field(default_factory=dict)

    def save(self, out: Path) -> None:
        """Write series.npz, series.csv, metrics.json and the scenario next to them."""
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / "series.npz", **self.series)
        cols = list(self.series)
        data = np.column_stack([self.series[c] for c in cols])
        np.savetxt(out / "series.csv", data, delimiter=",", header=",".join(cols), comments="", fmt="%.10g")
        (out / "metrics.json").write_text(json.dumps(self.metrics, indent=2, default=float))
        (out / "scenario.yaml").write_text(yaml.safe_dump(self.scenario.to_dict(), sort_keys=False))


@dataclass
class VehicleResult:
    """A vehicle-mode run: one channel's RunResult per channel over the same steps, and the track.

    ``metrics`` holds the run's header and one metrics block per channel under ``channels``;
    ``series`` the channels' own series as ``<channel>.<name>`` beside the shared measurements
    (:data:`VEHICLE_SHARED`) and the track (``north``, ``east``).
    """

    scenario: Scenario
    channels: dict[str, RunResult]
    track: dict[str, np.ndarray]
    scored_output: str = "true"

    @property
    def metrics(self) -> dict:
        blocks = {ch: r.metrics for ch, r in self.channels.items()}
        scn = self.scenario
        return {"name": scn.name, "channel": scn.channel, "mode": "vehicle", "seed": scn.seed,
                "reference": {ch: scn.sub(ch).reference["kind"] for ch in scn.channels},
                "controller": {ch: scn.sub(ch).controller["kind"] for ch in scn.channels},
                "stable": all(b["stable"] for b in blocks.values()),
                "diverged": any(b["diverged"] for b in blocks.values()),
                "steps": min(b["steps"] for b in blocks.values()), "scored_output": self.scored_output,
                "channels": blocks}

    @property
    def series(self) -> dict[str, np.ndarray]:
        first = next(iter(self.channels.values()))
        out = {k: first.series[k] for k in VEHICLE_SHARED} | self.track
        for ch, r in self.channels.items():
            out.update({f"{ch}.{k}": v for k, v in r.series.items() if k not in VEHICLE_SHARED})
        return out

    def save(self, out: Path) -> None:
        RunResult(self.scenario, self.series, self.metrics).save(out)


def run_metrics(scn: Scenario, s: dict, vehicle: Any, counts: dict) -> dict:
    """metrics.json of a run from its series; the plant node calls it on the series it logged."""
    return score(scn, s, vehicle.params.fins.max_angle, vehicle.diverged(scn.channel), "true",
                 {"fallback_steps": int(counts.get("fallback", 0)), "steps": int(len(s["t"])),
                  "rejected_commands": vehicle.rejected_commands})


def score(scn: Scenario, s: dict, u_max: float, diverged: bool, scored_output: str, extra: dict) -> dict:
    """metrics.json of a channel's series ``s``: :func:`compute_metrics` on ``y_true`` (the
    measured output where that is all there is, ``scored_output: measured``), the run's
    identity, and ``extra``; NaN written as null."""
    nn = s["nn_pred_err"] if np.any(np.isfinite(s["nn_pred_err"])) else None
    met = compute_metrics(scn.channel, s["t"], s["ref"], s["y_true"], s["u"], s["fin"], u_max, scn.settle_time,
                          diverged, nn, y_measured=s["y"], in_range=s["in_range"] > 0.5,
                          shaped=absolute_reference(scn.reference))
    met.update({"scored_output": scored_output, "channel": scn.channel, "reference": scn.reference["kind"],
                "controller": scn.controller["kind"], "seed": scn.seed, "name": scn.name, "diverged": diverged,
                **extra})
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in met.items()}
