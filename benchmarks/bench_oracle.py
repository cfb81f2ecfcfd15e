"""Time the MPC oracle's (or the deployable ``mpc``'s) control step in the real offline closed loop, per channel.

Each channel runs one suite scenario (``paper`` set, the suite's disturbances, seed 101,
a tuning seed) with the oracle, or with ``--kind mpc`` the deployable MPC on its Kalman estimate
(its step then includes the filter's predict and update, the gyro's rate among its measurements on yaw,
pitch and depth as by default, or not with ``--no-gyro``; budget 2 ms, issue 30); only the step
is timed (state read, disturbance update, QP or its unconstrained shortcut, and the Python around them), in CPU time of
the thread, so other load on a shared machine does not count. Also printed: the share
of steps that needed the QP solver and its median iterations, and the whole run's CPU
time per step (plant, loop and oracle), against the budget of about 150 µs per step.

    .venv/bin/python benchmarks/bench_oracle.py [--duration 200] [--reference sine] [--kind mpc [--no-gyro]]

A run that diverges stops the benchmark (exit 1): its steps would not be the ones measured.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from auv_experiments.closed_loop import run
from auv_experiments.suite import CHANNELS, REFERENCE_KINDS, scenario_for
from auv_rnf_controller.base import ControlOutput, Observation
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.oracle import Oracle


class Timed:
    """A controller wrapper that records each step's time in ns."""

    def __init__(self, ctrl: Oracle) -> None:
        self.ctrl, self.channel, self.dt = ctrl, ctrl.channel, ctrl.dt
        self.ns: list[int] = []
        self.iters: list[float] = []

    def reset(self) -> None:
        self.ctrl.reset()
        self.ns.clear()
        self.iters.clear()

    def step(self, obs: Observation) -> ControlOutput:
        t0 = time.thread_time_ns()
        out = self.ctrl.step(obs)
        self.ns.append(time.thread_time_ns() - t0)
        self.iters.append(out.status["qp_iter"] if out.status["constrained"] else -1.0)
        return out


BUDGET_US = {"oracle": 150.0, "mpc": 2000.0}
"""The median step each kind must keep to (the oracle: the paper suite within 3 min on 2 cores)."""


def bench(channel: str, reference: str, duration: float, kind: str = "oracle", no_gyro: bool = False) -> dict:
    spec = {"kind": kind, "rates": False} if no_gyro else {"kind": kind}
    scn = scenario_for(channel, reference, spec, 101, duration=duration)
    timed = Timed(make_scenario_controller(scn))
    t0 = time.process_time()
    metrics = run(scn, timed).metrics
    cpu = time.process_time() - t0
    if not metrics["stable"]:
        raise SystemExit(f"bench_oracle: {kind} {channel} {reference} diverged (rmse {metrics['rmse']}): "
                         "its step times are not a closed loop's")
    us = np.array(timed.ns[100:]) / 1e3
    it = np.array(timed.iters)
    qp = it[it >= 0]
    return {"median": float(np.median(us)), "p90": float(np.percentile(us, 90)),
            "p99": float(np.percentile(us, 99)), "mean": float(us.mean()), "qp_share": qp.size / it.size,
            "qp_iter": float(np.median(qp)) if qp.size else 0.0, "cpu": cpu, "steps": it.size,
            "rmse": metrics["rmse"], "horizon": timed.ctrl.s.horizon, "moves": timed.ctrl.starts.size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=200.0, help="simulated seconds per run")
    parser.add_argument("--reference", choices=(*REFERENCE_KINDS, "both"), default="both")
    parser.add_argument("--kind", choices=tuple(BUDGET_US), default="oracle")
    parser.add_argument("--no-gyro", action="store_true",
                        help="mpc: its filter without the gyro (rates: false; by default it reads it on yaw, pitch "
                             "and depth)")
    args = parser.parse_args()
    if args.no_gyro and args.kind != "mpc":
        parser.error("--no-gyro: only the mpc kind reads the gyro here")
    gyro = args.kind == "mpc" and not args.no_gyro
    refs = REFERENCE_KINDS if args.reference == "both" else (args.reference,)
    print(f"{args.kind}{' with the gyro (not on the rudder)' if gyro else ''} step, {args.duration:g} s runs (seed 101), "
          "CPU µs per control step")
    print(f"{'channel':7s} {'ref':6s} {'N':>3s} {'M':>3s} {'median':>7s} {'p90':>7s} {'p99':>7s} {'mean':>7s} "
          f"{'QP %':>6s} {'QP it':>6s} {'run s':>6s} {'run µs/step':>11s}")
    for ch in CHANNELS:
        for ref in refs:
            r = bench(ch, ref, args.duration, args.kind, args.no_gyro)
            print(f"{ch:7s} {ref:6s} {r['horizon']:3d} {r['moves']:3d} {r['median']:7.1f} {r['p90']:7.1f} "
                  f"{r['p99']:7.1f} {r['mean']:7.1f} {100 * r['qp_share']:6.1f} {r['qp_iter']:6.0f} "
                  f"{r['cpu']:6.2f} {1e6 * r['cpu'] / r['steps']:11.1f}")
    print(f"  budget: median <= {BUDGET_US[args.kind]:g} us per {args.kind} step")


if __name__ == "__main__":
    main()
