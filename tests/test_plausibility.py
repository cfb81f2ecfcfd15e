"""Plausibility gates, command ownership and the fault paths of the loop cores (issue 15).

The bounds are checked against numbers worked out here from the parameter file (python-
control for the steady turn rate, closed forms for the rest), not against the gate's own
formulas; the loops are the real controller and plant cores, fed what a rogue or a broken
sensor sends.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_experiments.scenario import scenario_from_dict
from auv_graph.command_owner import CommandOwner
from auv_graph.contract import step_ns
from auv_graph.plausibility import (
    LOCKSTEP_LEAD_STEPS,
    NOISE_SIGMAS,
    RATE_MARGIN,
    STAMP_SKEW_S,
    Bound,
    Gate,
    bounds,
    command_problem,
    rate_bounds,
    stamp_problem,
)
from auv_plant_sim.plant_loop import LockstepPlant, RealtimePlant, make_vehicle
from auv_rnf_controller.control_loop import make_loop
from auv_vehicles.folder import VEHICLES_DIR
from auv_vehicles.params import load_params

DT_NS = step_ns(0.05)
PID = {"kind": "pid-tuned", "gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0},
                                      "pitch": {"kp": 3.0, "ki": 0.3, "kd": 1.0}}}


def _table(name: str = "paper") -> dict[str, float]:
    doc = yaml.safe_load((VEHICLES_DIR / name / "params.yaml").read_text())
    values = {k: float(v["value"]) for k, v in doc["parameters"].items()}
    values.update({k: math.radians(float(v["value"])) for k, v in doc["fins"].items() if k != "time_constant"})
    return values


@pytest.mark.parametrize("name", ["paper", "remus100"])
def test_rate_bounds_are_the_vehicles_full_fin_rates(name):
    """Yaw: the steady turn rate on full rudder of the sway-yaw equations written out here
    (python-control's DC gain); pitch: |M_δ| δ_max / |M_q|; depth: u0; fins: the servo rate."""
    t = _table(name)
    m, xg, u0 = t["m"], t["x_G"], t["u0"]
    M = np.array([[m - t["Y_vdot"], m * xg - t["Y_rdot"]], [m * xg - t["N_vdot"], t["I_z"] - t["N_rdot"]]])
    N = np.array([[t["Y_v"], t["Y_r"] - m * u0], [t["N_v"], t["N_r"] - m * xg * u0]])
    b = np.array([[t["Y_delta"]], [t["N_delta"]]])
    sys = ct.ss(np.linalg.solve(M, N), np.linalg.solve(M, b), [[0.0, 1.0]], [[0.0]])
    r_per_rad = abs(float(np.squeeze(ct.dcgain(sys))))
    got = rate_bounds(load_params(name))
    assert got["yaw"] == pytest.approx(r_per_rad * t["max_angle"], rel=1e-9)
    assert got["pitch"] == pytest.approx(abs(t["M_delta"]) * t["max_angle"] / abs(t["M_q"]), rel=1e-12)
    assert got["depth"] == pytest.approx(u0) and got["rudder"] == pytest.approx(t["max_rate"])


def test_paper_bounds_in_numbers():
    """Paper vehicle: full rudder turns at 8.1 °/s (twice the governor's 4.07 °/s on half the rudder)."""
    b = bounds(load_params("paper"), {"noise_yaw": 0.003})
    assert math.degrees(b["yaw"].rate) == pytest.approx(8.14, abs=0.01)
    assert b["yaw"].noise == 0.003 and b["pitch"].noise == 0.0
    assert b["rudder"].hi == pytest.approx(math.radians(25.0) * 1.2)


def test_gate_rejects_out_of_range_non_finite_and_too_fast():
    gate = Gate(bounds(load_params("paper"), {"noise_yaw": 0.003}))
    assert "outside its range" in gate.problem(0, {"yaw": 1e30})
    assert "not finite" in gate.problem(0, {"pitch": math.nan})
    assert "outside its range" in gate.problem(0, {"pitch": 2.0})
    gate.accept(0, {"yaw": 0.1})
    allowed = RATE_MARGIN * rate_bounds(load_params("paper"))["yaw"] * 0.05 + NOISE_SIGMAS * math.sqrt(2) * 0.003
    assert gate.problem(DT_NS, {"yaw": 0.1 + 0.99 * allowed}) is None
    assert "more than the vehicle can" in gate.problem(DT_NS, {"yaw": 0.1 + 1.01 * allowed})


def test_gate_compares_headings_on_the_circle_and_never_locks_out():
    gate = Gate(bounds(load_params("paper")))
    gate.accept(0, {"yaw": math.pi - 0.001})
    assert gate.problem(DT_NS, {"yaw": -math.pi + 0.001}) is None  # a driver's wrap: 0.002 rad
    # A real 1 rad jump (a driver restart): rejected at first, accepted once the time since
    # the last accepted value could account for it, or at once after a reset.
    assert gate.problem(DT_NS, {"yaw": math.pi - 1.0}) is not None
    seconds = 1.0 / (RATE_MARGIN * rate_bounds(load_params("paper"))["yaw"])
    assert gate.problem(int((seconds + 0.1) * 1e9), {"yaw": math.pi - 1.0}) is None
    gate.reset()
    assert gate.problem(DT_NS, {"yaw": 2.0}) is None


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=60), st.lists(st.floats(-3.0, 3.0), min_size=60,
                                                                          max_size=60))
