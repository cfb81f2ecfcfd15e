"""The pure cores behind a vehicle driver (issue 27, item 8), offline: the controller loop's rate
check by stamps, deviation references around the measured start, the declared fin limit and
what a start timeout names; the command owner's unverified publishers."""

from __future__ import annotations

import math

import pytest

from auv_experiments.scenario import scenario_from_dict
from auv_graph.command_owner import CommandOwner
from auv_graph.contract import step_ns
from auv_rnf_controller.control_loop import fin_limit_mismatch, make_loop

DT = 0.05
DT_NS = step_ns(DT)
PID = {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0}}}


def _scn(channel: str = "yaw", reference: dict | None = None, **doc):
    base = {"name": "driver-core", "channel": channel, "controller": PID, "duration": 30.0, "seed": 1,
            "reference": reference or {"kind": "sine", "amplitude": 0.1, "period": 20.0}}
    if channel != "yaw":
        base["controller"] = {"kind": "pid-tuned"}
    base.update(doc)
    return scenario_from_dict(base)


def _loop(channel: str = "yaw", start_datum: bool = False, ref: float = 0.0, refs: int = 400, **doc):
    loop = make_loop(_scn(channel, **doc), strict=False, timeout=0.5, start_datum=start_datum)
    for k in range(refs):
        loop.add_reference(k, ref)
    return loop


def _set(loop, k: int, now: float, yaw: float = 0.0, depth: float = 0.0, stamp: int | None = None):
    """One measurement set of every part the loop reads, stamped ``stamp`` (k on the grid)."""
    ns = k * DT_NS if stamp is None else stamp
    values = {"attitude": (0.0, 0.0, yaw), "depth": (0.0, 0.0, depth), "fins": (0.0, 0.0, 0.0)}
    out = []
    for part in [p for p in loop.parts if p in values]:
        out += loop.add_part(ns, part, values[part], now)
    return out


def test_the_rate_is_judged_by_the_stamps_not_by_a_loaded_receivers_arrivals():
    """Stamps on the control grid that arrive every 0.056 s (the tester's +12 %): running. Stamps
    0.1 s apart that arrive every 0.05 s: degraded, and the reason names the stamps."""
    late = _loop(refs=200)
    for k in range(120):
        _set(late, k, now=k * 0.056)
    assert late.status()["state"] == "running", late.status()["reason"]
    slow = _loop(refs=400)
    for k in range(0, 240, 2):
        _set(slow, k, now=k / 2 * DT)
    st = slow.status()
    assert st["state"] == "degraded" and "stamped every 0.1000 s" in st["reason"] and "+100 %" in st["reason"]


def test_a_deviation_depth_reference_is_flown_around_the_measured_start():
    """A driver's vehicle at 10 m, a deviation reference of 0 (as a sine starts): with the start
    datum it holds 10 m, where the vehicle's own coordinates would command the surface."""
    around = _loop("depth", start_datum=True)
    own = _loop("depth", start_datum=False)
    for k in range(5):
        a = _set(around, k, k * DT, depth=10.0)[-1]
        o = _set(own, k, k * DT, depth=10.0)[-1]
    assert a.status["datum"] == 10.0 and a.status["ref"] == 10.0
    assert abs(a.fins[1]) < 1e-9, a.fins  # at the reference: no stern command
    assert o.fins[1] < -0.1 and o.status["ref"] == 0.0  # stern planes up: climbing to 0 m


def test_a_deviation_heading_is_taken_around_the_start_and_pitch_keeps_its_zero():
    yaw = _loop("yaw", start_datum=True)
    a = [_set(yaw, k, k * DT, yaw=2.0)[-1] for k in range(3)][-1]
    assert a.status["ref"] == 2.0 and abs(a.fins[0]) < 1e-9
    pitch = _loop("pitch", start_datum=True)
    assert not pitch.start_datum and "datum" not in [_set(pitch, 0, 0.0)[-1]][0].status


def test_a_depth_sample_above_the_surface_from_the_start_is_never_commanded():
    """From 1 m, samples of −2 m (1 m above the surface) are rejected, held ones and new ones: the
    loop keeps flying the last sample below the surface."""
    loop = _loop("depth", start_datum=True, refs=0)
    for k in range(10):
        loop.add_reference(k, -0.5)
    for k in range(10, 30):
        loop.add_reference(k, -2.0)  # already held before the datum is known
    a = _set(loop, 0, 0.0, depth=1.0)[-1]
    assert loop.counts["rejected_references"] == 20 and "above the surface" in a.status["reason"]
    for k in range(30, 40):
        loop.add_reference(k, -2.0)
    assert loop.counts["rejected_references"] == 30
    refs = [_set(loop, k, k * DT, depth=1.0)[-1].status["ref"] for k in range(1, 40)]
    assert min(refs) == 0.5, refs  # 1 m − 0.5 m: the last sample below the surface


