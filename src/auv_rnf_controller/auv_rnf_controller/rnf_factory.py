"""Build the RNF controller for a channel from a scenario's ``controller`` mapping.

Every key of the mapping except ``kind``, ``weights`` and ``outer`` is an
:class:`~auv_rnf_controller.rnf.RnfConfig` setting (docs/rnf.md), over the vehicle's own
RNF design for the channel (``rnf.<channel>`` in its ``designs/tuned_gains.yaml``: the PD
gains designed for that vehicle and any network setting chosen with them; docs/rnf.md says
why the paper's are what they are). The pre-trained network comes from ``weights`` (a .npz
path) or, by default, from the vehicle's ``designs/rnf_<channel>.npz`` made by ``auv train
--vehicle``; with ``rates: true`` (the gyro's rate about the channel's axis among the network's
inputs) from ``designs/rnf_<channel>_rates.npz`` made by ``auv train --vehicle --rates``, never the
shipped one, and the kind reads the ``rates`` part (``state/rates``). Depth runs through the
cascade: an outer depth PID with the reference preview and rate feedforward sets the pitch
reference of an inner pitch RNF, which uses the pitch network (the same PD-closed pitch loop).
The outer gains are the vehicle's tuned ``rnf.depth_outer`` (``auv tune --variants rnf
--channels depth``: tuned around this very inner loop).

Its ``controller`` section: every RnfConfig setting (docs/rnf.md), ``weights`` (a .npz network)
and ``outer`` (the depth cascade's outer PID gains).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from auv_graph.schema import Field, Section, nested
from auv_rnf_controller.base import Controller
from auv_rnf_controller.cascade import depth_cascade
from auv_rnf_controller.designs import cascade_ff_rate, design, has_design, missing_network, network_file, tuned
from auv_rnf_controller.kinds import TUNE, Design, Kind, Tuning, per_channel
from auv_rnf_controller.pid import PID_GAINS
from auv_rnf_controller.pid_kinds import CASCADE_FF, FF_PARAMS, PREVIEW_STEPS
from auv_rnf_controller.rnf import RNF_SETTINGS, RnfConfig, RnfController
from auv_vehicles.models import channel_sign
from auv_vehicles.params import VehicleParams

RESERVED = ("kind", "weights", "outer")
NAME = "rnf"
"""The kind's name, and the variant its designs are kept under (``gains.rnf.<loop>``)."""
LOOPS = ("rudder", "yaw", "pitch")
"""The loops an RNF runs on (depth: pitch, inside its cascade), each with its PD and network."""


def inner_channel(channel: str) -> str:
    """The channel the network controls: depth goes through the pitch loop."""
    return "pitch" if channel == "depth" else channel


def default_weights(channel: str, p: VehicleParams, rates: bool = False) -> Path:
    """The vehicle's pre-trained network for ``channel`` (depth: the pitch network; ``rates``: the one
    that reads the gyro)."""
    return network_file(p, inner_channel(channel), rates)


def rnf_config(spec: dict, channel: str, params: VehicleParams, dt: float) -> RnfConfig:
    """The RnfConfig of a controller mapping, with channel, dt and fin limit filled in."""
    settings = design(params, NAME, inner_channel(channel), f"RNF design (its PD) for {inner_channel(channel)}")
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
    path = Path(spec["weights"]) if spec.get("weights") else default_weights(channel, params, cfg.rates)
    if cfg.mode != NAME:
        return RnfController(cfg, sign)
    if not path.is_file():
        if not spec.get("weights"):
            raise missing_network(params, cfg.channel, cfg.rates)
        raise ValueError(f"rnf: no pre-trained weights at {path}; make them with `auv train`")
    return RnfController(cfg, sign, network=path)


def make_rnf(spec: dict, channel: str, params: VehicleParams, dt: float) -> Controller:
    """The RNF controller (the depth cascade around an inner pitch RNF for depth)."""
    inner = make_inner(spec, channel, params, dt)
    return inner if channel != "depth" else rnf_cascade(inner, spec, params, dt)


def rnf_cascade(inner: Controller, spec: dict, params: VehicleParams, dt: float) -> Controller:
    """The depth cascade of the RNF: its outer PID (``outer``, else the tuned one) around ``inner``."""
    outer = tuned(NAME, "depth_outer", {"depth_outer": spec.get("outer") or {}}, params)
    return depth_cascade(outer, inner, params, dt, feedforward=True, ff_rate_max=cascade_ff_rate(params, NAME))


def _build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
           plant_dt: float) -> Controller:
    return make_rnf(spec, channel, model, dt)


def _candidate(gains: dict, channel: str) -> dict:
    """The kind's candidate in ``auv tune``: its cascade's outer PID (around the vehicle's pitch RNF)."""
    return {"kind": NAME, "outer": gains["depth_outer"]}


def parts(spec: Mapping) -> tuple[str, ...]:
    """The parts it reads beyond its channel's: the measured fin angle (its fin-rate guard) and, with
    ``rates: true``, the gyro's rates (``state/rates``) its networks take as inputs."""
    return ("fins", "rates") if spec.get("rates") is True else ("fins",)


KIND = Kind(
    NAME, "RNF (PD + NARMA-L2)", _build,
    Section({"weights": Field("path", None, "pre-trained network (.npz)"),
             "outer": nested(PID_GAINS, "the depth cascade's outer PID"), **RNF_SETTINGS.fields}),
    parts=parts,
    designs=(
        Design("rnf-pd", LOOPS, TUNE, step=1, present=lambda p, loop: has_design(p, NAME, loop),
               tune=Tuning("loop-shaped-pd", per_channel(LOOPS, depth=("pitch",)), doc="the RNF's PD, by loop shaping")),
        Design("rnf-network", LOOPS, "auv train --vehicle {vehicle} --channels {channels}", step=2,
               present=lambda p, loop: network_file(p, loop).is_file()),
        # The outer depth loop is tuned around the trained pitch loop, so after the networks.
        Design(NAME, ("depth",), TUNE, step=4, present=lambda p, loop: has_design(p, NAME, "depth_outer"),
               tune=Tuning("pid-search", {"depth": ("depth_outer",)}, _candidate, FF_PARAMS,
                           fixed={"preview_steps": PREVIEW_STEPS},
                           doc="the RNF's outer depth loop: after `auv train`")),
        CASCADE_FF,
    ),
    order=6, role="subject", suite=True, per_vehicle=True, cost=3.5, panel=True, status_log=True, store=NAME,
    claim="the RNF follows the references \"exactly\" and beats the PID on every channel")
