"""The controller-side record of a run against a driver (auv_graph.measured_record): rows from
the sets the controller answered, scored on the measured output like the plant's record."""

from __future__ import annotations

import math

import numpy as np
import pytest
from graph_util import scenario

from auv_graph.measured_record import MeasuredRecord
from auv_graph.scenario import load_scenario

DT_NS = 50_000_000


def _scn(tmp_path, **doc):
    return load_scenario(scenario(tmp_path, "driven", duration=1.0, metrics={"settle_time": 0.0}, **doc))


def test_answered_sets_become_rows_scored_on_what_was_measured(tmp_path):
    """20 steps of a heading 0.01 k rad against a reference 0.02 k: the error is 0.01 k, so the
    RMSE is 0.01 √(Σk²/20) (k = 0…19) by hand; a set never answered, and an answer to a set
    never seen, leave no row."""
    rec = MeasuredRecord(_scn(tmp_path))
    for k in range(20):
        stamp = 10**12 + k * DT_NS
        rec.measured(stamp, "attitude", (0.0, 0.0, 0.01 * k))
        rec.measured(stamp, "fins", (0.005 * k, 0.0, 0.0))
        rec.answered(stamp, (0.1, 0.0), {"ref": 0.02 * k, "u": 0.1})
    rec.measured(10**12 + 20 * DT_NS, "attitude", (0.0, 0.0, 5.0))
    rec.answered(10**13, (0.2, 0.0), {"ref": 9.0})
    result = rec.result(u_max=math.radians(25.0))
    m = result.metrics
    assert m["steps"] == 20 and m["scored_output"] == "measured"
    assert m["rmse"] == pytest.approx(0.01 * math.sqrt(sum(k * k for k in range(20)) / 20), rel=1e-12)
    assert np.array_equal(result.series["fin"], 0.005 * np.arange(20))
    assert np.array_equal(result.series["u"], np.full(20, 0.1))
    assert result.series["t"][0] == 0.0 and result.series["t"][-1] == pytest.approx(0.95)
    assert m["start_ns"] == 10**12


def test_a_vehicle_run_keeps_each_channels_prefixed_status_and_the_track(tmp_path):
    """Vehicle mode: heading from the attitude, depth from state/depth's z, each channel's own
    reference (``yaw.ref``, ``depth.ref``) and fin (rudder, stern); the track is (north, east)."""
    scn = _scn(tmp_path, channel=["yaw", "depth"],
               reference={"yaw": {"kind": "sine", "amplitude": 0.1, "period": 10.0},
                          "depth": {"kind": "sine", "amplitude": 1.0, "period": 10.0}},
               controller={"yaw": {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.0, "kd": 1.0}}},
                           "depth": {"kind": "pid-tuned", "gains": {"depth": {"kp": 1.0, "ki": 0.0, "kd": 1.0}}}})
    rec = MeasuredRecord(scn)
    for k in range(4):
        stamp = k * DT_NS
        rec.measured(stamp, "attitude", (0.0, 0.0, 0.1))
        rec.measured(stamp, "depth", (float(k), -float(k), 2.0))
        rec.answered(stamp, (0.05, -0.07), {"yaw.ref": 0.1, "depth.ref": 2.5})
    result = rec.result(u_max=0.3)
    blocks = result.metrics["channels"]
    assert blocks["yaw"]["rmse"] == pytest.approx(0.0) and blocks["depth"]["rmse"] == pytest.approx(0.5)
    assert result.metrics["scored_output"] == "measured" and result.metrics["steps"] == 4
    assert list(result.series["north"]) == [0, 1, 2, 3] and list(result.series["east"]) == [0, -1, -2, -3]
    assert list(result.series["yaw.u"]) == [0.05] * 4 and list(result.series["depth.u"]) == [-0.07] * 4
