"""Build any controller kind for a channel from a scenario's ``controller`` mapping.

Kinds: ``none`` (fins neutral: the open-loop response), ``pid-table3`` (the paper's
Table 3 gains as printed, read as SI: rad/rad for angles and rad/m for depth, one loop
per channel, so depth is a single loop), ``pid-tuned`` and ``pid-tuned-ff`` (gains from
``tuned_gains.yaml``, made by ``auv tune`` on seeds disjoint from the evaluation seeds;
depth through the cascade; ``-ff`` adds reference preview and feedforward), ``lqi`` (the
model-based oracle) and ``rnf`` (the robust neural feedback controller).
"""

from __future__ import annotations

from dataclasses import fields, replace
from pathlib import Path

from auv_plant_sim.models import channel_sign
from auv_plant_sim.params import VehicleParams
from auv_plant_sim.yaml_files import read_yaml
from auv_rnf_controller.base import CHANNELS, Controller, ControlOutput, Observation
from auv_rnf_controller.cascade import DepthCascade
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi, LqiWeights
from auv_rnf_controller.pid import Pid, PidGains

KINDS = ("none", "pid-table3", "pid-tuned", "pid-tuned-ff", "lqi", "rnf")
TABLE3 = {
    "rudder": PidGains(kp=13.0, ki=4.8, kd=8.0),
    "yaw": PidGains(kp=1.2, ki=0.5, kd=0.75),
    "pitch": PidGains(kp=5.4, ki=4.3, kd=1.68),
    "depth": PidGains(kp=36.0, ki=32.0, kd=9.9),
}
TUNED_GAINS_FILE = Path(__file__).parent / "config" / "tuned_gains.yaml"
THETA_MAX = 0.35  # rad: pitch reference limit of the depth cascade (20°)


class Neutral:
    """Fins held at zero: what the vehicle does with no controller."""

    def __init__(self, channel: str, dt: float) -> None:
        self.channel, self.dt = channel, dt

    def reset(self) -> None:
        pass

    def step(self, obs: Observation) -> ControlOutput:
        return ControlOutput(0.0, {"saturated": 0.0})


def load_tuned_gains(path: Path = TUNED_GAINS_FILE) -> dict:
    """The tuned gains document: ``{variant: {channel or 'depth_outer': gains}}`` plus provenance."""
    if not path.is_file():
        raise ValueError(f"tuned gains not found at {path}; run `auv tune` to make them")
    return read_yaml(path)


def _tuned(variant: str, key: str, overrides: dict) -> PidGains:
    """Tuned gains for ``key``; a full set (with kp) in ``controller.gains.<key>`` replaces them."""
    over = overrides.get(key) if isinstance(overrides.get(key), dict) else {}
    if "kp" in over:
        return PidGains.from_dict(dict(over), where=f"controller.gains.{key}")
    try:
        gains = dict(load_tuned_gains()["gains"][variant][key]) | over
    except KeyError:
        raise ValueError(f"tuned gains have no '{variant}.{key}'; run `auv tune`") from None
    return PidGains.from_dict(gains, where=f"tuned_gains.{variant}.{key}")


def _pid(channel: str, gains: PidGains, p: VehicleParams, dt: float) -> Pid:
    return Pid(channel, gains, dt, p.fins.max_angle, channel_sign(p, channel))


def _pid_controller(kind: str, channel: str, spec: dict, p: VehicleParams, dt: float) -> Controller:
    gains_over = spec.get("gains", {}) or {}
    if kind == "pid-table3":
        base = TABLE3[channel].__dict__ | (gains_over if "kp" in gains_over else {})
        return _pid(channel, PidGains.from_dict(base, "controller.gains"), p, dt)
    variant = "ff" if kind == "pid-tuned-ff" else "plain"
    if channel != "depth":
        return _pid(channel, _tuned(variant, channel, gains_over), p, dt)
    inner = _pid("pitch", _tuned(variant, "pitch", gains_over), p, dt)
    return depth_cascade(_tuned(variant, "depth_outer", gains_over), inner, p, dt, feedforward=variant == "ff")


def depth_cascade(outer_gains: PidGains, inner: Controller, p: VehicleParams, dt: float,
                  feedforward: bool) -> DepthCascade:
    """Outer depth PID (plant sign −1: deeper needs nose down) around an inner pitch controller."""
    outer = Pid("depth", outer_gains, dt, THETA_MAX, -1.0 if p["u0"] > 0 else 1.0)
    return DepthCascade(outer, inner, p["u0"], feedforward)


def make_controller(spec: dict, channel: str, params: VehicleParams, dt: float,
                    design_params: VehicleParams | None = None) -> Controller:
    """A controller for ``channel``; ``design_params`` is the model a model-based design assumes.

    The LQI oracle designs on ``params`` (the true, possibly perturbed, model); the PID and
    RNF settings are fixed and do not see the perturbation.
    """
    if channel not in CHANNELS:
        raise ValueError(f"unknown channel '{channel}'; allowed: {', '.join(CHANNELS)}")
    kind = spec.get("kind")
    if kind not in KINDS:
        raise ValueError(f"controller.kind: '{kind}' is not one of {', '.join(KINDS)}")
    design = design_params or params
    if kind == "none":
        return Neutral(channel, dt)
    if kind.startswith("pid"):
        return _pid_controller(kind, channel, spec, design, dt)
    if kind == "lqi":
        given = dict(spec.get("weights") or {})
        allowed = [f.name for f in fields(LqiWeights)]
        bad = sorted(set(given) - set(allowed))
        if bad or any(float(v) < 0 for v in given.values()):
            raise ValueError(f"controller.weights: unknown or negative {bad or given}; allowed keys "
                             f"{', '.join(allowed)}, each >= 0")
        w = replace(DEFAULT_WEIGHTS[channel], **{k: float(v) for k, v in given.items()})
        return Lqi(channel, params, dt, params.fins.max_angle, w)
    from auv_rnf_controller.rnf_factory import make_rnf

    return make_rnf(spec, channel, design, dt)
