"""Flying a whole vehicle (``auv vehicle-study``): shaped heading and depth steps per
controller kind, and heading and depth together against each channel alone.

* **Steps**: absolute heading steps of 30°, 90° and 180° and a 10 m depth step (from 5 m
  to 15 m), each commanded at once after 5 s and shaped by the controller's governor from
  where the vehicle is; seeds 1–5, the suite's disturbances, the ``paper`` set, 120 s.
  Per kind: stable runs, overshoot and settling time (:func:`auv_graph.metrics.step_response`,
  a band of :data:`STEP_BAND` of the step around the commanded value, from the command).
* **Combined**: yaw and depth in vehicle mode with the suite's references and
  disturbances, against the one-channel runs of the same seeds: the per-channel RMSE ratio.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.scenario import Scenario, scenario_from_dict
from auv_experiments.suite import DISTURBANCE, REFERENCE_KINDS, run_many, scenario_for
from auv_graph.metrics import step_response
from auv_rnf_controller import kinds

KINDS = kinds.select(per_vehicle=True)
"""The kinds designed for each vehicle."""
SEEDS = (1, 2, 3, 4, 5)
STEPS = (("yaw", math.radians(30.0)), ("yaw", math.radians(90.0)), ("yaw", math.pi), ("depth", 10.0))
STEP_AT, STEP_DURATION, DEPTH_START = 5.0, 120.0, 5.0
STEP_BAND = 0.05
"""Settled: within 5 % of the step of the commanded value (1.5° for 30°, 0.5 m for 10 m)."""
COMBINED_DURATION = 300.0


def step_scenario(channel: str, size: float, kind: str, seed: int) -> Scenario:
    """One shaped step: hold the start for STEP_AT seconds, then command start + size."""
    start = 0.0 if channel == "yaw" else DEPTH_START
    doc = {"name": f"step-{channel}-{size:.4g}-{kind}-s{seed}", "channel": channel,
           "reference": {"kind": "mission", "legs": [[STEP_AT, start], [STEP_DURATION, start + size]]},
           "controller": {"kind": kind}, "disturbance": DISTURBANCE, "duration": STEP_DURATION, "seed": seed,
           "initial": {"psi": start} if channel == "yaw" else {"z": start}, "metrics": {"settle_time": STEP_AT}}
    return scenario_from_dict(doc)


def measure_step(scn: Scenario) -> dict:
    """A step run's stability, overshoot and settling time against the commanded step."""
    r = run(scn)
    s = r.series
    step = step_response(s["t"], s["ref_cmd"], s["y_true"], band=STEP_BAND, angular=scn.channel == "yaw")
    return {"channel": scn.channel, "kind": scn.controller["kind"], "seed": scn.seed,
            "size": float(scn.reference["legs"][1][1] - scn.reference["legs"][0][1]),
            "stable": bool(r.metrics["stable"]), **step}


def run_steps(kinds=KINDS, seeds=SEEDS, jobs: int | None = None, progress: bool = True,
              executor: Executor | None = None) -> list[dict]:
    scns = [step_scenario(ch, size, kind, seed) for ch, size in STEPS for kind in kinds for seed in seeds]
    return run_many(scns, jobs=jobs, progress=progress, runner=measure_step, executor=executor)


def format_steps(rows: list[dict]) -> str:
    """Per step and kind: stable runs, mean overshoot and mean settling time (and how many settled)."""
    cells: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        cells[(r["channel"], r["size"], r["kind"])].append(r)
    out = ["| step | controller | stable | overshoot [%] | settling time [s] | settled |", "|---|---|---|---|---|---|"]
    for (ch, size, kind), rs in cells.items():
        label = f"heading {math.degrees(size):.0f}°" if ch == "yaw" else f"depth {size:g} m"
        settled = [r["settling_time"] for r in rs if math.isfinite(r.get("settling_time", math.nan))]
        over = np.mean([r["overshoot_pct"] for r in rs if "overshoot_pct" in r])
        settle = f"{np.mean(settled):.1f}" if settled else "–"
        out.append(f"| {label} | {kind} | {sum(r['stable'] for r in rs)}/{len(rs)} | {over:.1f} | {settle} | "
                   f"{len(settled)}/{len(rs)} |")
    return "\n".join(out)


def combined_scenario(reference: str, kind: str, seed: int, duration: float = COMBINED_DURATION) -> Scenario:
    """Yaw and depth of the suite's cell (reference, kind, seed) flown together."""
    y, d = (scenario_for(ch, reference, {"kind": kind}, seed, duration=duration) for ch in ("yaw", "depth"))
    doc = y.to_dict()
    doc.pop("name")
    doc.update(channel=["yaw", "depth"], reference={"yaw": y.reference, "depth": d.reference},
               controller={"yaw": y.controller, "depth": d.controller},
               preview_steps=max(y.preview_steps, d.preview_steps))
    return scenario_from_dict(doc)


def _vehicle_row(scn: Scenario) -> dict:
    m = run(scn).metrics
    return {"kind": scn.controller["yaw"]["kind"], "reference": scn.reference["yaw"]["kind"], "seed": scn.seed,
            **{f"{ch} rmse": m["channels"][ch]["rmse"] for ch in ("yaw", "depth")}}


def _channel_row(scn: Scenario) -> dict:
    m = run(scn).metrics
    return {"kind": scn.controller["kind"], "reference": scn.reference["kind"], "seed": scn.seed,
            f"{scn.channel} rmse": m["rmse"]}


def run_combined(kinds=KINDS, seeds=SEEDS, duration: float = COMBINED_DURATION, jobs: int | None = None,
                 progress: bool = True, executor: Executor | None = None) -> list[dict]:
    """Per (kind, reference): mean RMSE of each channel together and alone, and their ratio."""
    together = run_many([combined_scenario(ref, k, s, duration) for k in kinds for ref in REFERENCE_KINDS
                         for s in seeds], jobs=jobs, progress=progress, runner=_vehicle_row, executor=executor)
    alone = run_many([scenario_for(ch, ref, {"kind": k}, s, duration=duration) for ch in ("yaw", "depth")
                      for k in kinds for ref in REFERENCE_KINDS for s in seeds], jobs=jobs, progress=progress,
                     runner=_channel_row, executor=executor)
    out = []
    for k in kinds:
        for ref in REFERENCE_KINDS:
            row = {"kind": k, "reference": ref}
            for ch in ("yaw", "depth"):
                both = np.mean([r[f"{ch} rmse"] for r in together if (r["kind"], r["reference"]) == (k, ref)])
                one = np.mean([r[f"{ch} rmse"] for r in alone
                               if (r["kind"], r["reference"]) == (k, ref) and f"{ch} rmse" in r])
                row.update({f"{ch} together": float(both), f"{ch} alone": float(one), f"{ch} ratio": float(both / one)})
            out.append(row)
    return out


def format_combined(rows: list[dict]) -> str:
    out = ["| controller | reference | yaw together [°] | yaw alone [°] | ratio | depth together [m] | "
           "depth alone [m] | ratio |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['kind']} | {r['reference']} | {math.degrees(r['yaw together']):.3f} | "
                   f"{math.degrees(r['yaw alone']):.3f} | {r['yaw ratio']:.3f} | {r['depth together']:.4f} | "
                   f"{r['depth alone']:.4f} | {r['depth ratio']:.3f} |")
    return "\n".join(out)
