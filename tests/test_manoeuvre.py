"""The kind ``manoeuvre``: standard open-loop manoeuvres (zigzag, turn, step, PRBS) inside an
envelope, flown offline on the paper's vehicle. The reversals are checked against the rule and
the sign conventions of docs/physics.md (positive rudder turns the bow to port: ψ falls;
positive stern planes pitch the nose down: θ falls), not against the kind's code."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from auv_experiments.closed_loop import run
from auv_experiments.scenario import ScenarioError, load_scenario
from auv_graph.contract import Measurements
from auv_rnf_controller.base import Observation
from auv_rnf_controller.manoeuvre import ABORT_DURATION, ABORT_PITCH, Manoeuvre

DT = 0.05


def _fly(tmp_path, channel: str, duration: float = 40.0, **settings):
    doc = {"name": "manoeuvre", "channel": channel, "reference": {"kind": "sine", "amplitude": 0.0, "period": 10.0},
           "controller": {"kind": "manoeuvre", **settings}, "disturbance": {}, "duration": duration, "seed": 1,
           "metrics": {"settle_time": 0.0}}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    return run(load_scenario(path))


def _reversals(u: np.ndarray) -> np.ndarray:
    return np.nonzero(np.diff(np.sign(u)) != 0)[0] + 1


def test_a_pitch_zigzag_reverses_the_planes_each_time_the_pitch_passes_the_switch_angle(tmp_path):
    """10° planes, 2° switch: the planes reverse at the first step whose measured pitch is 2° past
    the start in the direction they drive it, alternately below and above; the first leg pitches
    the nose down (θ < 0) under positive planes."""
    r = _fly(tmp_path, "pitch", manoeuvre="zigzag", fin=math.radians(10), switch=math.radians(2), start=2.0)
    t, y, u = r.series["t"], r.series["y"], r.series["u"]
    start = int(round(2.0 / DT))
    assert np.all(u[:start] == 0.0) and u[start] == pytest.approx(math.radians(10))
    direction, expected = -1.0, []  # positive planes drive θ down
    for k in range(start, t.size):
        if direction * (y[k] - y[start]) >= math.radians(2):
            direction = -direction
        expected.append(-direction)  # the planes' sign is the opposite of the way θ is driven
    assert np.array_equal(np.sign(u[start:]), expected)
    flips = _reversals(u[start:]) + start
    assert len(flips) >= 8
    assert all(abs(math.degrees(y[k] - y[start])) >= 2.0 for k in flips)
    assert math.degrees(y[flips[0]]) <= -2.0 and math.degrees(y[flips[1]]) >= 2.0


def test_a_heading_zigzag_turns_to_port_first_and_the_paper_hull_cannot_check_it(tmp_path):
    """10°/10° on yaw: positive rudder, ψ falls; the rudder reverses at ψ ≤ −10°. The paper's
    steering model is open-loop unstable (+0.48 1/s, docs/physics.md): 10° of counter-rudder never
    checks the turn, and the run ends diverged (a zigzag needs a hull that can be checked)."""
    r = _fly(tmp_path, "yaw", manoeuvre="zigzag", fin=math.radians(10), switch=math.radians(10), start=2.0)
    y, u = r.series["y"], r.series["u"]
    first = _reversals(u[40:])[0] + 40
    assert math.degrees(y[first]) <= -10.0 and math.degrees(y[first - 1]) > -10.0
    assert r.metrics["diverged"]


def test_a_prbs_holds_each_level_whole_periods_and_a_seed_repeats_it(tmp_path):
    """±5°, held in whole 1 s periods from the start; the same seed is the same sequence, another
    seed another one."""
    runs = [_fly(tmp_path, "pitch", duration=60.0, manoeuvre="prbs", fin=math.radians(5), hold=1.0, start=0.0,
                 seed=s) for s in (3, 3, 4)]
    u = runs[0].series["u"]
    assert set(np.round(np.abs(u), 12)) == {round(math.radians(5), 12)}
    assert all(k % 20 == 0 for k in _reversals(u))
    assert np.array_equal(u, runs[1].series["u"]) and not np.array_equal(u, runs[2].series["u"])


def test_the_envelope_ends_the_manoeuvre_with_neutral_fins_and_says_why():
    """|θ| past max_pitch: neutral for good, ``aborted`` 1 and ``abort`` 1 (pitch); past
    max_duration: ``abort`` 3; inside both the fin as programmed."""
    m = Manoeuvre("pitch", DT, -1.0, {"manoeuvre": "step", "fin": 0.1, "start": 0.0,
                                      "max_pitch": math.radians(5), "max_duration": 10.0})

    def step(k, theta):
        return m.step(Observation(k, k * DT, 0.0, Measurements(pitch=theta)))

    assert step(0, 0.0).u == 0.1
    out = step(1, math.radians(5.1))
    assert out.u == 0.0 and out.status["aborted"] == 1.0 and out.status["abort"] == ABORT_PITCH
    assert step(2, 0.0).u == 0.0
    m.reset()
    assert step(199, 0.0).u == 0.1 and step(200, 0.0).status["abort"] == ABORT_DURATION


def test_a_bad_manoeuvre_is_refused_in_one_line(tmp_path):
    with pytest.raises(ScenarioError, match="controller.manoeuvre"):
        _fly(tmp_path, "yaw", manoeuvre="spiral")
