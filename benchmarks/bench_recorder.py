"""Recorder throughput: messages per second recorded with zero loss.

A publisher process sends geometry_msgs/Vector3Stamped on one topic (reliable, keep-last
``--pub-depth``) at a paced target rate for a fixed time; a ``recorder`` process records it. At the
end the publisher waits for every message to be acknowledged, the recorder is stopped
with SIGINT, and the bag's message count is compared with the published count.

    python benchmarks/bench_recorder.py [--duration 60] [--rate 10000] [--topics 1]

Prints figures; the exit code is 0 whether or not the target is met (it is a measurement).
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PUBLISHER = r"""
import sys, time, rclpy
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import Vector3Stamped
rate, duration, ntopics, depth = (float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]),
                                  int(sys.argv[4]))
rclpy.init()
node = rclpy.create_node("bench_publisher")
qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
pubs = [node.create_publisher(Vector3Stamped, f"/bench/t{i}", qos) for i in range(ntopics)]
deadline = time.monotonic() + 20
while any(p.get_subscription_count() == 0 for p in pubs) and time.monotonic() < deadline:
    time.sleep(0.05)
msg = Vector3Stamped()
msg.header.frame_id = "bench"
sent, blocked, t0 = 0, 0.0, time.monotonic()
batch = max(1, int(rate / 1000))
while True:
    now = time.monotonic() - t0
    if now >= duration:
        break
    due = int(now * rate)
    while sent < due:
        for _ in range(min(batch, due - sent)):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(sent, 1000000000)
            msg.vector.x = float(sent)
            start = time.monotonic()
            pubs[sent % ntopics].publish(msg)
            blocked = max(blocked, time.monotonic() - start)
            sent += 1
    time.sleep(0.0005)
elapsed = time.monotonic() - t0
for p in pubs:
    p.wait_for_all_acked(Duration(seconds=10))
print(f"{sent} {elapsed:.3f} {blocked:.4f}", flush=True)
"""


def ros_env(domain: int) -> dict[str, str]:
    venv = Path(sys.executable).resolve().parent.parent
    env = dict(os.environ)
    env.setdefault("AMENT_PREFIX_PATH", str(venv))
    env["PATH"] = f"{venv / 'bin'}:{env.get('PATH', '')}"
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


def bag_count(bag: Path) -> int:
    from auv_bag import metadata

    return metadata.read(bag).message_count


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a live process, from /proc."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run(rate: float, duration: float, topics: int, domain: int, compression: str,
        depth: int, extra: list[str]) -> dict:
    env = ros_env(domain)
    with tempfile.TemporaryDirectory(prefix="bench_recorder_") as tmp:
        bag = Path(tmp) / "bench"
        recorder = subprocess.Popen(
            [sys.executable, "-m", "auv_bag.recorder_node", "-o", str(bag), "--regex",
             "^/bench/", "--compression", compression, *extra], env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            time.sleep(1.0)
            cpu0 = cpu_seconds(recorder.pid)
            out = subprocess.run([sys.executable, "-c", PUBLISHER, str(rate), str(duration),
                                  str(topics), str(depth)], env=env, capture_output=True,
                                 text=True, timeout=duration + 60, check=True).stdout.split()
            cpu1 = cpu_seconds(recorder.pid)
        finally:
            recorder.send_signal(signal.SIGINT)
            _, err = recorder.communicate(timeout=60)
        if recorder.returncode != 0:
            raise RuntimeError(f"recorder failed ({recorder.returncode}):\n{err}")
        sent, elapsed, blocked = int(out[0]), float(out[1]), float(out[2])
        recorded = bag_count(bag)
        size = sum(f.stat().st_size for f in bag.glob("*.mcap"))
    return {"sent": sent, "elapsed": elapsed, "recorded": recorded, "size": size,
            "cpu": cpu1 - cpu0, "blocked": blocked}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="seconds (default 60)")
    parser.add_argument("--rate", type=float, default=10000.0,
                        help="target messages/s in total (default 10000)")
    parser.add_argument("--topics", type=int, default=1, help="topics to spread them over")
    parser.add_argument("--compression", default="zstd", choices=("zstd", "lz4", "none"))
    parser.add_argument("--pub-depth", type=int, default=10000,
                        help="publisher keep-last depth (default 10000): how long a stall of "
                        "DDS acknowledgements the publisher rides out before it drops")
    parser.add_argument("--qos-depth", type=int, default=10000,
                        help="the recorder's subscription depth (its --qos-depth, default 10000)")
    parser.add_argument("--domain", type=int, default=59, help="ROS_DOMAIN_ID (default 59)")
    args = parser.parse_args()
    extra = ["--qos-depth", str(args.qos_depth)]
    r = run(args.rate, args.duration, args.topics, args.domain, args.compression, args.pub_depth,
            extra)
    lost = r["sent"] - r["recorded"]
    print(f"recorder benchmark: {args.topics} topic(s) of geometry_msgs/Vector3Stamped, "
          f"{args.compression}, reliable, publisher depth {args.pub_depth}, recorder depth "
          f"{args.qos_depth}, "
          f"{os.cpu_count()} CPUs")
    print(f"  target rate        {args.rate:10.0f} msg/s for {args.duration:g} s")
    print(f"  published          {r['sent']:10d} msgs in {r['elapsed']:.2f} s "
          f"= {r['sent'] / r['elapsed']:10.0f} msg/s")
    print(f"  recorded           {r['recorded']:10d} msgs  (lost {lost}, "
          f"{100.0 * lost / max(r['sent'], 1):.4f} %)")
    print(f"  sustained, 0 loss  {'yes' if lost == 0 else 'NO'} at "
          f"{r['recorded'] / r['elapsed']:.0f} msg/s")
    print(f"  longest publish()  {1000 * r['blocked']:10.1f} ms (DDS flow control on the publisher)")
    print(f"  recorder CPU       {r['cpu']:.1f} s over the run "
          f"({100.0 * r['cpu'] / r['elapsed']:.0f} % of one core)")
    print(f"  bag size           {r['size'] / 1e6:.2f} MB "
          f"({r['size'] / max(r['recorded'], 1):.1f} B/msg)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
