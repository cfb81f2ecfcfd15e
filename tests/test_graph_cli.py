"""The graph's command line over DDS: lockstep graphs side by side on one domain, the
launcher's and the nodes' stop signals, and one-line errors for a bad command line.
Real processes, each test on its own ROS_DOMAIN_ID (70-73), with deadlines."""

from __future__ import annotations

import json
import os
import re
import signal
import time

import pytest
from graph_util import VENV, Procs, node_args, params_file, ros_env, scenario

pytestmark = [pytest.mark.ros]
NODES = (("plant_sim", "waiting for the controller"), ("reference", "steps ahead on"),
         ("controller", "needs reference/yaw"))
"""Each node and a line it logs once it has started (its main runs)."""


def _launch(procs: Procs, name: str, *args: str):
    return procs.start(name, [str(VENV / "bin" / "auv"), "launch", *args])


@pytest.mark.lockstep
@pytest.mark.timeout(120)
def test_two_lockstep_graphs_in_two_namespaces_on_one_domain_both_run_as_alone(tmp_path):
    """Each plant's clock is its own (<namespace>/clock): neither reference follows the other's,
    so both runs are the offline run, with no missed command."""
    domain = 70
    scn = scenario(tmp_path, "twin", duration=60.0)
    with Procs(tmp_path, ros_env(domain)) as procs:
        runs = [_launch(procs, ns, str(scn), "--mode", "lockstep", "--domain-id", str(domain), "--namespace",
                        f"/{ns}", "--out", str(tmp_path / ns)) for ns in ("g1", "g2")]
        codes = [run.wait(timeout=90) for run in runs]
    assert codes == [0, 0], procs.log("g1") + procs.log("g2")
    graphs = [json.loads((tmp_path / ns / "graph.json").read_text()) for ns in ("g1", "g2")]
    assert [g["missed_commands"] for g in graphs] == [0, 0] and [g["steps"] for g in graphs] == [1200, 1200]
    metrics = [json.loads((tmp_path / ns / "metrics.json").read_text())["rmse"] for ns in ("g1", "g2")]
    assert metrics[0] == metrics[1]


@pytest.mark.timeout(90)
def test_the_launcher_stops_the_graph_alike_on_sigterm_and_sighup(tmp_path):
    """128 + the signal, one message, every node gone; and the nodes run on localhost discovery
    when the environment sets no range."""
    scn = scenario(tmp_path, "stop", duration=600.0)
    env = {k: v for k, v in ros_env(71).items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    with Procs(tmp_path, env) as procs:
        launchers = {sig: _launch(procs, sig.name, str(scn), "--mode", "realtime", "--domain-id", str(domain))
                     for sig, domain in ((signal.SIGTERM, 71), (signal.SIGHUP, 72))}
        for sig in launchers:
            procs.wait_for_line(sig.name, "graph ready", 60)
        pids = {sig: dict(re.findall(r"started (\w+) \(pid (\d+)\)", procs.log(sig.name))) for sig in launchers}
        environ = open(f"/proc/{pids[signal.SIGTERM]['controller']}/environ", "rb").read().split(b"\0")
        for sig, launcher in launchers.items():
            launcher.send_signal(sig)
        codes = {sig: launcher.wait(timeout=30) for sig, launcher in launchers.items()}
    assert b"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in environ and b"ROS_DOMAIN_ID=71" in environ
    for sig, code in codes.items():
        log = procs.log(sig.name)
        assert code == 128 + sig, log
        assert log.count("stopping the graph") == 1 and f"{sig.name}: stopping the graph (exit {code})" in log
        assert "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (private: --network to go on the network)" in log
        assert "Traceback" not in log, log
        assert all(not os.path.exists(f"/proc/{pid}") for pid in pids[sig].values()), log


@pytest.mark.timeout(90)
def test_every_node_exits_0_on_sigint_and_143_on_sigterm_without_a_traceback(tmp_path):
    """SIGINT, then SIGTERM 0.2 s later (a launcher's stop, then its escalation): the first
    signal decides, the second is only recorded. (Sent within microseconds of each other, which
    one rclpy's handlers pass on first is a race: CI saw 143 once.)"""
    scn = scenario(tmp_path, "sig")
    cases = [(exe, line, sigs) for exe, line in NODES
             for sigs in ((signal.SIGTERM,), (signal.SIGINT, signal.SIGTERM))]
    with Procs(tmp_path, ros_env(73)) as procs:
        for i, (exe, _, _) in enumerate(cases):
            procs.node(f"n{i}", exe, *node_args(scn, "realtime"))
        for i, (_, line, sigs) in enumerate(cases):
            procs.wait_for_line(f"n{i}", line, 60)
            for j, sig in enumerate(sigs):
                if j:
                    time.sleep(0.2)
                procs.procs[f"n{i}"].send_signal(sig)
        codes = [procs.procs[f"n{i}"].wait(timeout=30) for i in range(len(cases))]
    for i, ((exe, _, sigs), code) in enumerate(zip(cases, codes, strict=True)):
        log = procs.log(f"n{i}")
        assert code == (0 if sigs[0] == signal.SIGINT else 143), (exe, sigs, code, log)
        assert "Traceback" not in log and "RCLError" not in log, log


def _one_error_line(log: str) -> list[str]:
    return [line for line in log.splitlines() if "ERROR" in line]


@pytest.mark.timeout(120)
def test_a_bad_command_line_is_one_error_line_and_exit_2_on_every_node(tmp_path):
    scn = scenario(tmp_path, "cli")
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("/**:\n  ros__parameters: [\n")
    typo = params_file(tmp_path, {"/**/plant_sim": {"ros__parameters": {"comand_timeout": 1.0}}}, "typo")
    cases = [(exe, args, needle) for exe, _ in NODES for args, needle in (
        (["--params-file", str(tmp_path / "none.yaml")], "no such file"),
        (["--params-file", str(bad_yaml)], "not valid YAML"),
        (["-r", "__ns:=bad ns"], "invalid namespace 'bad ns'"),
        (["-p", "scenario:="], "-p scenario:=: no value after ':='"),
    )]
    cases += [("plant_sim", ["--params-file", str(typo), *node_args(scn, "realtime")],
               "unknown parameter 'comand_timeout' (did you mean 'command_timeout'?"),
              ("controller", node_args(scn, "realtime", measurment_timeout=1.0),
               "unknown parameter 'measurment_timeout' (did you mean 'measurement_timeout'?")]
    env = ros_env(73)
    with Procs(tmp_path, env) as procs:
        for i, (exe, args, _) in enumerate(cases):
            procs.start(f"c{i}", [str(VENV / "bin" / exe), "--ros-args", *args])
        launches = [_launch(procs, f"l{i}", str(scn), *args) for i, args in enumerate(
            (["--namespace", "bad ns"], ["--params-file", str(bad_yaml)]))]
        codes = [procs.procs[f"c{i}"].wait(timeout=60) for i in range(len(cases))]
        launch_codes = [p.wait(timeout=60) for p in launches]
    for i, ((exe, _, needle), code) in enumerate(zip(cases, codes, strict=True)):
        log = procs.log(f"c{i}")
        errors = _one_error_line(log)
        assert code == 2 and len(errors) == 1 and "cannot start: " in errors[0] and needle in errors[0], (exe, log)
        assert "Traceback" not in log, log
    assert launch_codes == [2, 2]
    assert "auv launch: invalid namespace '/bad ns'" in procs.log("l0")
    assert f"auv launch: --params-file {bad_yaml}: not valid YAML" in procs.log("l1")
