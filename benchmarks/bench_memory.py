"""Memory over a long lockstep run: each node's resident set size over 72,000 steps.

Prints its figures; not a test. Runs the real graph (through :mod:`auv_bringup.launcher`) on
ROS_DOMAIN_ID 38, localhost discovery: a one-hour yaw run at 0.05 s (72,000 steps), each
node's VmRSS sampled every second from /proc. Target (issue 15): bounded memory, no growth once
the run is under way: the plant's run log goes to disk as it runs (``series.spool``; before, it
grew with the run: 146.5 → 158.3 MB, and before issue 15's first part, with each step's whole
status, 175 → 365 MB).

    python benchmarks/bench_memory.py [--duration 3600] [--kind pid-tuned]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import yaml
from bench_graph import check_complete

from auv_bringup.launcher import PLANT, Graph, GraphOptions, child_env, node_specs

DOMAIN = 38
SCENARIO = {"name": "memory", "channel": "yaw",
            "reference": {"kind": "sine", "amplitude": 0.349, "period": 60.0},
            "disturbance": {"yaw_moment_sigma": 5.0, "noise_yaw": 0.003}, "seed": 1}
"""Stable for the whole hour (10 N·m, the other benchmarks' moment, diverges the PID near 113 s)."""
GAINS = {"pid-tuned": {"gains": {"yaw": {"kp": 3.0, "ki": 0.3, "kd": 3.0}}}}


def rss_mb(pid: int) -> float | None:
    """VmRSS of a process [MB] (None once it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3600.0, help="run length [s] (default 3600: 72,000 steps)")
    ap.add_argument("--kind", default="pid-tuned", help="controller kind (default pid-tuned)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        scn = tmp / "memory.yaml"
        scn.write_text(yaml.safe_dump(SCENARIO | {"duration": args.duration,
                                                  "controller": {"kind": args.kind, **GAINS.get(args.kind, {})}}))
        specs = node_specs(GraphOptions(scenario=scn, mode="lockstep", out=tmp / "out"))
        log_path = tmp / "graph.log"
        with open(log_path, "w") as log:
            graph = Graph(specs, child_env(DOMAIN) | {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}, out=log)
            graph.start()
            try:
                samples = sample(graph, log_path)
            finally:
                graph.stop(5.0)
        out = tmp / "out"
        check_complete(str(scn), json.loads((out / "graph.json").read_text()),
                       json.loads((out / "metrics.json").read_text()), args.duration, "lockstep")
    steps = int(round(args.duration / 0.05))
    print(f"{args.kind}, {steps:,} lockstep steps; VmRSS [MB] at 'graph ready', 1/4, 1/2, 3/4 and the end "
          "of the run, and the growth from 1/4 to the end:")
    for name, series in samples.items():
        if len(series) < 5:
            print(f"  {name:12s} too few samples ({len(series)})")
            continue
        q = [series[int(i * (len(series) - 1) / 4)] for i in range(5)]
        print(f"  {name:12s} " + "  ".join(f"{v:7.1f}" for v in q) + f"   growth {q[-1] - q[1]:+.1f} MB")
    return 0


def sample(graph: Graph, log: Path) -> dict[str, list[float]]:
    """Every node's VmRSS once a second from 'graph ready' to the plant's finish."""
    while "graph ready" not in log.read_text():
        if graph.exited():
            raise RuntimeError(f"graph did not start: {log.read_text()}")
        time.sleep(0.1)
    pids = {name: p.pid for name, p in graph.procs.items()}
    out: dict[str, list[float]] = {name: [] for name in pids}
    while PLANT not in graph.exited() and "finished" not in log.read_text():
        for name, pid in pids.items():
            if (v := rss_mb(pid)) is not None:
                out[name].append(v)
        time.sleep(1.0)
    return out


if __name__ == "__main__":
    raise SystemExit(main())
