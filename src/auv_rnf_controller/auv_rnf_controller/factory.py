"""Build any controller kind for a channel from a scenario's ``controller`` mapping.

Kinds: ``none`` (fins neutral: the open-loop response), ``pid-table3`` (the paper's
Table 3 gains as printed, read as SI: rad/rad for angles and rad/m for depth, one loop
per channel, so depth is a single loop), ``pid-tuned`` and ``pid-tuned-ff`` (gains from
the vehicle's ``designs/tuned_gains.yaml``, made by ``auv tune --vehicle`` on seeds disjoint
from the evaluation seeds;
depth through the cascade; ``-ff`` adds reference preview and feedforward), ``lqi`` (the
model-based baseline on the true state), ``oracle`` (constrained MPC on the true plant:
the best-achievable reference) and ``rnf`` (the robust neural feedback controller).
"""

from __future__ import annotations

import math
from dataclasses import replace

from auv_graph.contract import CHANNELS
from auv_rnf_controller.base import Controller, ControlOutput, Observation
from auv_rnf_controller.cascade import depth_cascade
from auv_rnf_controller.designs import cascade_ff_rate, design, has_design, tuned
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi, LqiWeights
from auv_rnf_controller.oracle import DEFAULT_SETTINGS as ORACLE_DEFAULTS
from auv_rnf_controller.oracle import Oracle
from auv_rnf_controller.pid import Pid, PidGains
from auv_rnf_controller.rnf_factory import make_rnf
from auv_rnf_controller.settings import KINDS, LQI_WEIGHTS, ORACLE
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

TABLE3 = {
    "rudder": PidGains(kp=13.0, ki=4.8, kd=8.0),
    "yaw": PidGains(kp=1.2, ki=0.5, kd=0.75),
    "pitch": PidGains(kp=5.4, ki=4.3, kd=1.68),
    "depth": PidGains(kp=36.0, ki=32.0, kd=9.9),
}


class Neutral:
    """Fins held at zero: what the vehicle does with no controller."""

    def __init__(self, channel: str, dt: float) -> None:
        self.channel, self.dt = channel, dt

    def reset(self) -> None:
        pass

    def step(self, obs: Observation) -> ControlOutput:
        return ControlOutput(0.0, {"saturated": 0.0})


def _pid(channel: str, gains: PidGains, p: VehicleParams, dt: float) -> Pid:
    return Pid(channel, gains, dt, p.fins.max_angle, channel_sign(p, channel), p.fins.max_rate)


def _pid_controller(kind: str, channel: str, spec: dict, p: VehicleParams, dt: float) -> Controller:
    gains_over = spec.get("gains", {}) or {}
    if kind == "pid-table3":
        base = TABLE3[channel].__dict__ | (gains_over if "kp" in gains_over else {})
        return _pid(channel, PidGains.from_dict(base, "controller.gains"), p, dt)
    variant = "ff" if kind == "pid-tuned-ff" else "plain"
    if channel != "depth":
        return _pid(channel, tuned(variant, channel, gains_over, p), p, dt)
    inner = _pid("pitch", tuned(variant, "pitch", gains_over, p), p, dt)
    ff = variant == "ff"
    return depth_cascade(tuned(variant, "depth_outer", gains_over, p), inner, p, dt, feedforward=ff,
                         ff_rate_max=cascade_ff_rate(p, variant) if ff else math.inf)


def lqi_weights(channel: str, p: VehicleParams) -> LqiWeights:
    """The LQI weights ``auv tune --vehicle V --variants lqi`` made for the vehicle's channel."""
    tuned_doc = design(p, "lqi", channel, f"LQI weights for {channel}")
    return replace(DEFAULT_WEIGHTS[channel], **LQI_WEIGHTS.check(tuned_doc, f"tuned_gains.lqi.{channel}"))


def _oracle(spec: dict, channel: str, p: VehicleParams, dt: float, plant_dt: float | None) -> Oracle:
    """The MPC oracle: the channel's defaults with the section's keys over them."""
    given = ORACLE.check(spec, "controller")
    flat = {k: v for k, v in given.items() if k not in ("kind", "weights", "solver")}
    flat |= given.get("weights", {}) | given.get("solver", {})
    settings = replace(ORACLE_DEFAULTS[channel], **flat)
    return Oracle(channel, p, dt, settings, plant_dt=plant_dt or 0.01)


def make_controller(spec: dict, channel: str, params: VehicleParams, dt: float,
                    design_params: VehicleParams | None = None, plant_dt: float | None = None) -> Controller:
    """A controller for ``channel``; ``design_params`` is the model a model-based design assumes.

    The LQI and MPC oracles design on ``params`` (the true, possibly perturbed, model); the
    PID and RNF settings are fixed and do not see the perturbation. ``plant_dt`` is the
    plant step the MPC oracle composes its prediction model from (default 0.01 s).
    """
    if channel not in CHANNELS:
        raise ValueError(f"unknown channel '{channel}'; allowed: {', '.join(CHANNELS)}")
    kind = spec.get("kind")
    if kind not in KINDS:
        raise ValueError(f"controller.kind: '{kind}' is not one of {', '.join(KINDS)}")
    model = design_params or params
    if kind == "none":
        return Neutral(channel, dt)
    if kind.startswith("pid"):
        return _pid_controller(kind, channel, spec, model, dt)
    if kind == "lqi":
        given = LQI_WEIGHTS.check(spec.get("weights"), "controller.weights")
        # Weights given in the scenario stand on the hand-set defaults where the vehicle has no
        # tuned ones (how `auv tune --variants lqi` scores its candidates); none at all is an error.
        base = lqi_weights(channel, model) if given == {} or has_design(model, "lqi", channel) \
            else DEFAULT_WEIGHTS[channel]
        w = replace(base, **given)
        ff_rate = cascade_ff_rate(model, "lqi") if channel == "depth" else math.inf
        return Lqi(channel, params, dt, params.fins.max_angle, w, ff_rate)
    if kind == "oracle":
        return _oracle(spec, channel, params, dt, plant_dt)
    return make_rnf(spec, channel, model, dt)
