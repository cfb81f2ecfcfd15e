"""Support for the bag tests (no tests here): ROS environments, node processes, and a
publisher process that sends known messages on the AUV topics.

Run as a script it is that publisher:
``python tests/test_bag_support.py --rate 200 --count 300 [--frame-bytes N]``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

TOPICS = {
    "/auv/state/attitude": "geometry_msgs/msg/Vector3Stamped",
    "/auv/state/depth": "geometry_msgs/msg/PointStamped",
    "/auv/reference/yaw": "std_msgs/msg/Float64",
}
HERE = Path(__file__).resolve()


def ros_env(domain: int) -> dict[str, str]:
    """Environment for a node process on its own domain, discovery on this host only."""
    env = dict(os.environ)
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    env["PATH"] = f"{Path(sys.prefix) / 'bin'}:{env.get('PATH', '')}"
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


class Processes:
    """Started processes, each logging to a file; whatever is left is killed at exit."""

    def __init__(self, env: dict[str, str], log_dir: Path) -> None:
        self.env = env
        self.log_dir = log_dir
        self.procs: list[subprocess.Popen] = []

    def start(self, name: str, args: list[str]) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")
        proc = subprocess.Popen([sys.executable, *args], env=self.env, stdout=log,
                                stderr=subprocess.STDOUT, text=True)
        proc.log_path = self.log_dir / f"{name}.log"
        proc.log_file = log
        self.procs.append(proc)
        return proc

    def recorder(self, bag: Path, *args: str, name: str = "recorder") -> subprocess.Popen:
        return self.start(name, ["-m", "auv_bag.recorder_node", "-o", str(bag), *args])

    def player(self, bag: Path, *args: str) -> subprocess.Popen:
        return self.start("player", ["-m", "auv_bag.player_node", str(bag), *args])

    def publisher(self, *args: str) -> subprocess.Popen:
        return self.start("publisher", [str(HERE), *args])

    def close(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=10)
            proc.log_file.close()


@contextlib.contextmanager
def processes(domain: int, log_dir: Path) -> Iterator[Processes]:
    procs = Processes(ros_env(domain), log_dir)
    try:
        yield procs
    finally:
        procs.close()


def log_text(proc: subprocess.Popen) -> str:
    proc.log_file.flush()
    return proc.log_path.read_text()


def stop(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 20.0) -> int:
    """Signal a process and wait for it; its exit code."""
    if proc.poll() is None:
        proc.send_signal(sig)
    return proc.wait(timeout=timeout)


def finish(proc: subprocess.Popen, timeout: float = 30.0) -> int:
    """Wait for a process that ends by itself; fail with its log if it does not."""
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError(f"{proc.args} did not finish:\n{log_text(proc)}") from None


def wait_for(predicate: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def expected_values(topic: str, i: int) -> dict[str, float | int | str]:
    """The fields the publisher sets in message ``i`` of ``topic``."""
    stamp = {"sec": i, "nanosec": (i * 1000) % 1_000_000_000}
    if topic == "/auv/state/attitude":
        return {**stamp, "frame_id": "ned", "x": 0.1 * i, "y": -0.2 * i, "z": 0.5 * i}
    if topic == "/auv/state/depth":
        return {**stamp, "frame_id": "ned", "x": 1.0 * i, "y": 2.0 * i, "z": 0.01 * i}
    return {"data": float(i)}


def build_messages(i: int, frame: str) -> dict[str, object]:
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from std_msgs.msg import Float64

    v, p = expected_values("/auv/state/attitude", i), expected_values("/auv/state/depth", i)
    att, depth = Vector3Stamped(), PointStamped()
    for msg in (att, depth):
        msg.header.stamp.sec, msg.header.stamp.nanosec = v["sec"], v["nanosec"]
        msg.header.frame_id = frame or "ned"
    att.vector.x, att.vector.y, att.vector.z = v["x"], v["y"], v["z"]
    depth.point.x, depth.point.y, depth.point.z = p["x"], p["y"], p["z"]
    return {"/auv/state/attitude": att, "/auv/state/depth": depth,
            "/auv/reference/yaw": Float64(data=float(i))}


def publish_main(argv: list[str]) -> int:
    """Publish ``count`` rounds (one message per topic each) at ``rate`` rounds/s, after
    every topic has a subscriber; reliable, keep last 50, like the AUV nodes."""
    import random

    import rclpy
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Float64

    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--wait", type=float, default=20.0, help="max wait for subscribers")
    parser.add_argument("--subscribers", type=int, default=1, help="subscribers to wait for")
    parser.add_argument("--frame-bytes", type=int, default=0,
                        help="random frame_id of this many characters (hard to compress)")
    args = parser.parse_args(argv)
    rclpy.init()
    node = rclpy.create_node("bag_test_publisher")
    types = {"/auv/state/attitude": Vector3Stamped, "/auv/state/depth": PointStamped,
             "/auv/reference/yaw": Float64}
    pubs = {t: node.create_publisher(cls, t, QoSProfile(depth=50)) for t, cls in types.items()}
    deadline = time.monotonic() + args.wait
    while any(p.get_subscription_count() < args.subscribers for p in pubs.values()):
        if time.monotonic() > deadline:
            print("no subscribers", flush=True)
            return 3
        time.sleep(0.02)
    print("subscribed", flush=True)
    rng = random.Random(1)
    t0 = time.monotonic()
    for i in range(args.count):
        frame = "".join(rng.choices("0123456789abcdef", k=args.frame_bytes))
        for topic, msg in build_messages(i, frame).items():
            pubs[topic].publish(msg)
        delay = t0 + (i + 1) / args.rate - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    for pub in pubs.values():
        pub.wait_for_all_acked(Duration(seconds=10))
    print(f"published {args.count}", flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(publish_main(sys.argv[1:]))
