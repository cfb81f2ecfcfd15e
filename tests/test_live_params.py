"""Controller gains as live ROS parameters (issue 17), over DDS with real node processes: list,
describe, set (accepted, refused with the reason), the status, and a params file in the layout
``ros2 param dump`` writes loaded back at start."""

from __future__ import annotations

import json
import re
import time

import pytest
import yaml
from graph_util import (
    YAW_GAINS,
    Procs,
    node_args,
    ros_env,
    ros_node,
    scenario,
    spin_until,
    start_realtime_graph,
)

from auv_plant_sim.plant_loop import LATE_SAID

pytestmark = [pytest.mark.ros, pytest.mark.solo]
SINE = {"kind": "sine", "amplitude": 0.1, "period": 30.0}


def _wait(ex, future, timeout: float = 10.0):
    assert spin_until(ex, future.done, timeout), "no answer from the controller's parameter services"
    return future.result()


def _ask_again(ex, request, tries: int = 4, timeout: float = 5.0):
    """The answer to a request sent again until one comes. The killed first controller's service
    stays discovered until its lease ends, so a client may call the server ready before the new
    one has matched it, and a request sent then is lost (DDS does not queue it for a late server)."""
    for _ in range(tries):
        future = request()
        if spin_until(ex, future.done, timeout):
            return future.result()
    raise AssertionError(f"no answer from the controller's parameter services in {tries} tries")


def _dump(tmp_path, doc: dict, name: str = "params-dump") -> str:
    """A params file as ``ros2 param dump /auv/controller`` writes it: nested by the dots."""
    nested: dict = {}
    for key, value in doc.items():
        *head, last = key.split(".")
        d = nested
        for h in head:
            d = d.setdefault(h, {})
        d[last] = value
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"/auv/controller": {"ros__parameters": nested}}))
    return str(path)


@pytest.mark.timeout(120)
def test_gains_are_live_parameters_of_a_running_controller(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    from auv_graph.ros_io import STATE_QOS, parse_status

    domain = 93
    scn = scenario(tmp_path, "live", duration=25.0, reference=SINE)
    out = tmp_path / "out"
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain, "tuner") as (node, ex):
        plant = start_realtime_graph(procs, scn, out)
        status: list[dict] = []
        node.create_subscription(DiagnosticArray, "controller/status", lambda m: status.append(parse_status(m)),
                                 STATE_QOS)
        client = AsyncParameterClient(node, "/auv/controller")
        assert client.wait_for_services(timeout_sec=30.0)
        assert spin_until(ex, lambda: any(s.get("state") == "running" for s in status), 60), procs.log("controller")

        names = _wait(ex, client.list_parameters()).result.names
        assert {"yaw.kp", "yaw.ki", "yaw.kd", "yaw.derivative_filter", "yaw.preview_steps", "yaw.kind"} <= set(names)
        kp, fixed = _wait(ex, client.describe_parameters(["yaw.kp", "yaw.preview_steps"])).descriptors
        assert not kp.read_only and kp.floating_point_range[0].from_value == 0.0 and "rad/rad" in kp.description
        assert fixed.read_only and "read-only in flight" in fixed.description

        def set_one(name: str, value) -> tuple[bool, str]:
            res = _wait(ex, client.set_parameters([Parameter(name, value=value)])).results[0]
            return res.successful, res.reason

        start = YAW_GAINS["yaw"]["kp"]
        assert set_one("yaw.kp", start + 1.0) == (True, "")
        ok, why = set_one("yaw.kp", 900.0)
        assert not ok and "unstable" in why
        ok, why = set_one("yaw.kp", -1.0)
        assert not ok and "out of range" in why  # rclpy's range check, from the descriptor
        ok, why = set_one("yaw.kp", "9.0")
        assert not ok and "Wrong parameter type" in why  # rclpy's type check
        ok, why = set_one("yaw.preview_steps", 3)
        assert not ok and "yaw.preview_steps is read-only: " in why and "read-only in flight:" in why
        ok, why = set_one("use_sim_time", True)
        assert not ok and "fixed by the mode" in why
        ok, why = set_one("yaw.kpp", 3.0)
        assert not ok and "yaw.kpp" in why  # undeclared
        got = _wait(ex, client.get_parameters(["yaw.kp"])).values[0].double_value
        assert got == start + 1.0

        def changed() -> bool:
            return any(s.get("setting_changes") == 1.0 and s.get("rejected_settings") == 6.0 for s in status)
        assert spin_until(ex, changed, 10), status[-1]
        assert plant.wait(timeout=60) == 0, procs.log("plant")
    log = procs.log("controller")
    assert f"setting changed: yaw.kp {start!r} -> {start + 1.0!r}" in log
    assert "setting refused: the yaw loop would be unstable" in log
    assert log.count("setting refused: ") == 6, log
    assert json.loads((out / "metrics.json").read_text())["stable"]


