"""Pre-train the RNF's network from closed-loop excitation (``auv train``).

The yaw plant is open-loop unstable and g cannot be learned while u_NN is zero, so the
data come from the loop the network will sit in: the RNF in ``excite`` mode (the PD
u_r plus a held random dither of ``dither_amplitude`` on u_NN), run offline on the
nominal plant with the suite's disturbances, on a tuning seed, never an evaluation seed.

A network is saved only from an excitation run that stayed stable and left the fins
unsaturated most of the time (:data:`MAX_EXCITATION_SATURATION`): data from a loop that
diverged or sat on its fin limit describe neither the loop the network will sit in nor
any useful g. ``auv train --vehicle V`` writes the vehicle's own networks
(``designs/rnf_<channel>.npz``) with their provenance beside them (``rnf_<channel>.yaml``);
``--rates`` the networks of an RNF that reads the gyro (``rates: true``), apart from those
(``rnf_<channel>_rates.npz``), excited with the gyro of :data:`auv_experiments.suite.GYRO`.
"""

from __future__ import annotations

import dataclasses
import datetime
import tempfile
from pathlib import Path

import yaml

from auv_experiments.closed_loop import run
from auv_experiments.executor import Executor
from auv_experiments.scenario import Scenario
from auv_experiments.suite import GYRO, PAPER, TUNING_SEEDS, disturbance_for, run_many, scenario_for, source
from auv_rnf_controller.designs import network_file
from auv_rnf_controller.rnf import Recorder, pretrain
from auv_rnf_controller.rnf_factory import NAME as RNF
from auv_rnf_controller.rnf_factory import inner_channel, make_inner, rnf_cascade
from auv_vehicles.params import load_params

TRAIN_DURATION = 600.0
MAX_EXCITATION_SATURATION = 0.5
"""A network is not saved from an excitation run whose fins saturated more often than this."""
NETWORK_CHANNELS = ("rudder", "yaw", "pitch")


class TrainingError(ValueError):
    """The excitation run cannot give a network (it diverged or saturated); nothing was saved."""


TRAIN_LOOPS = ("own", "cascade")
"""Where a depth network is excited: its own PD-closed pitch loop on a pitch reference
(``own``, what the shipped pitch network is), or inside the depth cascade on a depth
reference (``cascade``: the pitch demands the outer loop really makes)."""


