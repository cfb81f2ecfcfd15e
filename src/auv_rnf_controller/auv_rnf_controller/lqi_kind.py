"""The kind ``lqi``: the model-based baseline (:mod:`auv_rnf_controller.lqi`) on the state its
Kalman filter estimates from the measurements (:mod:`auv_rnf_controller.estimator`).

Its ``controller`` section: ``weights`` of the cost, over the vehicle's tuned ones
(``designs/tuned_gains.yaml``: ``lqi.<channel>``, made by ``auv tune --variants lqi``); ``state``:
``estimated`` (the filter's, on the measured output and fin: what a vehicle can fly) or ``true``
(the simulator's noise-free state, ``sim/true_state``: the comparison that shows what the filter
costs); ``estimator``: the noise the filter assumes, in the ``disturbance`` section's names;
``rates``: the filter also reads the gyro's rate about the channel's axis (``state/rates``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields, replace

from auv_graph.contract import CHANNELS, RATE_OF
from auv_graph.schema import Section, choice, flag, nested, number
from auv_rnf_controller.designs import cascade_ff_rate, design, has_design
from auv_rnf_controller.estimator import KalmanFilter, NoiseModel, filter_model
from auv_rnf_controller.kinds import TUNE, Design, Kind, Tuning, per_channel
from auv_rnf_controller.lqi import DEFAULT_WEIGHTS, Lqi, LqiWeights
from auv_rnf_controller.pid_kinds import CASCADE_FF
from auv_vehicles.params import VehicleParams

NAME = "lqi"
"""The kind's name, and where its designs are kept (``gains.lqi.<channel>``)."""
LQI_WEIGHTS = Section({f.name: number(f.default, "cost weight", lo=0.0) for f in fields(LqiWeights)},
                      "LQI cost weights")
_NOISE_UNITS = {"noise_yaw": "rad", "noise_pitch": "rad", "noise_depth": "m", "noise_fins": "rad",
                "noise_gyro": "rad/s", "gyro_bias": "rad/s", "yaw_moment_sigma": "N·m", "pitch_moment_sigma": "N·m",
                "vertical_current_sigma": "m/s", "fin_process": "rad/√s", "heave_process": "m/s/√s", "current_speed": "m/s",
                "current_speed_sigma": "m/s", "current_direction_sigma": "rad"}


def _noise_field(name: str, default: float):
    if name.endswith("_tau"):
        return number(default, "Gauss–Markov time constant the filter assumes", "s", lo=0.0, lo_open=True)
    if name.startswith("noise_"):  # a measurement's variance must stay > 0 (S = H P Hᵀ + R invertible)
        return number(default, "sensor noise std the filter assumes", _NOISE_UNITS[name], lo=0.0, lo_open=True)
    return number(default, "std the filter assumes", _NOISE_UNITS[name], lo=0.0)


ESTIMATOR = Section({f.name: _noise_field(f.name, f.default) for f in fields(NoiseModel)},
                    "the noise the state estimator assumes (the disturbance section's names; default the paper "
                    "suite's levels)")
STATES = ("estimated", "true")
RATES_DOC = ("read the gyro (state/rates: r on yaw, q on pitch and depth) in the Kalman filter, with its "
             "noise_gyro and gyro_bias (a driver with a gyro, or a plant that publishes rates)")


def gyro_rates(spec: Mapping, channel: str, default: bool = False) -> bool:
    """Whether a section's filter reads the gyro (``rates: true``); refused where it has no rate to read.
    ``default``: where the section says nothing (the ``mpc``'s True), on the channels that have a rate."""
    given = spec.get("rates")
    if given is None:
        return default and channel in RATE_OF
    if not given:
        return False
    if channel not in RATE_OF:
        raise ValueError(f"rates: true: the {channel} channel's filter reads no body rate (yaw, pitch and "
                         "depth do)")
    if spec.get("state") == "true":
        raise ValueError("rates: true needs the filter (state: estimated); the true-state LQI reads no gyro")
    return True


TUNING_START = {"rudder": {"q_output": 1000.0, "q_integral": 100.0},
                "yaw": {"q_output": 100.0, "q_rate": 1.0, "q_integral": 10.0},
                "pitch": {"q_output": 1000.0, "q_rate": 1.0, "q_integral": 100.0},
                "depth": {"q_output": 10.0, "q_rate": 1.0, "q_integral": 1.0}}
"""The hand start ``auv tune`` searches the weights from, per channel (the weights it tunes)."""


def lqi_weights(channel: str, p: VehicleParams) -> LqiWeights:
    """The LQI weights ``auv tune --vehicle V --variants lqi`` made for the vehicle's channel."""
    tuned_doc = design(p, NAME, channel, f"LQI weights for {channel}")
    return replace(DEFAULT_WEIGHTS[channel], **LQI_WEIGHTS.check(tuned_doc, f"tuned_gains.lqi.{channel}"))


def _build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
           plant_dt: float) -> Lqi:
    """Designed on ``params``, the true (possibly perturbed) plant; its weights are the design model's."""
    given = LQI_WEIGHTS.check(spec.get("weights"), "controller.weights")
    # Weights given in the scenario stand on the hand-set defaults where the vehicle has no
    # tuned ones (how `auv tune --variants lqi` scores its candidates); none at all is an error.
    base = lqi_weights(channel, model) if given == {} or has_design(model, NAME, channel) \
        else DEFAULT_WEIGHTS[channel]
    w = replace(base, **given)
    ff_rate = cascade_ff_rate(model, NAME) if channel == "depth" else math.inf
    estimator = None
    if spec.get("state", STATES[0]) == "estimated":
        noise = NoiseModel(**ESTIMATOR.check(spec.get("estimator"), "controller.estimator"))
        estimator = KalmanFilter(filter_model(params, channel, dt, noise, rates=gyro_rates(spec, channel),
                                              plant_dt=plant_dt))
    else:
        gyro_rates(spec, channel)
    return Lqi(channel, params, dt, params.fins.max_angle, w, ff_rate, estimator)


def parts(spec: Mapping) -> tuple[str, ...]:
    """The measurement parts it reads beyond its channel's: the fin angle its filter reads (and the
    gyro's rates, ``rates: true``), or the simulator's true state (``state: true``)."""
    if spec.get("state") == "true":
        return ("true_state",)
    return ("fins", "rates") if spec.get("rates") is True else ("fins",)


def _candidate(gains: dict, channel: str) -> dict:
    """The kind's candidate in ``auv tune``: the channel's weights."""
    return {"kind": NAME, "weights": gains[channel]}


SETTINGS = Section({
    "weights": nested(LQI_WEIGHTS),
    "state": choice(STATES[0], STATES, "the state it flies on: the Kalman filter's estimate from the measurements, "
                    "or the simulator's true state (sim/true_state, for comparison)"),
    "estimator": nested(ESTIMATOR),
    "rates": flag(False, RATES_DOC),
}, "the LQI")
KIND = Kind(NAME, "LQI (model-based)", _build, SETTINGS, parts=parts,
            designs=(Design(NAME, CHANNELS, TUNE, step=3, joins=True,
                            tune=Tuning("search", per_channel(CHANNELS), _candidate, start=TUNING_START,
                                        soften=("q_output", "q_integral"), doc="the LQI's cost weights")), CASCADE_FF),
            order=4, suite=True, per_vehicle=True, cost=1.8, store=NAME,
            live_note="the LQI gain is solved at start from the scenario's weights")
