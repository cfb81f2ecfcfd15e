"""The kind ``mpc``: the oracle's constrained MPC made deployable (:mod:`auv_rnf_controller.mpc`): on the
design model, its Kalman filter's state and disturbance, and the reference preview every kind gets.

Its ``controller`` section: the oracle's keys (``horizon``, ``moves``, ``weights``, ``solver``; docs/oracle.md)
and the LQI's ``estimator`` (the noise its filter assumes). The horizon is the prediction's; the
reference is known over the graph's preview (10 steps by default, as the RNF's) and held beyond it.
"""

from __future__ import annotations

from auv_graph.schema import Section, nested
from auv_rnf_controller.estimator import KalmanFilter, NoiseModel, filter_model
from auv_rnf_controller.kinds import Kind
from auv_rnf_controller.lqi_kind import ESTIMATOR
from auv_rnf_controller.mpc import EstimatedMpc
from auv_rnf_controller.oracle_kind import ORACLE, oracle_settings
from auv_vehicles.params import VehicleParams

SETTINGS = Section({k: f for k, f in ORACLE.fields.items() if k != "disturbance_tau"}
                   | {"estimator": nested(ESTIMATOR)}, "the deployable MPC")


def _build(spec: dict, channel: str, params: VehicleParams, model: VehicleParams, dt: float,
           plant_dt: float) -> EstimatedMpc:
    """On the design model ``model`` (a vehicle knows no other), its filter on the same."""
    settings = oracle_settings(spec, channel, SETTINGS)
    noise = NoiseModel(**ESTIMATOR.check(spec.get("estimator"), "controller.estimator"))
    estimator = KalmanFilter(filter_model(model, channel, dt, noise, plant_dt=plant_dt or 0.01))
    return EstimatedMpc(channel, model, dt, estimator, settings, plant_dt=plant_dt or 0.01)


KIND = Kind("mpc", "MPC on estimate (deployable)", _build, SETTINGS, parts=("fins",), order=4.5, cost=3.8,
            live_note="the MPC is solved at start from the scenario's weights")