def excitation_scenario(scn: Scenario, loop: str = "own") -> Scenario:
    """The same scenario with the RNF switched to excitation on the nominal (design) plant."""
    if loop not in TRAIN_LOOPS:
        raise ValueError(f"training loop '{loop}' is not one of {', '.join(TRAIN_LOOPS)}")
    ctrl = dict(scn.controller) | {"kind": RNF, "mode": "excite"}
    ctrl.pop("weights", None)
    channel = scn.channel if loop == "cascade" else inner_channel(scn.channel)
    exc = dataclasses.replace(scn, controller=ctrl, channel=channel,
                              vehicle_overrides=scn.design_overrides or {})
    if exc.channel != scn.channel:
        exc = dataclasses.replace(exc, reference=scenario_for(exc.channel, "random", {"kind": RNF},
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
    check_excitation(res.metrics, exc, int(y.size))
    net = pretrain(inner.config, y, u_r, u, inner.sign, seed=exc.seed, rates=rec.rates())
    out.parent.mkdir(parents=True, exist_ok=True)
    net.save(out)
    summary = {"channel": exc.channel, "loop": loop, "seed": exc.seed, "samples": int(y.size),
               "weights": str(out), "excitation_rmse": res.metrics["rmse"], "stable": res.metrics["stable"],
               "saturation_fraction": res.metrics["saturation_fraction"]}
    log(f"trained {inner.channel} ({exc.channel} loop) on seed {exc.seed}: {y.size} samples, excitation rmse "
        f"{res.metrics['rmse']:.4g}, weights -> {out}")
    return summary


def check_excitation(metrics: dict, scn: Scenario, samples: int) -> None:
    """Refuse an excitation run that diverged or saturated most of the time (TrainingError says what to change)."""
    vehicle = scn.vehicle_set
    if not metrics["stable"]:
        raise TrainingError(
            f"auv train: the {scn.channel} excitation run on '{vehicle}' diverged after {samples} samples, so no "
            f"network was saved. The RNF's PD must hold the loop alone: design it for this vehicle "
            f"(`auv tune --vehicle {vehicle} --variants rnf-pd --channels {inner_channel(scn.channel)}`), or lower "
            f"`dither_amplitude` (now {scn.controller.get('dither_amplitude', 'the default')})")
    sat = float(metrics["saturation_fraction"])
    if sat > MAX_EXCITATION_SATURATION:
        raise TrainingError(
            f"auv train: the {scn.channel} excitation run on '{vehicle}' saturated the fins {sat:.0%} of the time "
            f"(at most {MAX_EXCITATION_SATURATION:.0%}), so no network was saved: lower `dither_amplitude` or the "
            f"PD gains (`auv tune --vehicle {vehicle} --variants rnf-pd`)")


@dataclasses.dataclass(frozen=True)
class TrainJob:
    """One network to make, as a sweep's task: the excitation scenario and the loop it runs in."""

    scenario: Scenario
    loop: str = "own"

    @property
    def name(self) -> str:
        return f"train-{self.scenario.name}-{self.loop}"

    @property
    def controller(self) -> dict:
        return self.scenario.controller

    @property
    def duration(self) -> float:
        return self.scenario.duration


def fit(job: TrainJob) -> tuple[dict, bytes | None, str]:
    """On any worker: :func:`train` into a scratch file; (summary, the .npz's bytes, '') or, when
    the excitation cannot give a network, ({}, None, the TrainingError's message)."""
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "network.npz"
        try:
            summary = train(job.scenario, path, log=lambda *_: None, loop=job.loop)
        except TrainingError as exc:
            return {}, None, str(exc)
        return summary, path.read_bytes(), ""


def train_many(jobs: list[TrainJob], outs: list[Path], log=print, executor: Executor | None = None,
               progress: bool = False) -> list[dict]:
    """Make the networks of ``jobs`` on the executor (all at once) and save each to its ``outs`` path,
    in order; the first that cannot be made stops with its TrainingError (those after it are not saved)."""
    results = run_many(jobs, progress=progress, runner=fit, executor=executor)
    summaries = []
    for (summary, data, error), out in zip(results, outs, strict=True):
        if data is None:
            raise TrainingError(error)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(data)
        summary["weights"] = str(out)
        log(f"trained {summary['channel']} ({summary['loop']} loop) on seed {summary['seed']}: {summary['samples']} "
            f"samples, excitation rmse {summary['excitation_rmse']:.4g}, weights -> {out}")
        summaries.append(summary)
    return summaries


def train_defaults(channels=NETWORK_CHANNELS, seed: int = TUNING_SEEDS[0], log=print,
                   vehicle: str = PAPER, executor: Executor | None = None, rates: bool = False) -> list[dict]:
    """A vehicle's networks: a random-reference excitation run per channel on a tuning seed (the
    channels in parallel on ``executor``), each saved to the vehicle's designs folder with its provenance.
    ``rates``: the networks of ``rates: true`` (rudder has none), excited with the gyro :data:`GYRO`, into
    ``rnf_<channel>_rates.npz`` (the shipped ones untouched)."""
    unknown = [c for c in channels if c not in NETWORK_CHANNELS]
    if unknown:
        raise ValueError(f"--channels: '{unknown[0]}' has no network of its own; networks are for "
                         f"{', '.join(NETWORK_CHANNELS)} (depth uses pitch's)")
    if rates and "rudder" in channels:
        raise ValueError("--rates: the rudder channel has no body rate; give --channels yaw,pitch")
    p = load_params(vehicle)
    spec = {"kind": RNF, "rates": True} if rates else {"kind": RNF}
    dist = {**disturbance_for(vehicle), **GYRO} if rates else None
    jobs = [TrainJob(scenario_for(ch, "random", spec, seed, duration=TRAIN_DURATION, vehicle=vehicle,
                                  disturbance=dist)) for ch in channels]
    paths = [network_file(p, ch, rates) for ch in channels]
    out = []
    for summary, path in zip(train_many(jobs, paths, log, executor), paths, strict=True):
        write_provenance(path, summary, vehicle, seed, gyro=GYRO if rates else None)
        out.append(summary)
    return out


def write_provenance(weights: Path, summary: dict, vehicle: str, seed: int, gyro: dict | None = None) -> Path:
    """``rnf_<channel>.yaml`` beside a network: how it was made and what its excitation run measured
    (``gyro``: the gyro noise of a ``rates`` network's excitation)."""
    flag = " --rates" if gyro is not None else ""
    doc = {"made_by": "auv train", "vehicle": str(vehicle), "date": datetime.date.today().isoformat(),
           "command": f"auv train --vehicle {vehicle} --channels {summary['channel']}{flag}",
           "source": source(), "seed": seed, "duration_s": TRAIN_DURATION, "reference": "random",
           "excitation": {k: summary[k] for k in ("samples", "excitation_rmse", "stable", "saturation_fraction")}}
    if gyro is not None:
        doc["rates"] = True
        doc["gyro"] = dict(gyro)
    path = weights.with_suffix(".yaml")
    path.write_text("# Made by `auv train` (auv_experiments/training.py); do not edit by hand.\n"
                    + yaml.safe_dump(doc, sort_keys=False))
    return path

