"""Vehicle mode (heading and depth at once) and absolute, shaped references, offline.

The lockstep-over-DDS equality for vehicle mode is in test_graph_lockstep.py.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from auv_experiments.closed_loop import run
from auv_experiments.scenario import load_scenario, scenario_from_dict
from auv_experiments.suite import disturbance_for
from auv_graph.scenario import ScenarioError
from auv_rnf_controller.base import wrap_angle as wrap
from auv_rnf_controller.control_loop import VehicleLoop, make_loop
from auv_vehicles.capacity import capacity
from auv_vehicles.params import load_params

MISSION = "vehicle-lawnmower-rnf"
KINDS = ("rnf", "pid-tuned", "pid-tuned-ff", "lqi", "oracle")


def mission(**changes) -> dict:
    """The shipped survey with ``changes``; its preview left to each kind's default (the oracle's
    horizon is 60 steps, and the file's own 10 would hold its last sample for the rest)."""
    doc = load_scenario(MISSION).to_dict()
    doc.pop("preview_steps")
    doc.update(changes)
    return doc


@pytest.mark.parametrize("vehicle", ["paper", "remus100"])
@pytest.mark.parametrize("kind", KINDS)
def test_every_designed_kind_flies_the_shipped_mission(kind, vehicle):
    """On the paper set as shipped; on remus100 with its own designs and the suite's disturbance
    moments scaled to what it carries (suite.disturbance_for)."""
    doc = mission(controller={"yaw": {"kind": kind}, "depth": {"kind": kind}})
    if vehicle != "paper":
        doc["vehicle"] = {"set": vehicle}
        doc["disturbance"] = doc["disturbance"] | {k: v for k, v in disturbance_for(vehicle).items()
                                                   if k.endswith("moment_sigma")}
    r = run(scenario_from_dict(doc))
    m, s = r.metrics, r.series
    assert m["stable"] and set(m["channels"]) == {"yaw", "depth"}, m["channels"]
    assert abs(wrap(s["yaw.y_true"][-1] - math.pi)) < math.radians(2.0)  # the last leg: the 180° turn, done
    assert abs(s["depth.y_true"][-1] - 5.0) < 0.5
    assert m["channels"]["yaw"]["rmse"] < math.radians(2.0) and m["channels"]["depth"]["rmse"] < 1.0


def test_the_paper_table3_gains_cannot_hold_yaw_at_all():
    """Documented in docs/results.md: read in SI, Table 3's yaw PID diverges on every run."""
    doc = mission(controller={"yaw": {"kind": "pid-table3"}, "depth": {"kind": "lqi"}})
    m = run(scenario_from_dict(doc)).metrics
    assert not m["channels"]["yaw"]["stable"] and not m["stable"]


def test_the_shaped_reference_starts_where_the_vehicle_is_and_moves_within_its_capacity():
    scn = load_scenario(MISSION)
    r = run(scn)
    s, dt = r.series, scn.control_dt
    cap = capacity(load_params("paper"))
    assert s["yaw.ref_cmd"][0] == 0.0 and s["depth.ref_cmd"][0] == 5.0
    assert abs(s["yaw.ref"][0] - 0.3) < cap.turn_rate * dt + 0.01  # initial psi 0.3 rad, one step on
    assert abs(s["depth.ref"][0] - 2.0) < cap.depth_rate * dt + 0.1  # initial z 2 m
    assert np.max(np.abs(np.diff(s["yaw.ref"]))) <= cap.turn_rate * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(s["depth.ref"]))) <= cap.depth_rate * dt * (1 + 1e-9)
    # The 90° turn at 120 s takes the vehicle's time: 90° at 4.07°/s is > 22 s.
    i = np.searchsorted(s["t"], 130.0)
    assert s["yaw.ref_cmd"][i] == pytest.approx(1.5708) and s["yaw.ref"][i] < 1.0


