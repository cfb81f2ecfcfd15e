"""Does the RNF adapt to a vehicle it was not designed for? (issue 16, docs/results.md)

Every start flies the ``remus100`` set for :data:`DURATION` (1 h) at its scaled suite
disturbances, on the random reference and the evaluation seeds:

* **designed**: remus100's own RNF (its PD by loop shaping, its pre-trained network);
* **ported**: the paper set's RNF (its PD, its settings, its network) with the PD gains
  scaled only by fin authority: δmax_remus / δmax_paper = 0.8, so the same error asks
  the same fraction of the fin's travel (:func:`ported_gains`);
* **untrained**: remus100's PD with a generic untrained network (seeded random weights,
  no normalisation fitted) that learns online from the first sample;
* **frozen**: designed, with online learning off: what online learning adds or costs;
* **pd-only**: remus100's RNF with u_NN = 0 (mode ``pd``): the PD every network start sits
  on, alone, so the table shows what a network adds to it;

and fixed-gain baselines: the paper set's tuned PIDs ported the same way (designed on
the wrong model), and remus100's own tuned PID for reference. The error's evolution is
the RMSE of the true output in :data:`WINDOW` windows; the goal is that online learning
brings ported and untrained within :data:`GOAL` of designed in the last window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.suite import EVAL_SEEDS, run_many, scenario_for
from auv_graph.metrics import tracking_error
from auv_rnf_controller.control_loop import make_scenario_controller
from auv_rnf_controller.designs import design, network_file
from auv_rnf_controller.kinds import Kind
from auv_rnf_controller.narma_l2 import NarmaL2
from auv_rnf_controller.pid_kinds import TUNED_FF_KIND, TUNED_KIND
from auv_rnf_controller.rnf_factory import NAME as RNF
from auv_vehicles.params import load_params

DURATION = 3600.0
WINDOW = 600.0
GOAL = 1.2
VEHICLE, ORIGIN = "remus100", "paper"
CHANNELS = ("yaw", "depth")
STARTS = ("designed", "frozen", "pd-only", "ported", "untrained", "pid-ported", "pid-ff-ported", "pid-designed")
FIN_OUTPUT_KEYS = ("kp", "ki", "kd", "kff_rate")
"""Gains whose output is a fin angle: scaled when a design is ported to other fins."""


def fin_scale() -> float:
    """δmax of the vehicle over δmax of the design's origin."""
    return load_params(VEHICLE).fins.max_angle / load_params(ORIGIN).fins.max_angle


def ported_gains(gains: dict) -> dict:
    """A design's settings with every gain that drives a fin scaled by :func:`fin_scale`."""
    s = fin_scale()
    return {k: v * s if k in FIN_OUTPUT_KEYS else v for k, v in gains.items()}


def _rnf_ported(channel: str) -> dict:
    origin = load_params(ORIGIN)
    loop = "pitch" if channel == "depth" else channel
    spec = {"kind": RNF, "d_filter_tau": 0.1, **ported_gains(design(origin, RNF, loop, "RNF design")),
            "weights": str(network_file(origin, loop))}
    if channel == "depth":
        spec["outer"] = design(origin, RNF, "depth_outer", "RNF outer loop")  # pitch demand: no fin to scale
    return spec


def _pid_ported(channel: str, kind: Kind) -> dict:
    origin = load_params(ORIGIN)
    variant = kind.store
    if channel == "depth":
        gains = {"pitch": ported_gains(design(origin, variant, "pitch", "PID")),
                 "depth_outer": design(origin, variant, "depth_outer", "PID")}
    else:
        gains = {channel: ported_gains(design(origin, variant, channel, "PID"))}
    return {"kind": kind.name, "gains": gains}


def controller_spec(start: str, channel: str) -> dict:
    """The scenario controller of a start (``untrained`` swaps the network in :func:`_run`)."""
    if start == "ported":
        return _rnf_ported(channel)
    if start == "pid-ported":
        return _pid_ported(channel, TUNED_KIND)
    if start == "pid-ff-ported":
        return _pid_ported(channel, TUNED_FF_KIND)
    if start == "pid-designed":
        return {"kind": TUNED_KIND.name}
    if start == "frozen":
        return {"kind": RNF, "online": False}
    if start == "pd-only":
        return {"kind": RNF, "mode": "pd"}
    return {"kind": RNF}


