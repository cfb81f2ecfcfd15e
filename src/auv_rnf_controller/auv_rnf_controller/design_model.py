"""A channel's design model, as the model-based kinds see it: the plane states the channel keeps and
the fin angle behind the servo's first-order lag (its rate limit and saturation are not linear and
are left out), the input the fin command. The LQI designs on it (:mod:`auv_rnf_controller.lqi`) and
the state estimator filters on it (:mod:`auv_rnf_controller.estimator`).
"""

from __future__ import annotations

import numpy as np

from auv_vehicles.models import LinearModel, dive_model, steering_model
from auv_vehicles.params import VehicleParams

PLANE_STATES = {"yaw": [0, 1, 2], "pitch": [0, 1], "depth": [0, 1, 2]}
"""The plane-model states each channel's design keeps (pitch drops the depth)."""


def plane_model(p: VehicleParams, channel: str) -> LinearModel | None:
    """The linear plane model a channel's design is cut from (the rudder channel: none, the servo alone)."""
    if channel == "rudder":
        return None
    return steering_model(p) if channel == "yaw" else dive_model(p)


def channel_model(p: VehicleParams, channel: str) -> tuple[np.ndarray, np.ndarray, int, list[int]]:
    """Continuous (A, B) over [plant states…, δ] (input: the fin command through the servo lag),
    the output index, and the plane-model states used (:data:`PLANE_STATES`)."""
    tau = p.fins.time_constant
    if channel == "rudder":
        return np.array([[-1.0 / tau]]), np.array([1.0 / tau]), 0, []
    m, idx = plane_model(p, channel), PLANE_STATES[channel]
    out = 1 if channel == "pitch" else 2
    n = len(idx)
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = m.A[np.ix_(idx, idx)]
    A[:n, n] = m.B[idx]
    A[n, n] = -1.0 / tau
    B = np.zeros(n + 1)
    B[n] = 1.0 / tau
    return A, B, out, idx