def test_a_mission_shifted_by_a_constant_flies_the_same_fins():
    """The controller works in deviations from where the loop started (its datum): a
    heading mission turned by 1 rad and started 1 rad further round is the same run."""
    base = mission(duration=120.0, disturbance={}, controller={"yaw": {"kind": "rnf", "online": False},
                                                               "depth": {"kind": "lqi"}})
    turned = copy.deepcopy(base)
    turned["reference"]["yaw"]["legs"] = [[d, h + 1.0] for d, h in base["reference"]["yaw"]["legs"]]
    turned["reference"]["depth"]["legs"] = [[d, z + 7.0] for d, z in base["reference"]["depth"]["legs"]]
    turned["initial"] = {"psi": 1.3, "z": 9.0}
    a, b = run(scenario_from_dict(base)).series, run(scenario_from_dict(turned)).series
    np.testing.assert_allclose(a["rudder"], b["rudder"], atol=1e-9)
    np.testing.assert_allclose(a["stern"], b["stern"], atol=1e-9)


def test_a_driver_may_wrap_its_heading():
    """A real driver reports yaw in [−π, π): the loop takes it to within ±π of the shaped
    heading, so the commands are those of the simulator's continuous yaw."""
    doc = mission(duration=120.0, disturbance={}, initial={"psi": 2.6, "z": 5.0})
    doc["reference"]["yaw"]["legs"] = [[20.0, 2.8], [100.0, -2.8]]  # the short way is through ±180°
    scn = scenario_from_dict(doc)
    s = run(scn).series
    loops = [make_loop(scn, strict=True, timeout=math.inf) for _ in range(2)]
    fins = [[], []]
    for loop, out, wrap_yaw in zip(loops, fins, (False, True), strict=True):
        for ch in scn.channels:
            ref = s[f"{ch}.ref_cmd"]
            for i in range(scn.preview_steps):
                loop.add_reference(i, float(ref[i]), ch)
        n = len(s["t"]) - scn.preview_steps
        for k in range(n):
            for ch in scn.channels:
                loop.add_reference(k + scn.preview_steps, float(s[f"{ch}.ref_cmd"][k + scn.preview_steps]), ch)
            yaw = float(s["yaw"][k])
            if wrap_yaw:
                yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
            parts = {"attitude": (0.0, float(s["pitch"][k]), yaw), "depth": (0.0, 0.0, float(s["depth"][k])),
                     "fins": (float(s["rudder"][k]), float(s["stern"][k]), 0.0)}
            answers = []
            for part in loop.parts:
                answers += loop.add_part(k * 50_000_000, part, parts[part], 0.0)
            out.append(answers[-1].fins)
    assert max(abs(float(s["yaw"][k])) for k in range(len(s["t"]))) > math.pi  # it did pass ±180°
    np.testing.assert_allclose(fins[0], fins[1], atol=1e-9)


def test_the_vehicle_loop_answers_once_both_channels_have_and_goes_neutral_on_silence():
    scn = load_scenario(MISSION)
    loop = make_loop(scn, strict=False, timeout=0.5)
    assert isinstance(loop, VehicleLoop) and set(loop.parts) == {"attitude", "depth", "fins"}
    assert not loop.has_reference
    loop.add_reference(0, 0.0, "yaw")
    assert not loop.has_reference
    loop.add_reference(0, 5.0, "depth")
    assert loop.has_reference
    assert loop.add_part(0, "attitude", (0.0, 0.0, 0.3), 0.0) == []
    assert loop.add_part(0, "fins", (0.0, 0.0, 0.0), 0.0) == []  # yaw has answered; depth waits for depth
    (answer,) = loop.add_part(0, "depth", (0.0, 0.0, 2.0), 0.0)
    assert answer.stamp_ns == 0 and answer.status["mode"] == "running"
    assert answer.status["yaw.ref_cmd"] == 0.0 and answer.status["depth.ref_cmd"] == 5.0
    assert answer.fins[0] != 0.0 and answer.fins[1] != 0.0
    held = loop.poll(1.0)
    assert held and held[-1].stamp_ns is None and held[-1].fins == (0.0, 0.0)
    assert held[-1].status["mode"] == "measurement-timeout"
    assert any(e.startswith("yaw: no valid measurement") for e in loop.take_events())
    with pytest.raises(ValueError, match="vehicle mode takes yaw, depth"):
        loop.add_reference(1, 0.0, "pitch")


