"""What flying on the Kalman filter's estimate costs the LQI: the paper suite's yaw and depth cells
(nominal plant, the suite's disturbances and sensor noise, 600 s), the LQI on its estimate (the
kind's default), the LQI on the simulator's true state (``state: true``), the deployable MPC (the
``mpc`` kind: the oracle's MPC on the filter, the design model and the default 10-step preview)
the same MPC with the gyro's rate in its filter (``rates: true``, a gyro of :data:`GYRO`), and the
MPC oracle (true state and plant, the whole horizon's reference: the best achievable), over the
evaluation seeds. Prints docs/results.md's table.

``python tools/estimator_study.py [--seeds 1,2,3,4,5] [--jobs N] [--variants NAME,...] [--gyro NOISE,BIAS]``

The ``mpc`` runs are built from its :data:`auv_rnf_controller.mpc_kind.KIND` and flown in the loop
of the cell's LQI scenario (the same parts, fins and the channel's, and the same preview), so they
run before the kind's entry point is installed.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys

from auv_experiments.closed_loop import run
from auv_experiments.scenario import Scenario
from auv_experiments.suite import EVAL_SEEDS, run_many, scenario_for
from auv_rnf_controller import mpc_kind

MPC = "MPC on estimate"
MPC_GYRO = "MPC on estimate and gyro"
MPC_SUFFIX = "-as-mpc"
GYRO_SUFFIX = "-with-gyro"
GYRO = {"noise_gyro": 0.001, "gyro_bias": 0.001}
"""[rad/s] The gyro of the gyro variant: noise per sample and turn-on bias (its filter's defaults).
It has its own random stream, so no other number of a run changes with it."""
VARIANTS = (("LQI on estimate", {"kind": "lqi"}), ("LQI on true state", {"kind": "lqi", "state": "true"}),
            (MPC, {"kind": "lqi"}), (MPC_GYRO, {"kind": "lqi"}), ("MPC oracle", {"kind": "oracle"}))
CELLS = (("yaw", "sine"), ("yaw", "random"), ("depth", "sine"), ("depth", "random"))
UNIT = {"yaw": ("°", math.degrees(1.0)), "depth": ("m", 1.0)}


def fly_mpc(scn: Scenario) -> dict:
    """The ``mpc`` kind flown in the loop of ``scn`` (an LQI scenario: the parts and preview it gets)."""
    ctrl = mpc_kind.KIND.build({"kind": "mpc"}, scn.channel, scn.vehicle_params(), scn.design_params(),
                               scn.control_dt, scn.plant_dt)
    return run(scn, controller=ctrl).metrics


def fly(scn: Scenario) -> dict:
    """A cell's run; the MPC's are marked by their name (:data:`MPC_SUFFIX`); the gyro variant is the
    ``mpc`` kind's own scenario (``rates: true``: the plant publishes the rates its filter reads)."""
    return fly_mpc(scn) if scn.name.endswith(MPC_SUFFIX) else run(scn).metrics


def task(cell: tuple[str, str], name: str, spec: dict, seed: int, duration: float,
         gyro: dict[str, float] = GYRO) -> Scenario:
    """The scenario of one run of the study (``gyro``: the gyro variant's, which its filter assumes)."""
    if name == MPC_GYRO:
        scn = scenario_for(*cell, {"kind": "mpc", "rates": True, "estimator": dict(gyro)}, seed, duration=duration)
        return dataclasses.replace(scn, name=scn.name + GYRO_SUFFIX, disturbance={**scn.disturbance, **gyro})
    scn = scenario_for(*cell, spec, seed, duration=duration)
    return dataclasses.replace(scn, name=scn.name + MPC_SUFFIX) if name == MPC else scn


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default=",".join(map(str, EVAL_SEEDS)))
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--duration", type=float, default=600.0)
    p.add_argument("--variants", default=",".join(n for n, _ in VARIANTS),
                   help="comma-separated columns to fly (default all; the ratio needs the first two)")
    p.add_argument("--gyro", default=f"{GYRO['noise_gyro']},{GYRO['gyro_bias']}",
                   help="the gyro variant's noise per sample and turn-on bias std [rad/s] (default %(default)s)")
    args = p.parse_args(argv)
    try:
        noise, bias = (float(v) for v in args.gyro.split(","))
    except ValueError:
        p.error(f"--gyro: two numbers NOISE,BIAS [rad/s], got {args.gyro!r}")
    if not (noise > 0.0 and bias >= 0.0):
        p.error(f"--gyro: the noise must be > 0 and the bias >= 0 rad/s, got {args.gyro!r}")
    gyro = {"noise_gyro": noise, "gyro_bias": bias}
    seeds = [int(s) for s in args.seeds.split(",")]
    asked = args.variants.split(",")
    unknown = set(asked) - {n for n, _ in VARIANTS}
    if unknown:
        p.error(f"--variants: unknown {', '.join(sorted(unknown))}; the variants are {', '.join(n for n, _ in VARIANTS)}")
    variants = [(n, spec) for n, spec in VARIANTS if n in asked]
    runs = [(cell, name, seed) for cell in CELLS for name, _ in variants for seed in seeds]
    spec = dict(variants)
    tasks = [task(cell, name, spec[name], seed, args.duration, gyro) for cell, name, seed in runs]
    rows = run_many(tasks, jobs=args.jobs, progress=False, runner=fly)
    rmse: dict[tuple, list[float]] = {}
    for ((ch, ref), name, _), row in zip(runs, rows, strict=True):
        rmse.setdefault((ch, ref, name), []).append(float(row["rmse"]))
    names = [n for n, _ in variants]
    ratios = [(a, b) for a, b in (("LQI on estimate", "LQI on true state"), (MPC_GYRO, "MPC oracle"),
                                  (MPC, "MPC oracle")) if a in names and b in names]
    print("| channel | reference | " + " | ".join(f"{n}, RMSE mean (worst)" for n in names)
          + "".join(f" | {a} / {b}" for a, b in ratios) + " | unit |")
    print("|---|---|" + "---|" * (len(names) + len(ratios) + 1))
    for ch, ref in CELLS:
        unit, k = UNIT[ch]
        text = [f"{k * statistics.fmean(v):.3f} ({k * max(v):.3f})" for v in (rmse[(ch, ref, n)] for n in names)]
        text += [f"{statistics.fmean(rmse[(ch, ref, a)]) / statistics.fmean(rmse[(ch, ref, b)]):.2f}" for a, b in ratios]
        print(f"| {ch} | {ref} | " + " | ".join(text) + f" | {unit} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