def test_without_the_start_datum_nothing_changes():
    """The simulator's case: the measurements are already deviations (the golden runs check the numbers)."""
    loop = _loop("depth", start_datum=False, ref=-2.0, refs=20)
    a = _set(loop, 0, 0.0, depth=1.0)[-1]
    assert loop.counts["rejected_references"] == 0 and a.status["ref"] == -2.0 and "datum" not in a.status


def test_a_declared_fin_limit_clamps_the_commands_and_a_mismatch_is_a_warning():
    fifteen, paper = math.radians(15.0), math.radians(25.0)
    loop = _loop("yaw", ref=1.0)
    free = _set(loop, 0, 0.0)[-1].fins[0]
    assert abs(free) > fifteen  # a 1 rad error asks for more than 15°
    loop.declare_fins(fifteen, paper, paper, "/auv/vehicle_driver")
    a = _set(loop, 1, DT)[-1]
    assert abs(a.fins[0]) == pytest.approx(fifteen, abs=1e-12)
    assert a.status["state"] == "degraded"
    assert "/auv/vehicle_driver declares fins of ±15°, the scenario's vehicle ±25°" in a.status["reason"]
    assert "commands clamped to ±15°" in a.status["reason"]
    loop.declare_fins(paper, paper, paper)
    assert "declares fins" not in loop.status()["reason"]
    assert fin_limit_mismatch(paper, paper, paper) is None
    assert "design model ±15°" in fin_limit_mismatch(paper, paper, fifteen)


def test_a_declared_limit_clamps_both_channels_of_a_vehicle():
    scn = scenario_from_dict({
        "name": "veh", "channel": ["yaw", "depth"], "duration": 30.0,
        "reference": {"yaw": {"kind": "step", "amplitude": 1.0}, "depth": {"kind": "step", "amplitude": 5.0}},
        "controller": {"yaw": PID, "depth": {"kind": "pid-tuned"}}})
    loop = make_loop(scn, strict=False, timeout=0.5)
    for k in range(100):
        for ch in ("yaw", "depth"):
            loop.add_reference(k, 1.0 if ch == "yaw" else 5.0, ch)
    limit = math.radians(10.0)
    loop.declare_fins(limit, math.radians(25.0), math.radians(25.0))
    fins = [a.fins for k in range(20) for a in _set(loop, k, k * DT)]
    assert fins and max(abs(v) for f in fins for v in f) == pytest.approx(limit)
    assert loop.status()["reason"].count("declares fins") == 1


def test_what_a_start_timeout_names():
    loop = make_loop(_scn("yaw"), strict=False, timeout=0.5)
    assert loop.waiting_for() == "reference/yaw"
    loop.add_reference(0, 0.0)
    assert loop.waiting_for() == "state/attitude, state/fins"
    loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0)
    assert loop.waiting_for() == "state/fins"
    loop.add_part(DT_NS, "fins", (0.0, 0.0, 0.0), 0.0)
    assert "never with one stamp" in loop.waiting_for()
    loop.add_part(DT_NS, "attitude", (0.0, 0.0, math.nan), 0.0)
    assert "the last rejected" in loop.waiting_for()
    _set(loop, 2, 0.1)
    assert loop.waiting_for() is None
    lqi = make_loop(_scn("yaw", controller={"kind": "lqi", "state": "true"}), strict=False, timeout=0.5)
    lqi.add_reference(0, 0.0)
    _set(lqi, 0, 0.0)
    assert lqi.waiting_for() == "sim/true_state"


def test_a_publisher_the_graph_has_not_named_is_unverified_not_foreign():
    """The controller's first command can come before discovery names its endpoint: refused (nothing
    unverified steers), but not counted as another's; a named other publisher is foreign."""
    owner = CommandOwner("/auv/controller")
    ctrl, rogue = b"c" * 16, b"r" * 16
    owner.update([])
    assert not owner.accepts(ctrl) and owner.unverified_commands == 1 and owner.foreign_commands == 0
    owner.update([("/auv/controller", ctrl), ("/auv/rogue", rogue)])
    assert owner.accepts(ctrl) and not owner.accepts(rogue)
    assert owner.foreign_commands == 1 and owner.unverified_commands == 1


def test_every_unverified_and_every_foreign_command_is_counted():
    """Three samples before discovery names anyone, then two from a named other publisher: 3 and 2."""
    owner = CommandOwner("/auv/controller")
    ctrl, rogue = b"c" * 16, b"r" * 16
    assert [owner.accepts(ctrl) for _ in range(3)] == [False] * 3
    owner.update([("/auv/controller", ctrl), ("/auv/rogue", rogue)])
    assert [owner.accepts(rogue) for _ in range(2)] == [False] * 2 and owner.accepts(ctrl)
    assert (owner.unverified_commands, owner.foreign_commands) == (3, 2)