@pytest.mark.parametrize("change, match", [
    ({"channel": ["yaw", "rudder"]}, "one steering channel"),
    ({"channel": ["depth", "pitch"]}, "one steering channel"),
    ({"channel": "roll"}, "must be one of"),
    ({"reference": {"yaw": {"kind": "sine", "amplitude": 0.1, "period": 10.0}}}, "map each channel"),
    ({"controller": {"yaw": {"kind": "rnf"}, "depth": "lqi"}}, "controller.depth: must be a mapping"),
    ({"controller": {"yaw": {"kind": "rnf"}, "depth": {"kind": "lqi", "weights": {"q_z": 1}}}},
     "controller.depth.weights.q_z: unknown key"),
    ({"reference": {"yaw": {"kind": "mission", "legs": [[10.0, 0.0]]},
                    "depth": {"kind": "mission", "legs": [[10.0, 5.0], [10.0, -2.0]]}}}, "above the surface"),
])
def test_bad_vehicle_scenarios_name_the_key(change, match):
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(mission(**change))


def test_an_absolute_reference_is_for_heading_or_depth_only():
    doc = {"channel": "pitch", "reference": {"kind": "mission", "legs": [[10.0, 0.1]]},
           "controller": {"kind": "lqi"}, "duration": 10.0}
    with pytest.raises(ScenarioError, match="reference: an absolute reference .* is for yaw or depth, not pitch"):
        scenario_from_dict(doc)


def test_a_one_channel_mission_is_shaped_too():
    doc = {"channel": "yaw", "reference": {"kind": "mission", "legs": [[30.0, 0.0], [60.0, 1.5708]]},
           "controller": {"kind": "pid-tuned-ff"}, "duration": 90.0, "initial": {"psi": -0.5}}
    r = run(scenario_from_dict(doc))
    assert r.metrics["stable"] and "ref_cmd" in r.series
    assert r.series["ref"][0] == pytest.approx(-0.5, abs=0.01) and r.series["y_true"][-1] == pytest.approx(1.5708,
                                                                                                        abs=0.02)


@pytest.mark.parametrize("kind", ["rnf", "lqi"])
def test_each_channel_flies_as_alone_because_the_paper_planes_are_decoupled(kind):
    """The paper's linear steering and dive-plane models share no state and each draws its own
    disturbance stream, so vehicle mode must give each channel's one-channel numbers exactly
    (a vehicle loop that mixed the channels' commands, references or guards would not)."""
    from auv_experiments.suite import scenario_for
    from auv_experiments.vehicle_study import combined_scenario

    both = run(combined_scenario("random", kind, 2, duration=120.0))
    for ch in ("yaw", "depth"):
        alone = run(scenario_for(ch, "random", {"kind": kind}, 2, duration=120.0))
        assert both.metrics["channels"][ch]["rmse"] == alone.metrics["rmse"]
        np.testing.assert_array_equal(both.series[f"{ch}.u"], alone.series["u"])


def test_the_step_study_measures_a_shaped_step_against_its_command():
    from auv_experiments.vehicle_study import format_steps, measure_step, step_scenario

    row = measure_step(step_scenario("yaw", math.radians(90.0), "lqi", 1))
    assert row["stable"] and row["size"] == pytest.approx(math.radians(90.0))
    cap = capacity(load_params("paper"))
    assert row["settling_time"] > math.radians(90.0) / cap.turn_rate  # it cannot turn faster than the governor
    assert row["overshoot_pct"] < 5.0
    assert "| heading 90° | lqi | 1/1 |" in format_steps([row])
