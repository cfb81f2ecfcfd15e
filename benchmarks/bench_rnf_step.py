"""Time the RNF control step (PD + NARMA-L2 forward pass + online RPROP update).

A synthetic closed loop: the ``paper`` steering model (exact ZOH at 0.05 s, rudder
saturation), a 300 s excitation run with PD plus dither, pre-training, then the RNF
tracking a sine with its online window full. Only ``RnfController.step`` is timed.

    .venv/bin/python benchmarks/bench_rnf_step.py [--steps 6000]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.linalg import expm

from auv_rnf_controller.base import Measurements, Observation
from auv_rnf_controller.narma_l2 import Dataset
from auv_rnf_controller.rnf import RnfConfig, RnfController, pretrain
from auv_rnf_controller.rprop import Rprop

A = np.array([[-0.3776720296, -0.9509781706, 0.0], [-1.8702318906, -1.5892439006, 0.0], [0.0, 1.0, 0.0]])
B = np.array([0.1216998263, -0.4130544603, 0.0])
SIGN, DT, FIN_MAX = -1.0, 0.05, math.radians(25.0)


def plant_matrices() -> tuple[np.ndarray, np.ndarray]:
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = A, B
    phi = expm(aug * DT)
    return phi[:3, :3], phi[:3, 3]


def closed_loop(ctrl: RnfController, seconds: float, ref, timed: bool = False) -> dict:
    """Run the loop; returns y, u, u_r and (if ``timed``) the step times in ns."""
    Ad, Bd = plant_matrices()
    rng = np.random.default_rng(7)
    x = np.zeros(3)
    n = int(round(seconds / DT))
    out = {"y": np.zeros(n), "u": np.zeros(n), "u_r": np.zeros(n), "ns": np.zeros(n, dtype=np.int64)}
    for k in range(n):
        t = k * DT
        obs = Observation(k=k, t=t, ref=ref(t), meas=Measurements(yaw=float(x[2])),
                          ref_preview=tuple(ref(t + (i + 1) * DT) for i in range(10)))
        t0 = time.perf_counter_ns() if timed else 0
        res = ctrl.step(obs)
        if timed:
            out["ns"][k] = time.perf_counter_ns() - t0
        out["y"][k], out["u"][k], out["u_r"][k] = x[2], res.u, res.status["u_r"]
        fin = min(max(res.u, -FIN_MAX), FIN_MAX)
        x = Ad @ x + Bd * fin + np.array([0.0, 2e-3, 0.0]) * rng.standard_normal()
    return out


def iteration_time(ctrl: RnfController, n: int = 2000) -> float:
    """Median µs of one online RPROP iteration (loss, gradient, step) on a full window."""
    net, data = ctrl.network, ctrl.rows.view()
    data = Dataset(data.phi.copy(), data.u.copy(), data.target.copy())
    opt = Rprop(net.n_params, ctrl.config.online_rprop, delta0=1e-3, delta_max=5e-3)
    w, times = net.get_params(), []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        E, grad = net.loss_grad(w, data, 2.0)
        w = opt.step(w, grad, E)
        times.append(time.perf_counter_ns() - t0)
    return float(np.median(times)) / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000, help="timed control steps")
    args = parser.parse_args()

    def excitation(t: float) -> float:
        return math.radians(4.0) * math.sin(0.21 * t) + math.radians(2.0) * math.sin(0.53 * t)

    def sine(t: float) -> float:
        return math.radians(15.0) * math.sin(2 * math.pi * t / 40.0)

    rec = closed_loop(RnfController(RnfConfig(mode="excite"), SIGN), 300.0, excitation)
    cfg = RnfConfig()
    t0 = time.perf_counter()
    net = pretrain(cfg, rec["y"], rec["u_r"], rec["u"], SIGN, n_iter=500)
    pre_s = time.perf_counter() - t0
    ctrl = RnfController(cfg, SIGN, net)
    warm = cfg.window * cfg.nn_period * DT + 10.0
    res = closed_loop(ctrl, warm + args.steps * DT, sine, timed=True)
    first = int(round(warm / DT))
    us = res["ns"][first:] / 1e3
    t = np.arange(first, res["y"].size) * DT
    err = res["y"][first:] - np.array([sine(x) for x in t])
    rms = float(np.sqrt(np.mean(err**2))) if np.all(np.isfinite(err)) else math.inf
    if not rms < 0.25 * math.radians(15.0):
        raise SystemExit(f"bench_rnf_step: the RNF did not track the 15° sine (RMS error {math.degrees(rms):.2f}°): "
                         "the steps timed are not a tracking loop's")
    nn_steps = us[:: cfg.nn_period]
    print(f"RNF control step, {us.size} steps after a {warm:.0f} s warm-up (window {cfg.window} NN samples, "
          f"{cfg.online_iters} {cfg.online_rprop} iteration(s) per step, NN every {cfg.nn_period} steps)")
    print(f"  tracking the 15° sine: RMS error {math.degrees(rms):.2f}°")
    print(f"  median {np.median(us):7.1f} us   p99 {np.percentile(us, 99):7.1f} us   "
          f"mean {us.mean():7.1f} us   max {us.max():8.1f} us")
    print(f"  NN steps only: median {np.median(nn_steps):7.1f} us   p99 {np.percentile(nn_steps, 99):7.1f} us")
    print(f"  one {cfg.online_rprop} iteration on the {cfg.window}-sample window: {iteration_time(ctrl):.1f} us (median)")
    print(f"  pre-training: {pre_s:.2f} s for 500 iterations on {rec['y'].size // cfg.nn_period} samples")
    print("  target: median <= 200 us")


if __name__ == "__main__":
    main()
