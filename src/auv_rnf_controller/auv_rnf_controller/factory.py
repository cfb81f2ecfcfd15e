"""Build any installed controller kind (:mod:`auv_rnf_controller.kinds`) for a channel from a
scenario's ``controller`` mapping."""

from __future__ import annotations

from auv_graph.contract import CHANNELS
from auv_rnf_controller import kinds
from auv_rnf_controller.base import Controller
from auv_vehicles.params import VehicleParams


def make_controller(spec: dict, channel: str, params: VehicleParams, dt: float,
                    design_params: VehicleParams | None = None, plant_dt: float | None = None) -> Controller:
    """A controller for ``channel``; ``design_params`` is the model a model-based design assumes.

    The kind's builder gets both models: the LQI and MPC oracles design on ``params`` (the true,
    possibly perturbed, model); the PID and RNF settings are fixed and do not see the
    perturbation. ``plant_dt`` is the plant step a kind that predicts the plant composes its
    model from (default 0.01 s).
    """
    if channel not in CHANNELS:
        raise ValueError(f"unknown channel '{channel}'; allowed: {', '.join(CHANNELS)}")
    return kinds.kind(spec.get("kind")).build(spec, channel, params, design_params or params, dt, plant_dt or 0.01)
