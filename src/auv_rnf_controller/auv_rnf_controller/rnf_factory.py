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

import math
from pathlib import Path

from auv_rnf_controller.base import Controller
from auv_rnf_controller.cascade import depth_cascade
from auv_rnf_controller.rnf import RnfConfig, RnfController
from auv_rnf_controller.tuned_gains import load_tuned_gains, tuned
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

CONFIG_DIR = Path(__file__).parent / "config"
RESERVED = ("kind", "weights", "outer")
# Defaults that win over RnfConfig's per channel, and why: on the rudder channel the
# plant is the fin servo itself (a 0.1 s lag and a 30°/s rate limit); the paper's
# K_P = 10, K_D = 7 drive it into a rate-limited oscillation at the 30°/s limit, so the
# PD part there is a plain unit proportional loop and the network supplies the rest.
#
# On yaw the paper's K_P = 10, K_D = 7 leave the PD-closed loop 33° of phase margin on a
# plant with 0.7 × N_r (42° nominal): with the network's rate-limited, often saturated
# correction on top and the rudder at its 30°/s limit 15–25 % of the time (sensor noise
# through K_D), a few seeds of the more unstable plants (N_r, N_δ × 0.7, N_v × 1.3) went
# into a growing rate-limited oscillation that the PD alone could not recover from once
# the guard fell back. K_P = 7, K_D = 7 gives 49° / 40° (nominal / N_r × 0.7) at about
# the same crossover; the network (re-trained on that loop) then needs more authority
# (u_NN up to 10°) and a faster reference model (ρ = 0.7) to keep the nominal tracking,
# and a guard on the measured fin rate (fall back if the fin moves at its rate limit more
# than 40 % of the recent time) keeps the network off while the fin cannot follow.
# Chosen on the tuning seeds 101–103; the study and its numbers are in docs/results.md.
#
# On pitch (and so inside the depth cascade) K_P = 15, K_D = 7: the dive plane is stable
# and slow, and with K_P = 10 the PD (which has no integral) left 1.6–2.0 × the tuned
# PID's RMSE. On the tuning seeds K_P = 15 (network re-trained on that loop) was better
# than 10 in every cell tried, nominal and M_q, M_δ × 0.7 and × 1.3 (0.64° against 0.87°
# nominal on the sine); K_P = 20 or 25 lost the plant with M_q × 0.7 (2–4°).
CHANNEL_DEFAULTS = {
    "rudder": {"kp": 1.0, "kd": 0.0},
    "pitch": {"kp": 15.0, "kd": 7.0},
    "yaw": {"kp": 7.0, "kd": 7.0, "rho": 0.7, "u_nn_max": math.radians(10.0), "rate_sat_max": 0.4},
}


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
    settings.setdefault("rate_max", params.fins.max_rate)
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
    return inner if channel != "depth" else rnf_cascade(inner, spec, params, dt)


def rnf_cascade(inner: Controller, spec: dict, params: VehicleParams, dt: float) -> Controller:
    """The depth cascade of the RNF: its outer PID (``outer``, else the tuned one) around ``inner``."""
    variant = "rnf" if "depth_outer" in load_tuned_gains()["gains"].get("rnf", {}) else "ff"
    outer = tuned(variant, "depth_outer", {"depth_outer": spec.get("outer") or {}})
    return depth_cascade(outer, inner, params, dt, feedforward=True)