def test_gate_passes_any_motion_the_vehicle_can_make_with_three_sigma_noise(rates, noise):
    """Property: a yaw moving at most at the full-rudder rate, read with noise within ±3σ, is never rejected."""
    p, sigma = load_params("paper"), 0.003
    gate, r_max = Gate(bounds(p, {"noise_yaw": sigma})), rate_bounds(p)["yaw"]
    psi = 0.0
    for k, (rate, n) in enumerate(zip(rates, noise, strict=False)):
        psi += rate * r_max * 0.05
        value = {"yaw": psi + n * sigma}
        assert gate.problem(k * DT_NS, value) is None
        gate.accept(k * DT_NS, value)


def test_stamp_gates():
    now = 1_000_000 * 10**9
    assert "future" in stamp_problem(now + 3600 * 10**9, now, 0.5, None, DT_NS)
    assert stamp_problem(now + int(0.5 * STAMP_SKEW_S * 1e9), now, 0.5, None, DT_NS) is None
    assert "old" in stamp_problem(now - 10**9, now, 0.5, None, DT_NS)
    assert stamp_problem(LOCKSTEP_LEAD_STEPS * DT_NS, None, 0.5, None, DT_NS) is None
    assert "beyond" in stamp_problem((LOCKSTEP_LEAD_STEPS + 1) * DT_NS, None, 0.5, None, DT_NS)
    assert "beyond" in stamp_problem(72_000 * DT_NS, None, 0.5, 100 * DT_NS, DT_NS)


def test_command_gate():
    limit = math.radians(25.0)
    assert command_problem(limit, (limit, -limit)) is None
    assert command_problem(limit, (1.9 * limit, 0.0)) is None  # the servo saturates it
    assert "beyond" in command_problem(limit, (0.0, 1e30))
    assert "not finite" in command_problem(limit, (math.nan, 0.0))


def _scn(channel: str = "yaw", **doc):
    base = {"name": "gate", "channel": channel, "reference": {"kind": "sine", "amplitude": 0.1, "period": 60.0},
            "controller": PID, "duration": 30.0, "seed": 2, "disturbance": {"noise_yaw": 0.003}}
    base.update(doc)
    return scenario_from_dict(base)


def _yaw_set(loop, k: int, yaw: float, **kw):
    stamp = kw.pop("stamp", k * DT_NS)
    return (loop.add_part(stamp, "attitude", (0.0, 0.0, yaw), float(k), **kw)
            + loop.add_part(stamp, "fins", (0.0, 0.0, 0.0), float(k), **{"clock_ns": kw.get("clock_ns")}))


def _lockstep_loop(channel: str = "yaw"):
    loop = make_loop(_scn(channel), strict=True, timeout=0.5)
    for k in range(0, 110):  # within the lead a reference may have before the first answer
        loop.add_reference(k, 0.1)
    return loop


def test_a_finite_garbage_yaw_never_reaches_the_fins_and_the_loop_goes_on():
    """1e30 on the yaw (the tester's case): rejected, answered with the last command, WARN with
    the reason; the next plausible set is answered as before."""
    loop = _lockstep_loop()
    first = _yaw_set(loop, 0, 0.0)[-1]
    bad = _yaw_set(loop, 1, 1e30)[-1]
    assert bad.fins == first.fins and abs(bad.fins[0]) < math.radians(25.0)
    assert bad.status["rejected_measurements"] == 1.0
    assert bad.status["state"] == "degraded" and "outside its range" in bad.status["reason"]
    later = [_yaw_set(loop, k, 0.0)[-1] for k in range(2, 60)]
    assert all(a.stamp_ns == k * DT_NS for a, k in zip(later, range(2, 60), strict=True))
    assert later[-1].status["state"] == "running" and later[-1].status["answered"] == 60.0