@dataclass(frozen=True)
class Case:
    start: str
    channel: str
    seed: int
    duration: float = DURATION

    @property
    def controller(self) -> dict:
        """For :func:`auv_experiments.suite.run_cost` (the costliest runs start first)."""
        return controller_spec(self.start, self.channel)


def _run(case: Case) -> dict:
    scn = scenario_for(case.channel, "random", controller_spec(case.start, case.channel), case.seed,
                       duration=case.duration, vehicle=VEHICLE)
    ctrl = make_scenario_controller(scn)
    if case.start == "untrained":
        inner = ctrl.inner if case.channel == "depth" else ctrl
        inner.set_network(NarmaL2(inner.config.network_config(), seed=case.seed))
    res = run(scn, controller=ctrl)
    s = res.series
    e = tracking_error(case.channel, s["ref"], s["y_true"])
    t = s["t"]
    windows = []
    for k in range(int(math.ceil(case.duration / WINDOW))):
        sel = (t >= k * WINDOW) & (t < (k + 1) * WINDOW)
        ek = e[sel]
        windows.append(float(np.sqrt(np.mean(ek**2))) if ek.size and np.all(np.isfinite(ek)) else math.inf)
    m = res.metrics
    return {"start": case.start, "channel": case.channel, "seed": case.seed, "stable": bool(m["stable"]),
            "rmse": m["rmse"], "windows": windows, "fin_rate_rms": m["fin_rate_rms"],
            "saturation_fraction": m["saturation_fraction"], "fallback_steps": m.get("fallback_steps")}


def cases(seeds=EVAL_SEEDS, starts=STARTS, channels=CHANNELS, duration: float = DURATION) -> list[Case]:
    return [Case(st, ch, s, duration) for ch in channels for st in starts for s in seeds]


def run_study(seeds=EVAL_SEEDS, starts=STARTS, channels=CHANNELS, duration: float = DURATION,
              jobs: int | None = None, progress: bool = True, executor: Executor | None = None) -> list[dict]:
    todo = cases(seeds, starts, channels, duration)
    return run_many(todo, jobs=jobs, progress=progress, runner=_run, executor=executor)


def summary(rows: list[dict]) -> list[dict]:
    """Per channel and start: stable runs, the mean RMSE per window, the last window against designed's."""
    out = []
    for ch in dict.fromkeys(r["channel"] for r in rows):
        base = _mean_windows([r for r in rows if r["channel"] == ch and r["start"] == "designed"])
        for st in dict.fromkeys(r["start"] for r in rows if r["channel"] == ch):
            runs = [r for r in rows if r["channel"] == ch and r["start"] == st]
            w = _mean_windows(runs)
            ratio = w[-1] / base[-1] if base and math.isfinite(w[-1]) and base[-1] > 0 else math.inf
            out.append({"channel": ch, "start": st, "stable": sum(r["stable"] for r in runs), "runs": len(runs),
                        "windows": w, "last_vs_designed": ratio})
    return out


def _mean_windows(runs: list[dict]) -> list[float]:
    if not runs:
        return []
    arr = np.array([r["windows"] for r in runs], float)
    return [float(v) for v in np.mean(arr, axis=0)]


def markdown(summ: list[dict]) -> str:
    """The summary as a markdown table: RMSE per window (deg for yaw, m for depth)."""
    n = max(len(s["windows"]) for s in summ)
    head = "| channel | start | stable | " + " | ".join(f"{int((k + 1) * WINDOW / 60)} min" for k in range(n)) + \
        " | last / designed |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for s in summ:
        scale = 1.0 if s["channel"] == "depth" else 180.0 / math.pi
        cells = " | ".join(f"{v * scale:.3f}" if math.isfinite(v) else "diverged" for v in s["windows"])
        ratio = f"{s['last_vs_designed']:.2f}" if math.isfinite(s["last_vs_designed"]) else "—"
        lines.append(f"| {s['channel']} | {s['start']} | {s['stable']}/{s['runs']} | {cells} | {ratio} |")
    return "\n".join(lines)
