"""The kind ``mpc``: the oracle's constrained MPC made deployable (:mod:`auv_rnf_controller.mpc`): on the
design model, its Kalman filter's state and disturbance, and the reference preview every kind gets.

Its ``controller`` section: the oracle's keys (``horizon``, ``moves``, ``weights``, ``solver``; docs/oracle.md)
and the LQI's ``estimator`` (the noise its filter assumes) and ``rates`` (its filter reads the gyro:
by default on yaw, pitch and depth, :data:`RATES_DOC`; ``rates: false`` for a vehicle without one);
``fin_margin``: a factor on the fin's moment coefficient in the design model its filter and its plan
share (yaw: N_delta; pitch, depth: M_delta), < 1 to plan with less fin than the design model gives
(default :data:`FIN_MARGIN`: 0.7 on a channel whose design model is open-loop unstable, 1 on a stable one).
The horizon is the prediction's; the reference is known over the graph's preview (10 steps by
default, as the RNF's) and held beyond it.
"""

from __future__ import annotations

from collections.abc import Mapping

from auv_graph.schema import ConfigError, Section, flag, nested, number
from auv_rnf_controller.design_model import open_loop_unstable
from auv_rnf_controller.estimator import KalmanFilter, NoiseModel, filter_model
from auv_rnf_controller.kinds import Kind
from auv_rnf_controller.lqi_kind import ESTIMATOR, gyro_rates
from auv_rnf_controller.mpc import EstimatedMpc
from auv_rnf_controller.oracle_kind import ORACLE, oracle_settings
from auv_vehicles.params import VehicleParams, apply_overrides

FIN_COEFFICIENT = {"yaw": "N_delta", "pitch": "M_delta", "depth": "M_delta"}
"""The fin's moment coefficient ``fin_margin`` scales in the design model, per channel."""
FIN_MARGIN = {"unstable": 0.7, "stable": 1.0}
"""``fin_margin`` where the section gives none, by whether the channel's design model is open-loop unstable
(:func:`~auv_rnf_controller.design_model.open_loop_unstable`). On an unstable plane a plan that counts on
more fin than there is saturates it and loses the plane before the filter's disturbance estimate catches
up: the yaw of the paper set and remus100 (the adaptivity study's N_delta × 0.7; 0.7 held it without
costing the nominal plant), and the dive plane with heave identified from the 6-DOF REMUS 100 (its
pitch–heave pair at +0.41 1/s: with 1 on depth the evaluation's sine lost the pitch on 10 of 10 seeds without
the gyro and on 1 of 10 with it; with 0.7 on both planes and the gyro, none). A stable
plane keeps the design's fin (docs/results.md, "The deployable MPC on the adaptivity study's plants" and
"The deployable MPC reads the gyro by default")."""
RATES_DOC = ("read the gyro (state/rates: r on yaw, q on pitch and depth) in the Kalman filter, with its "
             "noise_gyro and gyro_bias; default true on those channels, as every AUV's IMU has a gyro (a plant "
             "publishes rates for it, a driver must: false for one without; the rudder channel reads none)")
"""Why the deployable MPC reads the gyro unless told not to: with the yaw rate in its filter it flies the
paper suite's yaw at 1.13–1.14 × the true-state oracle, without it at 3.8 ×, and on the 6-DOF plant from
an identified folder it holds the pitch–heave mode it loses without (docs/results.md, "The deployable MPC
reads the gyro by default")."""
SETTINGS = Section({k: f for k, f in ORACLE.fields.items() if k != "disturbance_tau"}
                   | {"estimator": nested(ESTIMATOR), "rates": flag(True, RATES_DOC),
                      "fin_margin": number(1.0, "factor on the fin's moment coefficient (yaw: N_delta; pitch, depth: "
                                           "M_delta) in the design model of its filter and plan; < 1: plan with less "
                                           "fin than the model gives (default per channel)",
                                           lo=0.0, lo_open=True, hi=2.0)}, "the deployable MPC")


def fin_margin(spec: Mapping, channel: str, model: VehicleParams) -> float:
    """The section's ``fin_margin`` (a checked section), else the default for the channel of the design
    model ``model`` (:data:`FIN_MARGIN`); a margin other than 1 on a channel with no fin moment to scale (the
    rudder: the servo alone) is refused."""
    given = spec.get("fin_margin")
    if channel not in FIN_COEFFICIENT:
        if given is not None and given != 1.0:
            raise ConfigError(f"controller.fin_margin: the {channel} channel's model has no fin moment "
                              f"coefficient to scale (yaw, pitch and depth have), got {given!r}")
        return 1.0
    if given is not None:
        return float(given)
    return FIN_MARGIN["unstable" if open_loop_unstable(model, channel) else "stable"]


def _build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
           plant_dt: float) -> EstimatedMpc:
    """On the design model ``model`` (a vehicle knows no other) with its fin's moment coefficient times the
    ``fin_margin``, its filter on the same."""
    settings = oracle_settings(spec, channel, SETTINGS)
    margin = fin_margin(spec, channel, model)
    if margin != 1.0:
        model = apply_overrides(model, {"scale": {FIN_COEFFICIENT[channel]: margin}})
    noise = NoiseModel(**ESTIMATOR.check(spec.get("estimator"), "controller.estimator"))
    estimator = KalmanFilter(filter_model(model, channel, dt, noise, rates=gyro_rates(spec, channel, default=True),
                                          plant_dt=plant_dt or 0.01))
    return EstimatedMpc(channel, model, dt, estimator, settings, plant_dt=plant_dt or 0.01)


def parts(spec: Mapping) -> tuple[str, ...]:
    """The fin angle its filter reads, and the gyro's rates unless ``rates: false`` (the section knows no
    channel, so on the rudder channel too, where the plant publishes them and the filter reads none)."""
    return ("fins",) if spec.get("rates") is False else ("fins", "rates")


KIND = Kind("mpc", "MPC on estimate (deployable)", _build, SETTINGS, parts=parts, order=4.5, suite=True, cost=3.8,
            live_note="the MPC is solved at start from the scenario's weights")
