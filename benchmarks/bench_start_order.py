"""All six start orders of the realtime graph, 5 s between the nodes (as a user typing three
``ros2 run`` commands): each run's stability, RMSE and its largest heading error in the first
10 s beyond the shaped reference (the issue's target: below 2°).

    python benchmarks/bench_start_order.py [--gap 5] [--duration 30] [--domain 57]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import yaml

from auv_bringup.start_order import ORDERS, start_in_order

SCENARIO = {"name": "start-order", "channel": "yaw",
            "reference": {"kind": "mission", "legs": [[12.0, 0.0], [18.0, 0.35]]},
            "controller": {"kind": "rnf"}, "initial": {"psi": 0.2},
            "disturbance": {"yaw_moment_sigma": 10.0, "noise_yaw": 0.00035}, "seed": 1,
            "metrics": {"settle_time": 5.0}}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gap", type=float, default=5.0, help="seconds between node starts (default 5)")
    ap.add_argument("--duration", type=float, default=30.0, help="run length [s] (default 30)")
    ap.add_argument("--domain", type=int, default=57, help="ROS_DOMAIN_ID (default 57)")
    args = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    worst, failed = 0.0, []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scn.yaml"
        path.write_text(yaml.safe_dump(SCENARIO | {"duration": args.duration}))
        for i, order in enumerate(ORDERS):
            r = start_in_order(path, order, args.gap, Path(tmp) / f"run{i}", args.domain)
            m, first = r["metrics"], math.degrees(r["first_error"])
            worst = max(worst, first)
            if r["exit"] != 0:
                failed.append(f"{' -> '.join(order)} (exit {r['exit']})")
            print(f"{' -> '.join(order):36s} exit {r['exit']}  stable {m['stable']}  RMSE {math.degrees(m['rmse']):.3f}°"
                  f"  first 10 s error {first:.2f}° beyond the shaped reference", flush=True)
    print(f"worst first-10-s error: {worst:.2f}° (target < 2°)")
    if failed:
        print(f"bench_start_order: {len(failed)} start order(s) did not end their run: {', '.join(failed)}; "
              "their figures are not of a whole run")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
