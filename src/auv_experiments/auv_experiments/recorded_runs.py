"""Recorded runs loaded for the report: identity, series and metrics, all rebuilt from the bag.

A run directory is what ``auv launch SCN --out RUN --record RUN/bag`` writes: the series
and metrics are rebuilt from the bag (:mod:`auv_experiments.bag_series`), never taken from
the plant's own files, so the report shows what went over the wire.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from auv_experiments.bag_series import metrics_from_series, read_run, track_from_bag
from auv_experiments.scenario import Scenario, ScenarioError, graph_scenario
from auv_graph.contract import absolute_reference

ROW_KEYS = ("source", "vehicle_set", "name", "channel", "reference", "controller", "seed")
"""Who a metrics.json row is: the keys :func:`metrics_row` copies from a run beside its metrics."""


def find_run(path: Path) -> tuple[Path, Path]:
    """(scenario.yaml, bag dir) of a run directory, or of a bag whose parent holds scenario.yaml."""
    if (path / "metadata.yaml").is_file():
        bag, scn = path, path.parent / "scenario.yaml"
    else:
        bag, scn = path / "bag", path / "scenario.yaml"
    if not scn.is_file() or not (bag / "metadata.yaml").is_file():
        raise ScenarioError(f"{path}: not a recorded run (need scenario.yaml and bag/ with metadata.yaml)")
    return scn, bag


def load_run(path: Path, ns: str = "/auv") -> list[dict]:
    """One recorded run: its identity, series and metrics, all from the bag; a vehicle-mode run
    is one entry per channel (its name ``<name>.<channel>``), so tables and figures show each."""
    scn_path, bag = find_run(Path(path))
    scn = graph_scenario(str(scn_path))
    runs = []
    for ch in scn.channels:
        sub = scn.sub(ch)
        prefix = f"{ch}." if scn.vehicle_mode else ""
        series, record = read_run(bag, sub, ns, prefix, shaped=absolute_reference(sub.reference))
        metrics = metrics_from_series(series, sub, record)
        runs.append({**identity(sub, "graph"), "metrics": metrics, "series": series, "u_max": fin_limit(sub),
                     "path": str(path)})
    if scn.vehicle_mode and {"yaw", "depth"} == set(scn.channels) and all("ref_cmd" in r["series"] for r in runs):
        runs[0]["vehicle"] = {"name": scn.name, "series": mission_series(runs, track_from_bag(bag, ns))}
    return runs


def mission_series(runs: Sequence[dict], track: dict[float, tuple[float, float]]) -> dict:
    """The series :func:`auv_experiments.figures.mission_figure` draws, from a vehicle run's two
    channels (rows where both have one) and the track (north, east by time)."""
    by = {r["channel"]: r["series"] for r in runs}
    times = sorted(set(by["yaw"]["t"]) & set(by["depth"]["t"]) & set(track))
    out: dict = {"t": np.array(times), "north": np.array([track[t][0] for t in times]),
                 "east": np.array([track[t][1] for t in times])}
    for ch, s in by.items():
        index = {t: i for i, t in enumerate(s["t"])}
        rows = [index[t] for t in times]
        for key in ("ref", "ref_cmd", "y_true" if "y_true" in s else "y"):
            out[f"{ch}.{'y_true' if key == 'y' else key}"] = s[key][rows]
    return out


def identity(scn: Scenario, source: str) -> dict:
    """A row's who: source, scenario name, channel, reference, controller, seed and vehicle set."""
    return {"source": source, "name": scn.name, "channel": scn.channel, "reference": scn.reference["kind"],
            "controller": scn.controller["kind"], "seed": scn.seed, "vehicle_set": scn.vehicle_params().name}


def fin_limit(scn: Scenario) -> float:
    """The fin angle limit of the scenario's vehicle [rad] (the figures draw it)."""
    return scn.vehicle_params().fins.max_angle


def metrics_row(run: dict) -> dict:
    """A metrics.json entry: who (source, channel, reference, controller, seed) and the metrics."""
    return {**{k: run[k] for k in ROW_KEYS if k in run}, **run["metrics"]}
