"""How well an identified plane predicts data it was not fitted on: NRMSE fit of H-step predictions.

fit % = 100 (1 − ‖y − ŷ‖ / ‖y − mean y‖) of ŷ_{k+H}, predicted from the Kalman state at k and
the fins of k … k+H−1 alone (no measurement after k). The heading is open-loop unstable on
some vehicles, so a free-run simulation is no measure over minutes; H = 1 s is half the time
constant of the unstable yaw mode on ``paper``. Beside it, the same fit of the persistence
prediction ŷ_{k+H} = y_k: what a model must beat.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_vehicles.identification.fit import BURN_IN, PlaneData, PlaneFit
from auv_vehicles.identification.predictor import predict_ahead

HORIZON = 1.0
"""Prediction horizon [s] of the held-out fit."""


def nrmse_fit(y: np.ndarray, yhat: np.ndarray) -> float:
    """100 (1 − ‖y − ŷ‖ / ‖y − mean y‖) [%]."""
    return float(100.0 * (1.0 - np.linalg.norm(y - yhat) / np.linalg.norm(y - np.mean(y))))


@dataclass(frozen=True)
class HeldOut:
    """Per output of the plane: the model's fit and the persistence prediction's, on one record."""

    record: str
    horizon: float
    fit: dict[str, float]
    persistence: dict[str, float]


def held_out(fit: PlaneFit, data: PlaneData, horizon: float = HORIZON) -> HeldOut:
    """The fitted model's H-step prediction fit on ``data``."""
    _, states, model = fit.problem.innovations(fit.theta, data)
    h = int(round(horizon / data.dt))
    burn = int(round(BURN_IN / data.dt))
    yhat = predict_ahead(model, states, data.fins, h)[burn:]
    y = data.y[h + burn:]
    y_last = data.y[burn:-h]
    names = fit.plane.outputs
    return HeldOut(data.name, horizon,
                   {n: nrmse_fit(y[:, i], yhat[:, i]) for i, n in enumerate(names)},
                   {n: nrmse_fit(y[:, i], y_last[:, i]) for i, n in enumerate(names)})
