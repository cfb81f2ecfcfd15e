"""Sweeps locally and on a Dask LocalCluster: the paper suite's wall time and runs/s, the cluster
path's per-task overhead, the scaling from 1 to 2 workers, and what the full studies would take
on a 64-core cluster from the measured CPU per simulated second.

Prints its figures; not a test. ``python benchmarks/bench_sweep.py [--duration 120] [--seeds 1]
[--cores 64]`` (docs/performance.md).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections import defaultdict

from auv_experiments import adaptation as ad
from auv_experiments import bandwidth as bw
from auv_experiments import factor_study as fs
from auv_experiments import study
from auv_experiments.executor import LOCAL, DaskExecutor, LocalPool
from auv_experiments.suite import BASELINE_KINDS, build_suite, run_cost, run_many


def timed_run(scn) -> dict:
    """A suite row with the CPU the run took in its worker."""
    from auv_experiments.closed_loop import run

    t0 = time.process_time()
    row = run(scn).metrics
    return row | {"cpu_s": time.process_time() - t0}


def nothing(scn) -> str:
    return scn.name


def _bits(row: dict) -> str:
    """A row without its CPU time, floats by their repr (NaN equal to NaN)."""
    return json.dumps({k: v for k, v in row.items() if k != "cpu_s"}, sort_keys=True, default=repr)


def sweep(executor, scns) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    rows = run_many(scns, progress=False, runner=timed_run, executor=executor)
    return time.perf_counter() - t0, rows


def per_task(executor, scns) -> float:
    """Wall seconds per task of a runner that does nothing: the executor's own cost."""
    t0 = time.perf_counter()
    run_many(scns, progress=False, runner=nothing, executor=executor)
    return (time.perf_counter() - t0) / len(scns)


def cpu_per_second(scns, rows) -> dict[str, float]:
    """CPU seconds per simulated second, per controller kind (the sweep's measured cost)."""
    cpu, sim = defaultdict(float), defaultdict(float)
    for scn, row in zip(scns, rows, strict=True):
        cpu[scn.controller["kind"]] += row["cpu_s"]
        sim[scn.controller["kind"]] += scn.duration
    return {k: cpu[k] / sim[k] for k in cpu}


def study_estimate(name: str, scns, cost: dict[str, float], cores: int, overhead: float) -> None:
    """A study's CPU from the measured cost, and its wall time on ``cores``: the CPU spread over the cores (at
    least its longest run), plus every task's cluster overhead one after another (as if the scheduler did them
    all in turn; an upper bound)."""
    per_run = [s.duration * cost.get(s.controller["kind"], cost["rnf"]) for s in scns]
    total = sum(per_run)
    wall = max(total / cores, max(per_run)) + overhead * len(scns)  # the overhead taken as serial: an upper bound
    sim_h = sum(s.duration for s in scns) / 3600
    print(f"  {name:40s} {len(scns):5d} runs, {sim_h:6.1f} simulated h, {total / 60:6.1f} CPU min -> "
          f"{wall:5.0f} s on {cores} cores (longest run {max(per_run):.0f} s)")


def factor_scenarios() -> list:
    """The runs of `auv factors` (settings and sources parts) at its defaults; the trainings are counted
    as 600 s RNF runs (an excitation run; pre-training adds its fit)."""
    scns = []
    for ch in fs.CHANNELS:
        for kind in fs.BASELINES:
            scns += fs.scenarios(ch, {"kind": kind})
        for s in fs.settings_for(ch):
            scns += fs.scenarios(ch, {"kind": "rnf", **s.overrides})
            if s.retrain:
                scns.append(fs.train_job(s, ch).scenario)
        for kind in fs.SOURCE_KINDS:
            scns += [scn for _, scn in fs.source_scenarios(ch, kind)]
    return scns


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=120.0, help="run length of the suite timed [s]")
    ap.add_argument("--seeds", default="1", help="comma list of seeds of the suite timed")
    ap.add_argument("--cores", type=int, default=64, help="the cluster the full studies are estimated on")
    args = ap.parse_args()
    scns = build_suite(list(BASELINE_KINDS) + ["rnf"], [int(s) for s in args.seeds.split(",")],
                       duration=args.duration)
    print(f"machine: {os.cpu_count()} cores; paper suite: {len(scns)} runs of {args.duration:g} s "
          f"({sum(run_cost(s) for s in scns) / 600:.0f} baseline-run-equivalents of 600 s)")
    results = {}
    wall, rows = sweep(LocalPool(), scns)
    results["local pool, all cores"] = wall
    overhead = {"local pool": per_task(LocalPool(), scns)}
    for workers in (1, 2):
        with DaskExecutor(LOCAL, workers=workers, log=lambda *_: None) as dask:
            run_many(scns[:2], progress=False, runner=nothing, executor=dask)  # workers up and importing
            results[f"LocalCluster, {workers} worker(s)"], cluster_rows = sweep(dask, scns)
            if workers == 2:
                overhead["LocalCluster, 2 workers"] = per_task(dask, scns * 4)
        same = all(_bits(a) == _bits(b) for a, b in zip(rows, cluster_rows, strict=True))
        print(f"  LocalCluster {workers} worker(s): rows {'identical to' if same else 'DIFFERENT from'} the local run")
        if not same:
            raise SystemExit(f"bench_sweep: the LocalCluster of {workers} worker(s) gave other rows than the local "
                             "pool: its figures would time another sweep")
    for name, wall in results.items():
        print(f"  {name:28s} {wall:7.1f} s wall  {len(scns) / wall:6.2f} runs/s")
    one, two = results["LocalCluster, 1 worker(s)"], results["LocalCluster, 2 worker(s)"]
    print(f"  scaling 1 -> 2 workers: x{one / two:.2f} (ideal x2)")
    for name, t in overhead.items():
        print(f"  per-task overhead, {name:24s} {1000 * t:7.2f} ms (a runner that does nothing)")
    cost = cpu_per_second(scns, rows)
    print("CPU per simulated second (measured above): "
          + ", ".join(f"{k} {1000 * v:.2f} ms" for k, v in sorted(cost.items())))
    print(f"estimates on {args.cores} cores (CPU from the costs above, + the cluster's per-task overhead in series):")
    dask_overhead = overhead["LocalCluster, 2 workers"]
    study_estimate("paper suite (600 s, 5 seeds)", build_suite(list(BASELINE_KINDS) + ["rnf"]), cost, args.cores,
                   dask_overhead)
    study_estimate("adaptivity suite (600 s, 5 seeds)", study.adaptivity_scenarios(), cost, args.cores,
                   dask_overhead)
    study_estimate("factor study (auv factors, all parts)", factor_scenarios(), cost, args.cores, dask_overhead)
    study_estimate("adaptation study (1 h runs, 3 seeds)", ad.cases(seeds=(1, 2, 3)), cost, args.cores, dask_overhead)
    study_estimate("bandwidth study", bw.cells(), cost, args.cores, dask_overhead)


if __name__ == "__main__":
    main()
