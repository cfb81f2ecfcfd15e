"""The floor under the graph's realtime latency: a bare rclpy round trip between two processes.

Prints its figures; not a test. One process sends a ``Vector3Stamped`` and an echo process
answers it at once, with the graph's own QoS, executor, frozen heap and Fast DDS settings
(ROS_DOMAIN_ID 38, localhost discovery). Two cadences:

* back to back: the next ping leaves as soon as the pong is in (both processes stay busy);
* at the control rate (20 Hz, the graph's 0.05 s step): between pings both processes
  sleep, as the graph's nodes do, so every hop pays the wake-up of a sleeping process.

A measurement-to-command latency is one such round trip plus the plant's publish and the
controller's step, so its p50 cannot be below the 20 Hz round trip's p50 here.

    .venv/bin/python benchmarks/bench_pingpong.py [--seconds 20] [--poll]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from auv_bringup.launcher import child_env

DOMAIN = 38


def echo(poll: bool) -> None:
    """The echo process: every ping back on ``pong`` with its stamp, until killed.

    ``poll``: its executor waits with timeout 0 in a loop, never sleeping (Fast DDS's
    receive thread still sleeps until a sample comes)."""
    import rclpy
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.executors import ExternalShutdownException

    from auv_graph.ros_io import PUBLISH_QOS, STATE_QOS
    from auv_graph.step_executor import StepExecutor, freeze_heap

    rclpy.init()
    node = rclpy.create_node("echo")
    pub = node.create_publisher(Vector3Stamped, "pong", PUBLISH_QOS)
    node.create_subscription(Vector3Stamped, "ping", pub.publish, STATE_QOS)
    executor = StepExecutor()
    executor.add_node(node)
    freeze_heap()
    try:
        while True:
            executor.spin_once(0.0 if poll else None)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass


def round_trips(seconds: float, period: float | None) -> np.ndarray:
    """Round-trip times [ms]; ``period`` None: back to back, else one ping per period."""
    import rclpy
    from geometry_msgs.msg import Vector3Stamped

    from auv_graph.ros_io import PUBLISH_QOS, STATE_QOS, stamp_ns, vector3
    from auv_graph.step_executor import StepExecutor, freeze_heap

    node = rclpy.create_node("ping")
    pub = node.create_publisher(Vector3Stamped, "ping", PUBLISH_QOS)
    rtt: list[float] = []

    def send() -> None:
        pub.publish(vector3(time.monotonic_ns(), "ned", 0.0, 0.0))

    def on_pong(msg: Vector3Stamped) -> None:
        rtt.append((time.monotonic_ns() - stamp_ns(msg)) * 1e-6)
        if period is None:
            send()

    sub = node.create_subscription(Vector3Stamped, "pong", on_pong, STATE_QOS)
    executor = StepExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 30.0
    while (pub.get_subscription_count() == 0 or sub.get_publisher_count() == 0) and time.monotonic() < deadline:
        executor.spin_once(0.05)
    if pub.get_subscription_count() == 0:
        raise SystemExit("the echo process never connected")
    freeze_heap()
    if period is None:
        send()
    else:
        node.create_timer(period, send)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(0.01)
    executor.shutdown()
    node.destroy_node()
    return np.asarray(rtt[10:])


def describe(name: str, rtt: np.ndarray, seconds: float) -> str:
    p50, p90, p99 = np.percentile(rtt, [50, 90, 99])
    return (f"{name}: {rtt.size} round trips ({rtt.size / seconds:.0f}/s), p50 {p50:.2f} ms, p90 {p90:.2f} ms, "
            f"p99 {p99:.2f} ms, max {rtt.max():.1f} ms")


@contextmanager
def echo_process(poll: bool = False) -> Iterator[dict[str, str]]:
    """The echo process and rclpy in this one, on DOMAIN with the graph's settings; the env."""
    env = child_env(DOMAIN)
    os.environ.update({k: env[k] for k in env if k.startswith(("ROS_", "RMW_"))})
    proc = subprocess.Popen([sys.executable, __file__, "--echo"] + (["--poll"] if poll else []), env=env)
    import rclpy

    rclpy.init()
    try:
        yield env
    finally:
        rclpy.shutdown()
        proc.terminate()
        proc.wait(timeout=10)


def back_to_back_rate(seconds: float) -> float:
    """Round trips per second, back to back, for ``seconds`` (what bench_graph.py compares with)."""
    with echo_process():
        return round_trips(seconds, None).size / seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="per cadence")
    ap.add_argument("--poll", action="store_true", help="the echo process busy-polls instead of sleeping")
    ap.add_argument("--echo", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.echo:
        echo(args.poll)
        return
    with echo_process(args.poll) as env:
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
              f"RMW_FASTRTPS_PUBLICATION_MODE={env['RMW_FASTRTPS_PUBLICATION_MODE']}"
              f"{'; the echo busy-polls' if args.poll else ''}")
        print(describe("back to back", round_trips(args.seconds, None), args.seconds))
        print(describe("at 20 Hz", round_trips(args.seconds, 0.05), args.seconds))


if __name__ == "__main__":
    main()
