"""Build the RNF controller for a channel from a scenario's ``controller`` mapping.

Every key of the mapping except ``kind``, ``weights`` and ``outer`` is an
:class:`~auv_rnf_controller.rnf.RnfConfig` setting (docs/rnf.md). The pre-trained
network comes from ``weights`` (a .npz path) or, by default, from the package's
``config/rnf_<channel>.npz`` made by ``auv train`` on the tuning seeds. Depth runs
through the cascade: an outer depth PID with the reference preview and rate feedforward
sets the pitch reference of an inner pitch RNF, which uses the pitch network (the same
PD-closed pitch loop). The outer gains are the tuned ``rnf.depth_outer`` (``auv tune
--variants rnf --channels depth``: tuned around this very inner loop), else ``ff``'s.
"""

from __future__ import annotations

from pathlib import Path

from auv_plant_sim.models import channel_sign
from auv_plant_sim.params import VehicleParams
from auv_rnf_controller.base import Controller
from auv_rnf_controller.rnf import RnfConfig, RnfController

CONFIG_DIR = Path(__file__).parent / "config"
RESERVED = ("kind", "weights", "outer")
# Defaults that win over RnfConfig's per channel, and why: on the rudder channel the
# plant is the fin servo itself (a 0.1 s lag and a 30°/s rate limit); the paper's
# K_P = 10, K_D = 7 drive it into a rate-limited oscillation at the 30°/s limit, so the
# PD part there is a plain unit proportional loop and the network supplies the rest.
CHANNEL_DEFAULTS = {"rudder": {"kp": 1.0, "kd": 0.0}}


def inner_channel(channel: str) -> str:
    """The channel the network controls: depth goes through the pitch loop."""
    return "pitch" if channel == "depth" else channel


def default_weights(channel: str) -> Path:
    return CONFIG_DIR / f"rnf_{inner_channel(channel)}.npz"


def rnf_config(spec: dict, channel: str, params: VehicleParams, dt: float) -> RnfConfig:
    """The RnfConfig of a controller mapping, with channel, dt and fin limit filled in."""
    settings = dict(CHANNEL_DEFAULTS.get(inner_channel(channel), {}))
    settings.update({k: v for k, v in spec.items() if k not in RESERVED})
    settings.setdefault("channel", inner_channel(channel))
    settings.setdefault("dt", dt)
    settings.setdefault("u_max", params.fins.max_angle)
    return RnfConfig.from_dict(settings)


def make_inner(spec: dict, channel: str, params: VehicleParams, dt: float) -> RnfController:
    """The RNF on the channel's own loop (pitch for depth), with its pre-trained network."""
    cfg = rnf_config(spec, channel, params, dt)
    sign = channel_sign(params, cfg.channel)
    path = Path(spec["weights"]) if spec.get("weights") else default_weights(channel)
    if cfg.mode != "rnf":
        return RnfController(cfg, sign)
    if not path.is_file():
        raise ValueError(f"rnf: no pre-trained weights at {path}; make them with `auv train`")
    return RnfController(cfg, sign, network=path)


def make_rnf(spec: dict, channel: str, params: VehicleParams, dt: float) -> Controller:
    """The RNF controller (the depth cascade around an inner pitch RNF for depth)."""
    inner = make_inner(spec, channel, params, dt)
    if channel != "depth":
        return inner
    from auv_rnf_controller.factory import _tuned, depth_cascade, load_tuned_gains

    variant = "rnf" if "depth_outer" in load_tuned_gains()["gains"].get("rnf", {}) else "ff"
    outer = _tuned(variant, "depth_outer", {"depth_outer": spec.get("outer") or {}})
    return depth_cascade(outer, inner, params, dt, feedforward=True)
