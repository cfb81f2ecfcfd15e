"""Offline closed-loop speed: control steps per second per controller kind, and the suite's wall time.

Prints its figures; not a test. `python benchmarks/bench_offline.py [--suite] [--kinds ...]`.
"""

from __future__ import annotations

import argparse
import os
import time

from auv_experiments.closed_loop import run
from auv_experiments.suite import BASELINE_KINDS, build_suite, run_many, scenario_for
from auv_rnf_controller import kinds as kinds_table


def steps_per_second(kind: str, channel: str = "yaw", duration: float = 300.0) -> float:
    """Control steps per wall second of one run; SystemExit if it did not fly every step (it ended early or
    left the plant's range: the figure would time a shorter run) or, but for the open loop, was not stable."""
    scn = scenario_for(channel, "sine", {"kind": kind}, 1, duration=duration)
    t0 = time.perf_counter()
    res = run(scn)
    wall = time.perf_counter() - t0
    steps, want = len(res.series["t"]), round(duration / scn.control_dt)
    m = res.metrics
    if steps != want or m.get("diverged") or (kind != "none" and not m["stable"]):
        raise SystemExit(f"bench_offline: {kind} on {channel} flew {steps} of {want} steps "
                         f"(diverged {m.get('diverged')}, stable {m['stable']}): not the run this figure is of")
    return steps / wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", default=",".join(BASELINE_KINDS + ("rnf",)))
    ap.add_argument("--suite", action="store_true", help="also time the whole paper suite")
    args = ap.parse_args()
    kinds = args.kinds.split(",")
    print(f"machine: {os.cpu_count()} cores")
    print("offline loop, pitch channel, 300 s at 0.05 s control / 0.01 s plant (5 plant steps per control step)")
    for kind in kinds:
        if kind not in kinds_table.installed():
            print(f"  {kind:13s} not installed (installed: {', '.join(kinds_table.names())})")
            continue
        sps = steps_per_second(kind, "pitch")
        print(f"  {kind:13s} {sps:10.0f} control steps/s  ({sps * 0.05:6.0f} x real time)")
    if args.suite:
        scns = build_suite(kinds)
        t0 = time.perf_counter()
        rows = run_many(scns, progress=False)
        wall = time.perf_counter() - t0
        if len(rows) != len(scns):
            raise SystemExit(f"bench_offline: the suite gave {len(rows)} rows for {len(scns)} runs")
        print(f"paper suite: {len(scns)} runs of 600 s, kinds {kinds}: {wall:.1f} s wall on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
