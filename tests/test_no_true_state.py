"""A vehicle has no ``sim/true_state`` (issue 30): every kind but the oracle (the ``bound``, the
best achievable on the simulator's truth) flies the paper suite's cells and the lawn-mower
survey without it. The offline loop hands a controller the true state only when its measurement
set holds that part, exactly as the graph subscribes ``sim/true_state`` only then, so a kind that
read it anyway would fail here (``channel_state`` raises without it)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario
from auv_experiments.suite import CHANNELS, SUITE_KINDS, scenario_for
from auv_rnf_controller import kinds

DEPLOYABLE = tuple(k for k in SUITE_KINDS if kinds.installed()[k].role != "bound")
SURVEY = "vehicle-lawnmower-rnf"
UNDESIGNED = tuple(k for k in DEPLOYABLE if kinds.installed()[k].role in ("open-loop", "paper"))
"""The uncontrolled run and the paper's Table 3 PID: no design of their own for a vehicle."""


def test_only_the_bound_and_the_true_state_lqi_read_the_simulators_truth():
    assert "oracle" in SUITE_KINDS and "oracle" not in DEPLOYABLE and {"lqi", "mpc", "rnf", "pid-tuned"} <= set(DEPLOYABLE)
    reading = {k for k in kinds.names() if "true_state" in scenario_for("yaw", "sine", {"kind": k}, 1).measurement_parts()}
    assert reading == {"oracle"}
    assert "true_state" in scenario_for("yaw", "sine", {"kind": "lqi", "state": "true"}, 1).measurement_parts()


@pytest.mark.parametrize("kind", DEPLOYABLE)
@pytest.mark.parametrize("channel", CHANNELS)
def test_every_deployable_kind_flies_each_suite_cell_without_the_true_state(kind, channel):
    scn = scenario_for(channel, "random", {"kind": kind}, 1, duration=8.0)
    assert "true_state" not in scn.measurement_parts()
    metrics = run(dataclasses.replace(scn, settle_time=1.0)).metrics
    # the uncontrolled run and the paper's Table 3 PID may lose an unstable yaw: they fly, not track
    assert math.isfinite(metrics["rmse"]) or kind in UNDESIGNED


@pytest.mark.parametrize("kind", [k for k in DEPLOYABLE if k not in UNDESIGNED])
def test_every_designed_kind_flies_the_survey_without_the_true_state(kind):
    """The survey's first 30 s (its first leg and the start of the first dive) on each kind."""
    scn = load_scenario(SURVEY)
    scn = dataclasses.replace(scn, controller={ch: {"kind": kind} for ch in scn.channels}, duration=30.0,
                              settle_time=5.0)
    assert "true_state" not in scn.measurement_parts()
    result = run(scn)
    assert all(math.isfinite(r.metrics["rmse"]) and not r.metrics["diverged"] for r in result.channels.values())
