"""The end-of-run rule of ``auv launch`` and ``sim.launch.py`` (auv_bringup.run_end), offline:
event orders as the launchers see them, and what each must make of them."""

from __future__ import annotations

import pytest

from auv_bringup.run_end import END_GRACE_S, EXIT_FAILED, NodeExit, RunLog, Stop, run_end, waiting

PLANT, REF, CTRL = "plant_sim", "reference", "controller"
G = END_GRACE_S


def ex(name: str, code: int, at: float) -> NodeExit:
    return NodeExit(name, code, at)


# (case, events, last, now, kind or None (still running), exit code, words of the message)
CASES = [
    ("plant first", [ex(PLANT, 0, 100.0)], PLANT, 100.0, "complete", 0, "plant_sim finished the scenario"),
    ("reference first, then the plant", [ex(REF, 0, 100.0), ex(PLANT, 0, 100.8)], PLANT, 100.8,
     "complete", 0, "plant_sim finished the scenario"),
    ("controller first, then the plant", [ex(CTRL, 0, 100.0), ex(PLANT, 0, 101.0)], PLANT, 101.0,
     "complete", 0, "plant_sim finished the scenario"),
    ("both first, plant just inside the grace", [ex(CTRL, 0, 100.0), ex(REF, 0, 100.1), ex(PLANT, 0, 100.0 + G)],
     PLANT, 100.0 + G, "complete", 0, "finished the scenario"),
    ("reference ended, plant still writing", [ex(REF, 0, 100.0)], PLANT, 100.0 + G / 2, None, None, ""),
    ("controller ended, plant never finishes", [ex(CTRL, 0, 100.0)], PLANT, 100.1 + G,
     "failed", EXIT_FAILED, "node 'controller' ended (exit 0) and plant_sim had not finished the run"),
    ("the plant's exit 0 after the grace is too late", [ex(REF, 0, 100.0), ex(PLANT, 0, 101.0 + G)], PLANT,
     101.0 + G, "failed", EXIT_FAILED, "node 'reference' ended (exit 0)"),
    ("the grace runs from the first node that ended", [ex(REF, 0, 100.0), ex(CTRL, 0, 100.0 + G)], PLANT,
     100.5 + G, "failed", EXIT_FAILED, "node 'reference' ended"),
    ("controller dies", [ex(CTRL, 2, 5.0)], PLANT, 5.0, "failed", EXIT_FAILED,
     "node 'controller' died (exit code 2): tearing the graph down"),
    ("plant dies", [ex(PLANT, 1, 5.0)], PLANT, 5.0, "failed", EXIT_FAILED, "node 'plant_sim' died (exit code 1)"),
    ("controller SIGINT mid-run (exit 0), the plant then aborts", [ex(CTRL, 0, 50.0), ex(PLANT, 1, 55.4)], PLANT,
     55.4, "failed", EXIT_FAILED, "node 'plant_sim' died (exit code 1) ('controller' had ended with exit 0)"),
    ("controller SIGKILL", [ex(CTRL, -9, 50.0)], PLANT, 50.0, "failed", EXIT_FAILED, "died (exit code -9)"),
    ("reference SIGTERM", [ex(REF, 143, 50.0)], PLANT, 50.0, "failed", EXIT_FAILED, "'reference' died (exit code 143)"),
    ("a death before the plant's exit 0 counts", [ex(CTRL, 1, 99.9), ex(PLANT, 0, 100.0)], PLANT, 100.0,
     "failed", EXIT_FAILED, "node 'controller' died (exit code 1)"),
    ("a death after the plant's exit 0 does not", [ex(PLANT, 0, 100.0), ex(CTRL, 1, 100.1)], PLANT, 100.1,
     "complete", 0, "finished the scenario"),
    ("nothing yet", [], PLANT, 1e6, None, None, ""),
    ("launcher stopped (SIGTERM)", [Stop("SIGTERM", 143, 20.0)], PLANT, 20.0, "stopped", 143,
     "SIGTERM: stopping the graph (exit 143)"),
    ("Ctrl-C, then the nodes' SIGINT exits", [Stop("SIGINT", 130, 20.0), ex(CTRL, 0, 20.2), ex(PLANT, 0, 20.3)],
     PLANT, 20.3, "stopped", 130, "SIGINT"),
    ("Ctrl-C after a node ended", [ex(REF, 0, 20.0), Stop("SIGINT", 130, 21.0)], PLANT, 21.0, "stopped", 130,
     "SIGINT"),
    ("Ctrl-C after the end changes nothing", [ex(PLANT, 0, 20.0), Stop("SIGINT", 130, 20.1)], PLANT, 20.1,
     "complete", 0, "finished the scenario"),
    ("no simulator: the controller ends the run", [ex(CTRL, 0, 30.0)], CTRL, 30.0, "complete", 0,
     "controller finished the scenario"),
    ("no simulator: the reference first", [ex(REF, 0, 29.0), ex(CTRL, 0, 30.0)], CTRL, 30.0, "complete", 0,
     "controller finished the scenario"),
]