@pytest.mark.timeout(120)
def test_three_live_gain_changes_never_stall_the_realtime_loop(tmp_path):
    """yaw.kp set three times during a realtime run: every change is answered and in effect, and the
    loop never waits on it (no neutral hold, no late command, no missed or overrun step). The first
    change once loaded scipy.signal and discretised the plant in the control thread: a 0.9-1.4 s
    stall, fins neutral, 15 late commands. Late commands of the run's start, before the first change
(3 at step 7, ~0.3 s, in one CI run; 6 in another: a start-up stall not of the change's making)
must all precede the first change: graph.json keeps each one's clock time (the log names the
first five by step, at about the same times). One after it is allowed only at a step the plant
logs it was held up before (one CI run: the VM stalled 310 ms at 1.0 s, the plant's timer with it,
and the plant read step 19's on-time answer 323 ms late): a stall of the controller's does not
hold up the plant's timer."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    from auv_graph.ros_io import STATE_QOS, parse_status

    domain = 101
    scn = scenario(tmp_path, "retune", duration=20.0, reference=SINE)
    out = tmp_path / "out"
    start = YAW_GAINS["yaw"]["kp"]
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain, "retuner") as (node, ex):
        plant = start_realtime_graph(procs, scn, out)
        status: list[dict] = []
        node.create_subscription(DiagnosticArray, "controller/status", lambda m: status.append(parse_status(m)),
                                 STATE_QOS)
        client = AsyncParameterClient(node, "/auv/controller")
        assert client.wait_for_services(timeout_sec=30.0)
        assert spin_until(ex, lambda: any(s.get("state") == "running" for s in status), 60), procs.log("controller")
        for kp in (start + 0.5, start + 1.0, start + 1.5):  # each adds margin (M_s 3.75, 3.24, 2.93)
            spin_until(ex, lambda: False, 1.0)
            res = _wait(ex, client.set_parameters([Parameter("yaw.kp", value=kp)])).results[0]
            assert res.successful, res.reason
        assert spin_until(ex, lambda: status and status[-1].get("setting_changes") == 3.0, 10), status[-1]
        assert plant.wait(timeout=60) == 0, procs.log("plant")
    final = status[-1]
    assert final["measurement_timeouts"] == 0.0 and final["deadline_overruns"] == 0.0, final
    graph = json.loads((out / "graph.json").read_text())
    assert graph["neutral_holds"] == 0 and graph["missed_commands"] == 0, graph
    assert "no valid measurement" not in procs.log("controller")
    first_change = min(_log_times(procs.log("controller"), "setting changed"))
    late = graph.get("late_command_times_s", [])  # the clock time of every late command (the log names 5)
    assert len(late) == graph["late_commands"] and late[:LATE_SAID] == pytest.approx(
        _log_times(procs.log("plant"), "late command at step"), abs=0.05), (graph, procs.log("plant"))
    # A late command after a change is the change's only if the plant itself ran on time: a plant
    # held up before that step (the machine stalled it: its own timer fired late, and it read the
    # command then) logs it, with the step, as the late command's line does.
    plant_log = procs.log("plant")
    held = {int(m) for m in re.findall(r"held up [^\n]*? (?:before|at) step (\d+)", plant_log)}
    late_steps = [int(m) for m in re.findall(r"late command at step (\d+)", plant_log)]
    after = [i for i, t in enumerate(late) if t >= first_change]
    assert all(i < len(late_steps) and late_steps[i] in held for i in after), (first_change, late, held, plant_log)


def _log_times(log: str, text: str) -> list[float]:
    """The wall stamps of a node log's lines that contain ``text``."""
    return [float(line.split("] [")[1]) for line in log.splitlines() if text in line]