@pytest.mark.parametrize("channel,value,text", [("depth", 10.0, "depth 10 m"), ("yaw", 2.0, "yaw 2 rad")])
def test_the_datum_is_said_once_with_its_topic_value_and_unit(channel, value, text):
    loop = _loop(channel, start_datum=True)
    said = []
    for k in range(3):
        _set(loop, k, k * DT, **{channel: value})
        said += [e for e in loop.take_events() if "measured start" in e]
    assert said == [f"reference/{channel} is a deviation around the measured start: {text}"], said


def test_the_rate_is_judged_on_the_40th_set_and_the_reason_gives_the_offset():
    """Stamps every 0.075 s on a 0.05 s period: 0.075 / 0.05 − 1 = +50 %, judged once 40 sets came."""
    loop = _loop(refs=400)
    for k in range(39):
        _set(loop, k, now=k * DT, stamp=k * 75_000_000)
    assert loop.status()["state"] == "running"
    _set(loop, 39, now=39 * DT, stamp=39 * 75_000_000)
    assert loop.status()["reason"] == ("measurement sets are stamped every 0.0750 s, the control period is 0.05 s "
                                       "(+50 %): the designs assume the period")


def test_a_depth_sample_above_the_surface_is_named_with_where_it_would_take_the_vehicle():
    """From a start at 1 m: −2 m is 1 m above the surface (rejected), −1 m is the surface itself (taken)."""
    loop = _loop("depth", start_datum=True, refs=10)
    _set(loop, 0, 0.0, depth=1.0)
    loop.take_events()
    loop.add_reference(10, -2.0)
    assert loop.take_events() == ["rejected input: reference/depth: -2 m from the measured start at 1 m is above "
                                  "the surface (-1 m)"]
    loop.add_reference(11, -1.0)
    assert loop.counts["rejected_references"] == 1


def test_the_first_window_holds_the_last_sample_below_the_surface_or_else_the_start():
    """Samples −0.5 m (k < 5) and −2 m (k 5…9) from a start at 1 m: the five above the surface are
    added to a reference rejected before (too far ahead), and the first step flies 1 − 0.5 = 0.5 m.
    With every sample above the surface the first steps hold the start, 1 m."""
    loop = _loop("depth", start_datum=True, refs=0)
    loop.add_reference(10**6, 0.0)
    for k in range(10):
        loop.add_reference(k, -0.5 if k < 5 else -2.0)
    a = _set(loop, 0, 0.0, depth=1.0)[-1]
    assert loop.counts["rejected_references"] == 6 and a.status["ref"] == 0.5
    assert a.status["reason"] == ("rejected input: reference/depth: 5 samples above the surface from the measured "
                                  "start at 1 m")
    none_left = _loop("depth", start_datum=True, ref=-2.0, refs=10)
    assert [_set(none_left, k, k * DT, depth=1.0)[-1].status["ref"] for k in range(3)] == [1.0, 1.0, 1.0]


def test_the_fin_warning_names_the_driver_by_default_and_a_limit_within_the_tolerance_is_the_same():
    fifteen, paper = math.radians(15.0), math.radians(25.0)
    assert fin_limit_mismatch(fifteen, paper, paper) == (
        "the driver declares fins of ±15°, the scenario's vehicle ±25° and its design model ±25° "
        "(vehicle.overrides.fins, design_overrides.fins): commands clamped to ±15°")
    assert fin_limit_mismatch(1e-6, 0.0, 1e-6) is None and fin_limit_mismatch(1e-6, 1e-6, 0.0) is None
    loop = _loop("yaw")
    loop.declare_fins(paper, paper, paper)  # the same limit, no warning before: none to take back
    assert loop.status()["state"] == "waiting" and not loop.warnings
    loop.declare_fins(fifteen, paper, paper)
    assert "the driver declares fins of ±15°" in loop.warnings["fins"]


@pytest.mark.parametrize("source, name", [(None, "the driver"), ("/auv/vehicle_driver", "/auv/vehicle_driver")])
def test_a_vehicles_fin_warning_names_its_source(source, name):
    scn = scenario_from_dict({
        "name": "veh", "channel": ["yaw", "depth"], "duration": 30.0,
        "reference": {"yaw": {"kind": "step", "amplitude": 1.0}, "depth": {"kind": "step", "amplitude": 5.0}},
        "controller": {"yaw": PID, "depth": {"kind": "pid-tuned"}}})
    loop = make_loop(scn, strict=False, timeout=0.5)
    args = (math.radians(10.0), math.radians(25.0), math.radians(25.0))
    if source is None:
        loop.declare_fins(*args)
    else:
        loop.declare_fins(*args, source)
    assert loop.loops["yaw"].warnings["fins"].startswith(f"{name} declares fins of ±10°")
