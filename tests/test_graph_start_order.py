"""Any start order, any gap: the realtime graph started node by node (as three ``ros2 run``
commands would) flies the same shaped run. All six orders with 5 s gaps are in
``benchmarks/bench_start_order.py``; this runs the one that used to fail (the plant first,
the reference last, 2 s apart)."""

from __future__ import annotations

import math
import os

import pytest
from graph_util import scenario

from auv_bringup.start_order import first_error, start_in_order
from auv_experiments.closed_loop import run as offline
from auv_experiments.scenario import load_scenario
from auv_experiments.suite import DISTURBANCE

pytestmark = [pytest.mark.ros, pytest.mark.timeout(150)]
DOMAIN = 30


def test_plant_first_reference_last_with_gaps_flies_the_shaped_heading(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("AMENT_PREFIX_PATH", os.environ.get("AMENT_PREFIX_PATH", ""))
    scn = scenario(tmp_path, "order", reference={"kind": "mission", "legs": [[12.0, 0.0], [8.0, 0.35]]},
                   controller={"kind": "rnf"}, initial={"psi": 0.2}, duration=12.0, disturbance=DISTURBANCE)
    run = start_in_order(scn, ("plant_sim", "controller", "reference"), 2.0, tmp_path / "out", DOMAIN)
    m = run["metrics"]
    assert run["exit"] == 0 and m["stable"], m
    assert run["first_error"] < math.radians(2.0), math.degrees(run["first_error"])
    # The gaps cost nothing: the start is the offline run's (which has no start order at all).
    ref = offline(load_scenario(scn))
    ref.save(tmp_path / "offline")
    assert abs(run["first_error"] - first_error(tmp_path / "offline" / "series.npz")) < math.radians(0.5)