def _value(v):
    """A ParameterValue as a Python value (what ``ros2 param dump`` writes)."""
    from rclpy.parameter import parameter_value_to_python

    return parameter_value_to_python(v)


@pytest.mark.timeout(120)
def test_a_dump_of_a_running_controller_loads_back_and_a_bad_one_stops_the_node(tmp_path):
    """Every parameter of a controller whose yaw.kp was set at runtime, written as ``ros2 param
    dump`` writes them, starts a new controller with that gain."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    domain = 94
    scn = scenario(tmp_path, "loaded", duration=20.0, reference=SINE)
    with Procs(tmp_path, ros_env(domain)) as procs, ros_node(domain, "loader") as (node, ex):
        procs.node("first", "controller", *node_args(scn, "realtime"))
        client = AsyncParameterClient(node, "/auv/controller")
        assert client.wait_for_services(timeout_sec=30.0), procs.log("first")
        res = _wait(ex, client.set_parameters([Parameter("yaw.kp", value=5.0)])).results[0]
        assert res.successful, res.reason
        names = sorted(_wait(ex, client.list_parameters()).result.names)
        values = _wait(ex, client.get_parameters(names)).values
        assert len(values) == len(names), (names, values)
        dump = _dump(tmp_path, {n: _value(v) for n, v in zip(names, values, strict=True)})
        procs.kill_all()
        procs.procs.clear()
        ctrl = procs.node("second", "controller", "--params-file", dump)
        client = AsyncParameterClient(node, "/auv/controller")
        assert spin_until(ex, lambda: "settings from the parameters" in procs.log("second") or ctrl.poll() is not None,
                          30), procs.log("second")
        assert ctrl.poll() is None, procs.log("second")
        got = _ask_again(ex, lambda: client.get_parameters(["yaw.kp", "yaw.ki"])).values
        assert [v.double_value for v in got] == [5.0, YAW_GAINS["yaw"]["ki"]]
        assert "settings from the parameters: yaw.kp 3.0 -> 5.0" in procs.log("second")
    cases = [({"yaw.kp": 900.0}, "cannot start: parameter 'yaw.kp': the yaw loop would be unstable"),
             ({"yaw.kpp": 1.0}, "unknown parameter 'yaw.kpp' (did you mean 'yaw.kp'?"),
             ({"yaw.preview_steps": 4}, "read-only in flight"),
             ({"use_sim_time": True}, "parameter 'use_sim_time': in realtime the controller keeps no clock")]
    for i, (doc, line) in enumerate(cases):
        with Procs(tmp_path, ros_env(domain)) as procs:
            proc = procs.node(f"bad{i}", "controller", *node_args(scn, "realtime"), "--params-file",
                              _dump(tmp_path, doc, f"bad{i}"))
            deadline = time.monotonic() + 30
            while proc.poll() is None and time.monotonic() < deadline:
                time.sleep(0.05)
            assert proc.poll() == 2, procs.log(f"bad{i}")
            log = procs.log(f"bad{i}")
            assert line in log and "Traceback" not in log, log