def test_a_stamp_an_hour_ahead_is_dropped_and_never_locks_the_loop():
    """The tester's lock-out: one attitude stamped 1 h ahead used to make every later set 'old'."""
    now = 5_000 * 10**9
    loop = make_loop(_scn(), strict=False, timeout=0.5)
    loop.add_reference(now // DT_NS, 0.1, clock_k=now // DT_NS)
    assert loop.add_part(now + 3600 * 10**9, "attitude", (0.0, 0.0, 0.0), 0.0, clock_ns=now) == []
    answers = _yaw_set(loop, 1, 0.0, stamp=now + DT_NS, clock_ns=now + DT_NS)
    assert answers and answers[-1].status["rejected_stamps"] == 1.0
    lock = _lockstep_loop()
    _yaw_set(lock, 0, 0.0)
    assert _yaw_set(lock, 72_000, 0.0) == []
    assert _yaw_set(lock, 1, 0.0)[-1].status["rejected_stamps"] == 2.0  # its attitude and fins


def test_a_wrong_frame_is_rejected():
    loop = _lockstep_loop()
    assert loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0, frame="enu") == []
    got = loop.add_part(0, "attitude", (0.0, 0.0, 0.0), 0.0, frame="ned") + \
        loop.add_part(0, "fins", (0.0, 0.0, 0.0), 0.0, frame="base_link_frd")
    assert got[-1].status["rejected_frames"] == 1.0 and "frame_id 'enu'" in got[-1].status["reason"]


def test_huge_pitch_samples_leave_no_nan_state_and_no_saturated_fins():
    """Five 1e308 pitch samples (the tester's case) made the PID's state NaN: now rejected."""
    loop = _lockstep_loop("pitch")
    fins = []
    for k in range(40):
        pitch = 1e308 if 10 <= k < 15 else 0.0
        stamp = k * DT_NS
        out = loop.add_part(stamp, "attitude", (0.0, pitch, 0.0), float(k)) + \
            loop.add_part(stamp, "fins", (0.0, 0.0, 0.0), float(k))
        fins.append(out[-1].fins[1])
    assert all(math.isfinite(f) and abs(f) < math.radians(25.0) for f in fins)
    assert loop.status()["rejected_measurements"] == 5.0 and loop.status()["controller_resets"] == 0.0


def test_a_controller_whose_state_went_non_finite_is_reset():
    """A corrupted integrator (the real PID's state set to NaN): the output is rejected, the
    controller reset to its start, the next answer finite."""
    loop = _lockstep_loop()
    _yaw_set(loop, 0, 0.0)
    loop.ctrl.i_term = math.nan
    bad = _yaw_set(loop, 1, 0.0)[-1]
    assert bad.status["controller_resets"] == 1.0 and bad.status["state"] == "degraded"
    assert all(math.isfinite(f) for f in bad.fins)
    assert math.isfinite(_yaw_set(loop, 2, 0.0)[-1].status["u"])


def test_a_reference_out_of_range_or_far_ahead_is_dropped():
    loop = _lockstep_loop()
    n = loop.status()["rejected_references"]
    loop.add_reference(3, 1e30)
    loop.add_reference(72_000, 0.1)
    assert loop.status()["rejected_references"] == n + 2 and 72_000 not in loop.refs.values


def test_another_publisher_on_the_command_topic_degrades_the_status():
    loop = _lockstep_loop()
    loop.note_publishers(["/auv/rogue"])
    assert loop.status()["state"] == "waiting" and "/auv/rogue" in loop.status()["reason"]
    _yaw_set(loop, 0, 0.0)
    assert loop.status()["state"] == "degraded" and "/auv/rogue" in loop.status()["reason"]
    loop.note_publishers([])
    assert loop.status()["foreign_publishers"] == 0.0


