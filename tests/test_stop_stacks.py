"""A node stuck when its stop signal comes, even in a C call that holds the GIL, still leaves every
thread's stack and ends with a defined exit code (issue 27.2; here it waits for a C mutex it holds:
a signal does not end that wait): faulthandler's C handler and C timer,
armed by ``StopSignals.watch`` before any signal, with rclpy's signal handler in the chain as in a
node. Real processes on ROS_DOMAIN_ID 77."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
from graph_util import ros_env

pytestmark = [pytest.mark.ros]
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


def _stuck_node(tmp_path, lib: str) -> tuple[int, str, float]:
    """The script's exit code, its stderr and the seconds from its SIGTERM to its end."""
    script = tmp_path / "stuck.py"
    script.write_text(SCRIPT.format(lib=lib) + "\n")
    proc = subprocess.Popen([sys.executable, str(script)], env=ros_env(77), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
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
