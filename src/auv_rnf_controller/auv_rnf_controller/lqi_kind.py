"""The kind ``lqi``: the model-based baseline on the true state (:mod:`auv_rnf_controller.lqi`).

Its ``controller`` section: ``weights`` of the cost, over the vehicle's tuned ones
(``designs/tuned_gains.yaml``: ``lqi.<channel>``, made by ``auv tune --variants lqi``).
"""

from __future__ import annotations

import math
from dataclasses import fields, replace

from auv_graph.contract import CHANNELS
from auv_graph.schema import Section, nested, number
from auv_rnf_controller.designs import cascade_ff_rate, design, has_design
from auv_rnf_controller.kinds import Design, Kind
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi, LqiWeights
from auv_rnf_controller.pid_kinds import TUNE
from auv_vehicles.params import VehicleParams

LQI_WEIGHTS = Section({f.name: number(f.default, "cost weight", lo=0.0) for f in fields(LqiWeights)},
                      "LQI cost weights")


def lqi_weights(channel: str, p: VehicleParams) -> LqiWeights:
    """The LQI weights ``auv tune --vehicle V --variants lqi`` made for the vehicle's channel."""
    tuned_doc = design(p, "lqi", channel, f"LQI weights for {channel}")
    return replace(DEFAULT_WEIGHTS[channel], **LQI_WEIGHTS.check(tuned_doc, f"tuned_gains.lqi.{channel}"))


def _build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
           plant_dt: float) -> Lqi:
    """Designed on ``params``, the true (possibly perturbed) plant; its weights are the design model's."""
    given = LQI_WEIGHTS.check(spec.get("weights"), "controller.weights")
    # Weights given in the scenario stand on the hand-set defaults where the vehicle has no
    # tuned ones (how `auv tune --variants lqi` scores its candidates); none at all is an error.
    base = lqi_weights(channel, model) if given == {} or has_design(model, "lqi", channel) \
        else DEFAULT_WEIGHTS[channel]
    w = replace(base, **given)
    ff_rate = cascade_ff_rate(model, "lqi") if channel == "depth" else math.inf
    return Lqi(channel, params, dt, params.fins.max_angle, w, ff_rate)


KIND = Kind("lqi", "LQI (model-based)", _build, Section({"weights": nested(LQI_WEIGHTS)}), parts=("true_state",),
            designs=(Design("lqi", CHANNELS, TUNE, step=3, joins=True),), order=4, suite=True, per_vehicle=True,
            live_note="the LQI gain is solved at start from the scenario's weights")