def test_command_owner_locks_onto_the_controller_by_gid():
    owner = CommandOwner("/auv/controller")
    ctrl, rogue, twin = b"c" * 16, b"r" * 16, b"t" * 16
    assert not owner.present and not owner.knows(rogue)
    owner.update([("/auv/rogue", rogue)])
    assert not owner.present and not owner.accepts(rogue) and owner.knows(rogue) and not owner.knows(ctrl)
    owner.update([("/auv/rogue", rogue), ("/auv/controller", ctrl)])
    assert owner.present and owner.accepts(ctrl) and not owner.accepts(rogue)
    owner.update([("/auv/rogue", rogue), ("/auv/controller", ctrl), ("/auv/controller", twin)])
    assert owner.accepts(ctrl) and not owner.accepts(twin)  # the lock holds against a namesake
    assert owner.foreign_commands == 3
    owner.update([("/auv/controller", twin)])  # the locked one left: the remaining one is locked
    assert owner.accepts(twin)
    events = owner.take_events()
    assert any("/auv/rogue" in e and e.endswith("; its commands are rejected") for e in events)
    assert not any("another publisher" in e and "/auv/controller" in e and ctrl.hex() in e for e in events)
    assert any("left the graph" in e for e in events)


def test_command_owner_locks_neither_of_two_namesakes():
    owner = CommandOwner("/auv/controller")
    owner.update([("/auv/controller", b"a" * 16), ("/auv/controller", b"b" * 16)])
    assert not owner.present and not owner.accepts(b"a" * 16)
    assert "none steers" in " ".join(owner.take_events())


def test_plant_core_rejects_implausible_commands_and_says_when_the_controller_is_gone():
    scn = _scn()
    plant = RealtimePlant(scn, make_vehicle(scn), DT_NS, command_timeout=0.5, peer_timeout=2.0)
    now_ns = 10**12
    assert "beyond" in plant.command_problem((1e30, 0.0), "base_link_frd", now_ns, now_ns)
    assert "frame_id" in plant.command_problem((0.0, 0.0), "enu", now_ns, now_ns)
    assert "future" in plant.command_problem((0.0, 0.0), "base_link_frd", now_ns + 3600 * 10**9, now_ns)
    assert plant.command_problem((0.1, 0.0), "base_link_frd", now_ns, now_ns) is None
    assert plant.counts["implausible_commands"] == 3
    plant.tick(now_ns, 0.0)
    plant.command((0.1, 0.0), 1.0)
    assert not plant.peer_lost(2.9) and plant.peer_lost(3.1)
    lock = LockstepPlant(scn, make_vehicle(scn), DT_NS, command_timeout=0.5, peer_timeout=2.0)
    lock.next_sample(0.0)
    assert not lock.peer_lost(1.9) and lock.peer_lost(2.1)  # never answered at all


def test_status_level_escalates_ok_warn_error_with_the_counters():
    """controller/status: running OK, a rejection WARN (degraded, with the reason), no valid
    measurement for the timeout ERROR (fault); the counters ride along."""
    from diagnostic_msgs.msg import DiagnosticStatus

    from auv_graph.ros_io import status_array

    loop = _lockstep_loop()
    levels = []
    for k, yaw in ((0, 0.0), (1, 0.0)):
        levels.append(status_array(0, "c", "pid", _yaw_set(loop, k, yaw)[-1].status).status[0].level)
    levels.append(status_array(0, "c", "pid", _yaw_set(loop, 2, 1e30)[-1].status).status[0])
    timeout = loop.poll(200.0)[-1].status
    fault = status_array(0, "c", "pid", timeout).status[0]
    assert levels[:2] == [DiagnosticStatus.OK, DiagnosticStatus.OK]
    assert levels[2].level == DiagnosticStatus.WARN and "outside its range" in dict(
        (kv.key, kv.value) for kv in levels[2].values)["reason"]
    assert fault.level == DiagnosticStatus.ERROR and timeout["state"] == "fault"
    assert timeout["rejected_measurements"] == 1.0 and timeout["measurement_timeouts"] == 1.0


def test_deadline_overruns_are_counted():
    loop = _lockstep_loop()
    loop.note_compute(0.01)
    loop.note_compute(0.051)
    assert loop.status()["deadline_overruns"] == 1.0