@pytest.mark.parametrize(("events", "last", "now", "kind", "code", "words"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_the_rule_over_event_orders(events, last, now, kind, code, words):
    verdict = run_end(events, last, now)
    if kind is None:
        assert verdict is None
        return
    assert (verdict.kind, verdict.exit_code) == (kind, code), verdict
    assert words in verdict.message
    assert "\n" not in verdict.message


def test_a_failure_message_says_the_graph_is_torn_down_and_a_stop_its_exit_code():
    assert run_end([ex(CTRL, 0, 0.0)], PLANT, 2 * G).message.endswith(f"{G:g} s later: tearing the graph down")
    assert run_end([Stop("SIGHUP", 129, 0.0)], PLANT, 0.0).message == "SIGHUP: stopping the graph (exit 129)"


def test_the_grace_is_the_callers_to_choose():
    events = [ex(REF, 0, 0.0)]
    assert run_end(events, PLANT, 4.0, grace=5.0) is None
    assert run_end(events, PLANT, 5.5, grace=5.0).kind == "failed"


def test_the_plant_has_longer_than_its_own_peer_timeout():
    """A controller gone early is reported by the plant (exit 1, the run written as aborted) first."""
    assert G > 5.0 + 1.0


def test_a_run_log_gives_its_verdict_once_and_ignores_what_comes_after():
    log = RunLog(PLANT, grace=10.0)
    assert log.add(ex(REF, 0, 1.0)) is None
    assert log.check(5.0) is None
    verdict = log.add(ex(PLANT, 0, 6.0))
    assert verdict.kind == "complete"
    assert log.add(ex(CTRL, 1, 6.5)) is None and log.check(100.0) is None
    assert log.verdict is verdict and len(log.events) == 2
    assert log.exited(REF) and log.exited(PLANT) and not log.exited(CTRL)


def test_a_run_log_decides_on_the_grace_without_a_new_event():
    log = RunLog(PLANT, grace=10.0)
    log.add(ex(CTRL, 0, 1.0))
    assert log.check(10.9) is None
    assert log.check(11.1).kind == "failed"
    assert log.check(12.0) is None, "decided once"


def test_a_stop_recorded_after_the_end_is_ignored():
    log = RunLog(PLANT)
    log.add(ex(PLANT, 0, 1.0))
    assert log.add(Stop("SIGINT", 1, 2.0)) is None
    assert log.verdict.kind == "complete"


def test_the_waiting_line_names_the_node_the_last_node_and_the_grace():
    assert waiting(ex(REF, 0, 1.0), PLANT, 30.0) == (
        "reference finished its part of the run (exit 0); waiting for plant_sim (at most 30 s)")


def test_the_launchers_import_the_rule_not_their_own():
    """One rule: launcher.py and sim.launch.py both call auv_bringup.run_end."""
    from pathlib import Path

    import auv_bringup.launcher as launcher

    src = Path(launcher.__file__).parent.parent / "launch" / "sim.launch.py"
    assert launcher.RunLog is RunLog
    text = src.read_text()
    assert "from auv_bringup.run_end import" in text and "RunLog(" in text
    assert "returncode == 0" not in text, "the launch file decides nothing itself"


class Clock:
    """launcher.time for the tests: sleep() moves monotonic() on, at once."""

    def __init__(self) -> None:
        self.now = 0.0

    def monotonic(self) -> float:
        return self.now

    def sleep(self, s: float) -> None:
        self.now += s


class FakeGraph:
    """A Graph whose nodes exit at given times with given codes."""

    def __init__(self, clock: Clock, exits: dict[str, tuple[float, int]]) -> None:
        self.clock, self.exits, self.lines, self.calls = clock, exits, [], []

    def exited(self) -> dict[str, int]:
        return {n: code for n, (at, code) in self.exits.items() if at <= self.clock.now}

    def say(self, name: str, line: str) -> None:
        self.lines.append(f"[{name}] {line}")

    def settle(self, timeout: float, keep: str) -> None:
        self.calls.append("settle")

    def stop(self, timeout: float) -> None:
        self.calls.append("stop")


def supervise(exits: dict[str, tuple[float, int]], monkeypatch, stop_at: float | None = None, last: str = PLANT):
    import signal

    from auv_bringup import launcher

    clock = Clock()
    monkeypatch.setattr(launcher, "time", clock)
    graph = FakeGraph(clock, exits)
    stop = (lambda: signal.SIGTERM if clock.now >= stop_at else None) if stop_at is not None else (lambda: None)
    code = launcher.supervise(graph, stop, 5.0, last)
    return code, graph, clock.now


def test_auv_launch_waits_for_the_plant_after_the_reference_and_controller_ended(monkeypatch):
    code, graph, _ = supervise({REF: (10.0, 0), CTRL: (10.01, 0), PLANT: (11.0, 0)}, monkeypatch)
    assert code == 0
    assert graph.calls == ["settle", "stop"]
    assert "[launch] reference finished its part of the run (exit 0); waiting for plant_sim (at most 30 s)" in graph.lines
    assert graph.lines[-1] == "[launch] plant_sim finished the scenario: stopping the graph"


def test_auv_launch_fails_when_the_plant_does_not_follow_within_the_grace(monkeypatch):
    code, graph, now = supervise({CTRL: (10.0, 0), PLANT: (100.0, 0)}, monkeypatch)
    assert code == EXIT_FAILED and "settle" not in graph.calls
    assert 10.0 + G < now < 11.0 + G
    assert graph.lines[-1].startswith("[launch] ERROR: node 'controller' ended (exit 0) and plant_sim had not finished")


def test_auv_launch_names_a_dead_node(monkeypatch):
    code, graph, _ = supervise({CTRL: (3.0, -9), PLANT: (50.0, 0)}, monkeypatch)
    assert code == EXIT_FAILED
    assert graph.lines[-1] == "[launch] ERROR: node 'controller' died (exit code -9): tearing the graph down"


def test_auv_launch_sees_a_failure_before_a_finish_in_the_same_poll(monkeypatch):
    code, graph, _ = supervise({CTRL: (3.0, 1), PLANT: (3.0, 0)}, monkeypatch)
    assert code == EXIT_FAILED


def test_auv_launch_stopped_by_a_signal_exits_128_plus_it(monkeypatch):
    code, graph, _ = supervise({PLANT: (100.0, 0)}, monkeypatch, stop_at=7.0)
    assert code == 143
    assert graph.lines[-1] == "[launch] SIGTERM: stopping the graph (exit 143)"


def test_auv_launch_without_the_simulator_ends_with_the_controller(monkeypatch):
    code, graph, _ = supervise({REF: (30.0, 0), CTRL: (31.0, 0)}, monkeypatch, last=CTRL)
    assert code == 0 and graph.lines[-1] == "[launch] controller finished the scenario: stopping the graph"
