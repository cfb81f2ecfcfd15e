"""Start the graph's nodes one by one, in a given order with gaps, as a user's three
``ros2 run`` commands would (realtime), and measure the run the plant writes.

The benchmark ``benchmarks/bench_start_order.py`` runs all six orders; the DDS tests run
one. Any order and any gap must give the same run: the plant ticks once the controller
listens, the controller listens once it holds a reference, and the reference moves from
the controller's first command (docs/interfaces.md, "Start order").
"""

from __future__ import annotations

import itertools
import json
import math
import time
from pathlib import Path

import numpy as np

from auv_bringup.launcher import PLANT, Graph, GraphOptions, child_env, node_specs

NODE_NAMES = ("reference", "controller", PLANT)
ORDERS = tuple(itertools.permutations(NODE_NAMES))
FIRST_S = 10.0
"""The start of the run whose heading error is reported (seconds of the plant's log)."""


def start_in_order(scenario: Path, order: tuple[str, ...], gap: float, out: Path, domain: int,
                   timeout: float = 120.0) -> dict:
    """Run the realtime graph with the nodes started in ``order``, ``gap`` seconds apart.

    Returns the plant's metrics.json, its exit code and the largest error of the first
    :data:`FIRST_S` seconds beyond the shaped reference (``first_error``, in the output's
    unit), or raises TimeoutError.
    """
    opts = GraphOptions(scenario=scenario, mode="realtime", out=out)
    specs = {s.name: s for s in node_specs(opts)}
    graphs = []
    with open(out.parent / f"{out.name}.log", "w") as log:
        try:
            for i, name in enumerate(order):
                if i:
                    time.sleep(gap)
                g = Graph([specs[name]], child_env(domain), log)
                g.start()
                graphs.append(g)
            plant = next(g for g in graphs if PLANT in g.procs).procs[PLANT]
            code = plant.wait(timeout=timeout)
        finally:
            for g in graphs:
                g.stop(5.0)
    metrics = json.loads((out / "metrics.json").read_text())
    return {"order": order, "exit": code, "metrics": metrics, "first_error": first_error(out / "series.npz")}


def first_error(series_file: Path) -> float:
    """max |y_true − ref| over the first FIRST_S seconds of a run's series (NaN if none)."""
    s = np.load(series_file)
    keep = s["t"] < FIRST_S
    err = np.abs(s["y_true"][keep] - s["ref"][keep])
    return float(np.nanmax(err)) if err.size and np.any(np.isfinite(err)) else math.nan