def test_every_bound_is_the_documented_one():
    """docs/interfaces.md's table, number by number (paper set, scenario noise 0.003/0.002/0.02/0.001)."""
    p = load_params("paper")
    noise = {"noise_yaw": 0.003, "noise_pitch": 0.002, "noise_depth": 0.02, "noise_fins": 0.001}
    b, r = bounds(p, noise), rate_bounds(p)
    fin = math.radians(25.0)
    want = {"roll": (-math.pi, math.pi, math.inf, 0.0), "pitch": (-math.pi / 2, math.pi / 2, r["pitch"], 0.002),
            "yaw": (-200 * math.pi, 200 * math.pi, r["yaw"], 0.003), "depth": (-100.0, 6000.0, r["depth"], 0.02),
            "rudder": (-1.2 * fin - 0.006, 1.2 * fin + 0.006, r["rudder"], 0.001),
            "stern": (-1.2 * fin - 0.006, 1.2 * fin + 0.006, r["stern"], 0.001),
            "pitch_rate": (-4 * r["pitch"], 4 * r["pitch"], math.inf, 0.0),
            "yaw_rate": (-4 * r["yaw"], 4 * r["yaw"], math.inf, 0.0)}
    assert math.degrees(4 * r["pitch"]) == pytest.approx(25.3, abs=0.05)  # the table's noise-free gyro
    assert math.degrees(4 * r["yaw"]) == pytest.approx(32.6, abs=0.05)
    assert set(b) == set(want)
    for name, (lo, hi, rate, sigma) in want.items():
        got = b[name]
        assert (got.lo, got.hi, got.rate, got.noise) == pytest.approx((lo, hi, rate, sigma), rel=1e-12), name
        assert got.angular == (name == "yaw")


def test_gate_edges_are_inclusive_and_use_the_time_between_the_stamps():
    """A value on its range's edge and a change of exactly the allowance pass; the allowance
    comes from the difference of the stamps (a previous stamp far from 0), not their sum."""
    gate = Gate({"q": Bound(-1.0, 1.0, rate=0.25, noise=0.0), "r": Bound(-1.0, 1.0)})
    assert gate.problem(0, {"q": 1.0}) is None and gate.problem(0, {"q": -1.0}) is None
    t0 = 1_000 * 10**9
    gate.accept(t0, {"q": 0.0})
    assert gate.problem(t0 + 10**9, {"q": 1.0}) is None  # 4 x 0.25 x 1 s = 1.0 exactly
    assert gate.problem(t0 + 10**8, {"q": 0.2}) is not None  # 0.1 s allows 0.1
    # A quantity without a rate (r) before one with a rate: the second is still checked.
    assert gate.problem(t0 + 10**8, {"r": 0.0, "q": 0.2}) is not None


def test_only_headings_wrap():
    gate = Gate(bounds(load_params("paper")))
    gate.accept(0, {"depth": 0.0})
    assert "moved" in gate.problem(DT_NS, {"depth": 2 * math.pi + 0.05})


def test_command_and_stamp_gates_at_their_edges():
    limit = math.radians(25.0)
    assert command_problem(limit, (2.0 * limit, -2.0 * limit)) is None
    assert "rudder command" in command_problem(limit, (2.5 * limit, 0.0))
    assert "stern command" in command_problem(limit, (0.0, -2.5 * limit))
    now = 10**12
    assert stamp_problem(now + int(STAMP_SKEW_S * 1e9), now, 0.5, None, DT_NS) is None
    assert stamp_problem(now - 5 * 10**8, now, 0.5, None, DT_NS) is None
    assert stamp_problem(now - 10**9, now, 0.5, None, DT_NS).startswith("stamp 1.000 s old")
    assert stamp_problem(LOCKSTEP_LEAD_STEPS * DT_NS + 1, None, 0.5, None, DT_NS) is not None


@pytest.mark.parametrize("key", ["noise_yaw", "noise_pitch", "noise_depth", "noise_fins"])
def test_a_bad_sensor_noise_is_named_by_its_disturbance_key(key):
    with pytest.raises(ValueError, match=rf"^disturbance\.{key}: must be a finite number >= 0, got -0\.1$"):
        bounds(load_params("paper"), {key: -0.1})


@pytest.mark.parametrize("fins", [(0.1,), (0.1, 0.2, 0.3)])
def test_a_fin_command_needs_exactly_a_rudder_and_a_stern_value(fins):
    """Not two values is no controller's command: zip(strict=True) refuses it (a third would go
    unchecked, a missing stern unnoticed)."""
    with pytest.raises(ValueError, match="zip"):
        command_problem(0.4, fins)


@pytest.mark.parametrize("key", ["noise_gyro", "gyro_bias"])
def test_a_bad_gyro_level_is_refused_by_its_name(key):
    """The gyro's range grows with its noise and bias: a negative one is the scenario's error, named."""
    with pytest.raises(ValueError) as exc:
        bounds(load_params("paper"), {key: -0.001})
    assert str(exc.value).startswith(f"disturbance.{key}")
