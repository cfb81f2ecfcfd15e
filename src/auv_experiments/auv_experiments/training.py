"""Pre-train the RNF's network from closed-loop excitation (``auv train``).

The yaw plant is open-loop unstable and g cannot be learned while u_NN is zero, so the
data come from the loop the network will sit in: the RNF in ``excite`` mode (the PD
u_r plus a held random dither of ``dither_amplitude`` on u_NN), run offline on the
nominal plant with the suite's disturbances, on a tuning seed, never an evaluation seed.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from auv_experiments.closed_loop import run
from auv_experiments.scenario import Scenario
from auv_experiments.suite import TUNING_SEEDS, scenario_for
from auv_rnf_controller.rnf import Recorder, pretrain
from auv_rnf_controller.rnf_factory import default_weights, inner_channel, make_inner, rnf_cascade

TRAIN_DURATION = 600.0


TRAIN_LOOPS = ("own", "cascade")
"""Where a depth network is excited: its own PD-closed pitch loop on a pitch reference
(``own``, what the shipped pitch network is), or inside the depth cascade on a depth
reference (``cascade``: the pitch demands the outer loop really makes)."""


def excitation_scenario(scn: Scenario, loop: str = "own") -> Scenario:
    """The same scenario with the RNF switched to excitation on the nominal (design) plant."""
    if loop not in TRAIN_LOOPS:
        raise ValueError(f"training loop '{loop}' is not one of {', '.join(TRAIN_LOOPS)}")
    ctrl = dict(scn.controller) | {"kind": "rnf", "mode": "excite"}
    ctrl.pop("weights", None)
    channel = scn.channel if loop == "cascade" else inner_channel(scn.channel)
    exc = dataclasses.replace(scn, controller=ctrl, channel=channel,
                              vehicle_overrides=scn.design_overrides or {})
    if exc.channel != scn.channel:
        exc = dataclasses.replace(exc, reference=scenario_for(exc.channel, "random", {"kind": "rnf"},
                                                              scn.seed).reference)
    return exc


def train(scn: Scenario, out: Path, log=print, loop: str = "own") -> dict:
    """Run the excitation, fit the network, save it to ``out``; returns what was measured."""
    exc = excitation_scenario(scn, loop)
    params = exc.design_params()
    spec = dict(exc.controller)
    inner = make_inner(spec, scn.channel, params, exc.control_dt)  # depth: its own pitch settings
    rec = Recorder(inner)
    ctrl = rnf_cascade(rec, spec, params, exc.control_dt) if exc.channel == "depth" else rec
    res = run(exc, controller=ctrl)
    y, u_r, u = rec.record()
    net = pretrain(inner.config, y, u_r, u, inner.sign, seed=exc.seed)
    out.parent.mkdir(parents=True, exist_ok=True)
    net.save(out)
    summary = {"channel": exc.channel, "loop": loop, "seed": exc.seed, "samples": int(y.size),
               "weights": str(out), "excitation_rmse": res.metrics["rmse"], "stable": res.metrics["stable"]}
    log(f"trained {inner.channel} ({exc.channel} loop) on seed {exc.seed}: {y.size} samples, excitation rmse "
        f"{res.metrics['rmse']:.4g}, weights -> {out}")
    return summary


def train_defaults(channels=("rudder", "yaw", "pitch"), seed: int = TUNING_SEEDS[0], log=print) -> list[dict]:
    """The shipped networks: a random-reference excitation run per channel on a tuning seed."""
    out = []
    for ch in channels:
        scn = scenario_for(ch, "random", {"kind": "rnf"}, seed, duration=TRAIN_DURATION)
        out.append(train(scn, default_weights(ch), log))
    return out

