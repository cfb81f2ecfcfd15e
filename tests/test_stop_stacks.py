"""A node's stop signal at its worst moments (issue 27.2). One that comes while rclpy converts a
taken message to Python ends the reference with 143, no traceback. A node stuck when its signal
comes, even in a C call that holds the GIL (here: it waits for a C mutex it holds, which no signal
ends), still leaves every thread's stack and ends with a defined exit code: faulthandler's C handler
and C timer, armed by ``StopSignals.watch`` before any signal, with rclpy's signal handler in the
chain as in a node. Real processes; ROS_DOMAIN_ID 60 (the stuck scripts make no participant:
``rclpy.init`` alone joins no domain)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from geometry_msgs.msg import Vector3Stamped
from graph_util import VENV, node_args, ros_env, ros_node, scenario, spin_until

pytestmark = [pytest.mark.ros]
DOMAIN = 60
SIGTERM_IN_CONVERSION = """
import os, signal
from geometry_msgs.msg import Vector3Stamped

_init = Vector3Stamped.__init__


def _init_with_sigterm(self, **kwargs):
    Vector3Stamped.__init__ = _init
    os.kill(os.getpid(), signal.SIGTERM)
    _init(self, **kwargs)


Vector3Stamped.__init__ = _init_with_sigterm
"""
"""A sitecustomize for the reference: SIGTERM the first time rclpy makes a Vector3Stamped, which
it does to convert the first taken ``cmd/fins`` message, so the signal's Python handler runs
inside that conversion (once in ~60 stops of a running reference, in a loop of 470)."""
STUCK_LINE = "lib.pthread_mutex_lock(mutex)  # locked already: stuck from before the signal, for good"
SCRIPT = "\n".join((
    "import ctypes",
    "import rclpy",
    "from auv_graph import startup",
    "startup.EXIT_BACKSTOP_S, startup.GIL_STUCK_S, startup.HEARTBEAT_S = 1.0, 2.0, 0.2",
    "stop = startup.StopSignals()",
    "rclpy.init()",
    "stop.watch()",
    "lib, mutex = ctypes.{lib}(None), ctypes.create_string_buffer(64)",
    "lib.pthread_mutex_lock(mutex)",
    "print('ready', flush=True)",
    STUCK_LINE,
))


@pytest.mark.timeout(120)
def test_a_sigterm_that_comes_while_the_reference_converts_a_message_exits_143_without_a_traceback(tmp_path):
    """The old code raised its Interrupted there, and pybind11 turned it into a RuntimeError ('Unable
    to convert call argument'): a traceback and exit 1. A spinning node is disarmed now: rclpy's
    handler ends the spin."""
    (tmp_path / "sitecustomize.py").write_text(SIGTERM_IN_CONVERSION)
    env = ros_env(DOMAIN) | {"PYTHONPATH": str(tmp_path)}
    argv = [str(VENV / "bin" / "reference"), "--ros-args", "-r", "__ns:=/auv",
            *node_args(scenario(tmp_path, "conv"), "realtime")]
    with open(tmp_path / "reference.log", "w") as log:
        ref = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        with ros_node(DOMAIN) as (node, executor):
            pub = node.create_publisher(Vector3Stamped, "cmd/fins", 10)
            ended = spin_until(executor, lambda: pub.publish(Vector3Stamped()) or ref.poll() is not None, 90)
        code = ref.wait(timeout=30)
    finally:
        ref.kill()
        ref.wait()
    log = (tmp_path / "reference.log").read_text()
    assert ended and code == 143, log
    assert "steps ahead on" in log and "Traceback" not in log and "RuntimeError" not in log, log


def _until_blocked_in_a_futex(pid: int, settle_s: float = 0.5, timeout_s: float = 20.0) -> None:
    """Wait until the main thread sleeps in the futex syscall (202 on x86-64) through ``settle_s`` of
    samples: in the stuck call, not on its way there after 'ready' (a signal then finds it a line
    early), and not in a wait for the GIL, which lasts one switch interval (5 ms)."""
    syscall = Path(f"/proc/{pid}/task/{pid}/syscall")
    deadline, since = time.monotonic() + timeout_s, None
    while time.monotonic() < deadline:
        blocked = syscall.read_text().split()[0] == "202"
        since = (since or time.monotonic()) if blocked else None
        if since is not None and time.monotonic() - since >= settle_s:
            return
        time.sleep(0.02)
    raise AssertionError(f"the stuck script's main thread never blocked in a futex within {timeout_s} s")


def _stuck_node(tmp_path, lib: str) -> tuple[int, str, float]:
    """The script's exit code, its stderr and the seconds from its SIGTERM to its end."""
    script = tmp_path / "stuck.py"
    script.write_text(SCRIPT.format(lib=lib) + "\n")
    proc = subprocess.Popen([sys.executable, str(script)], env=ros_env(DOMAIN), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        _until_blocked_in_a_futex(proc.pid)
        sent = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        return proc.returncode, err, time.monotonic() - sent
    finally:
        proc.kill()
        proc.wait()


@pytest.mark.timeout(90)
def test_a_node_stuck_in_a_c_call_that_releases_the_gil_ends_143_with_its_stacks_at_the_signal(tmp_path):
    """The backstop thread runs: exit 143 after EXIT_BACKSTOP_S, with the stacks faulthandler wrote
    in the C handler at the signal (where the main thread was), then the stacks now."""
    code, err, took = _stuck_node(tmp_path, "CDLL")
    assert code == 143 and took < 10, err
    at_signal, _, now = err.partition("[exit-backstop] now:")
    assert "[exit-backstop] at the signal:" in at_signal and now, err
    where = f'stuck.py", line {SCRIPT.count(chr(10)) + 1} in <module>'
    assert where in at_signal and where in now, err


@pytest.mark.timeout(90)
def test_a_node_stuck_in_a_c_call_that_holds_the_gil_ends_1_with_every_stack(tmp_path):
    """No Python thread runs again (the old code: no backstop, no exit, nothing said): faulthandler's
    C timer, which the backstop thread re-arms while it can run, dumps every thread, main's stuck
    frame too, and exits 1 within GIL_STUCK_S, the signal's handlers never run."""
    code, err, took = _stuck_node(tmp_path, "PyDLL")
    assert code == 1 and took < 10, err
    assert "Timeout (0:00:02)!" in err and "exit-backstop" not in err, err
    assert f'stuck.py", line {SCRIPT.count(chr(10)) + 1} in <module>' in err, err
