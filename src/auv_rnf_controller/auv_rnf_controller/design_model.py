"""A channel's design model, as the model-based kinds see it: the plane states the channel keeps and
the fin angle behind the servo's first-order lag (its rate limit and saturation are not linear and
are left out), the input the fin command. The LQI designs on it (:mod:`auv_rnf_controller.lqi`) and
the state estimator filters on it (:mod:`auv_rnf_controller.estimator`).

The dive plane is the set's (:func:`auv_vehicles.models.dive_plane_model`): a set with heave
coefficients (an identified one, ``auv identify --heave``) gives the pitch and depth designs the
heave velocity w as a state, so the Munk moment M_w that couples heave into pitch is in what they
design on.
"""

from __future__ import annotations

import numpy as np

from auv_vehicles.models import LinearModel, dive_plane_model, steering_model
from auv_vehicles.params import VehicleParams

DROPPED = {"yaw": (), "pitch": ("z",), "depth": ()}
"""The plane-model states a channel's design leaves out (pitch: the depth)."""
OUTPUT = {"yaw": "psi", "pitch": "theta", "depth": "z"}
"""Each channel's output state."""


def plane_model(p: VehicleParams, channel: str) -> LinearModel | None:
    """The linear plane model a channel's design is cut from (the rudder channel: none, the servo alone)."""
    if channel == "rudder":
        return None
    return steering_model(p) if channel == "yaw" else dive_plane_model(p)


def plane_states(model: LinearModel, channel: str) -> list[int]:
    """The indices of the plane-model states a channel's design keeps."""
    return [i for i, s in enumerate(model.states) if s not in DROPPED[channel]]


def channel_model(p: VehicleParams, channel: str) -> tuple[np.ndarray, np.ndarray, int, list[int]]:
    """Continuous (A, B) over [plant states…, δ] (input: the fin command through the servo lag),
    the output index, and the plane-model states used (:func:`plane_states`)."""
    tau = p.fins.time_constant
    if channel == "rudder":
        return np.array([[-1.0 / tau]]), np.array([1.0 / tau]), 0, []
    m = plane_model(p, channel)
    idx = plane_states(m, channel)
    out = [m.states[i] for i in idx].index(OUTPUT[channel])
    n = len(idx)
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = m.A[np.ix_(idx, idx)]
    A[:n, n] = m.B[idx]
    A[n, n] = -1.0 / tau
    B = np.zeros(n + 1)
    B[n] = 1.0 / tau
    return A, B, out, idx


def design_states(p: VehicleParams, channel: str) -> tuple[str, ...]:
    """The names of :func:`channel_model`'s states (the plane's kept ones, then ``delta``)."""
    m = plane_model(p, channel)
    return (() if m is None else tuple(m.states[i] for i in plane_states(m, channel))) + ("delta",)


def open_loop_unstable(p: VehicleParams, channel: str) -> bool:
    """Whether a channel's design model, fins held, has a mode that grows (an eigenvalue with real part
    > 0; the kinematic integrators ψ and z are zeros, not growth). The rudder channel: the servo, stable."""
    m = plane_model(p, channel)
    if m is None:
        return False
    idx = plane_states(m, channel)
    return bool(np.linalg.eigvals(m.A[np.ix_(idx, idx)]).real.max() > 1e-9)
