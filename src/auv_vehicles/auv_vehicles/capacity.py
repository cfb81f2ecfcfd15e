"""What a vehicle can do on half its fins: the turn and depth rates a reference may ask for.

A mission's references are shaped (``auv_rnf_controller.governor``) so that the controller
is never asked to turn or change depth faster than the vehicle can while keeping half of
its fin travel for disturbance rejection. The rule, from the linear models of
:mod:`auv_vehicles.models` (docs/interfaces.md says the same):

* **Turn rate** r_max = |r/δr| · f · δ_max, where r/δr is the steady turn per unit rudder
  of the sway–yaw equations (the equilibrium N ν = b δr, which is the trim of a held turn
  even where the open loop is unstable), f = :data:`FIN_SHARE` and δ_max the rudder's
  angle limit.
* **Depth rate** w_max = u₀ · min(|θ/δs| · f · δ_max, θ_max): the pitch the stern planes
  hold against the hydrostatic restoring moment (θ/δs = M_δ / (W (z_G − z_B))), capped at
  :data:`PITCH_MAX`, times the forward speed (ż = −u₀ θ). A set with heave
  (:func:`auv_vehicles.models.dive_plane_model`) holds a steady dive with a heave velocity
  too: w_max = min(|ż/δs| · f · δ_max, u₀ θ_max), ż/δs = w/δs − u₀ θ/δs from the trim
  ẇ = q̇ = 0, which is the rule above when w stays 0.
* **Accelerations** r_max / (2 T) and w_max / (2 T), with T the time constant of the
  plane's slowest mode (1 / min |Re λ| of the sway–yaw or the pitch (and heave) dynamics): the rate
  builds over about twice the time the hull needs to respond.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_vehicles.models import dive_plane_model, has_heave, heave_hold, steering_mass_damping, steering_model
from auv_vehicles.params import VehicleParams

FIN_SHARE = 0.5
"""Share of the fin angle limit a shaped reference may use up; the rest is the controller's."""
PITCH_MAX = math.radians(15.0)
"""Steepest pitch a depth change is shaped for [rad] (half the linear model's 30°)."""


@dataclass(frozen=True)
class Capacity:
    """Rate and acceleration limits of the shaped references (SI: rad/s, rad/s², m/s, m/s²)."""

    turn_rate: float
    turn_accel: float
    depth_rate: float
    depth_accel: float

    def limits(self, channel: str) -> tuple[float, float]:
        """(rate, acceleration) for a channel's reference: yaw or depth (others are not shaped)."""
        if channel == "yaw":
            return self.turn_rate, self.turn_accel
        if channel == "depth":
            return self.depth_rate, self.depth_accel
        raise ValueError(f"only yaw and depth references are shaped, not {channel}")


def _slowest_time_constant(A: np.ndarray) -> float:
    return 1.0 / float(np.min(np.abs(np.linalg.eigvals(A).real)))


def turn_rate_for(turn_per_rad: float, max_angle: float) -> float:
    """The turn rate [rad/s] on :data:`FIN_SHARE` of a rudder of ``max_angle`` [rad] that turns the
    vehicle ``turn_per_rad`` [rad/s per rad] in a steady turn (either sign)."""
    return abs(turn_per_rad) * FIN_SHARE * max_angle


def depth_rate_for(pitch_per_rad: float, max_angle: float, u0: float) -> float:
    """The depth rate [m/s] at speed ``u0`` [m/s] on :data:`FIN_SHARE` of stern planes of ``max_angle``
    [rad] that hold the vehicle at ``pitch_per_rad`` [rad per rad] (either sign), capped at :data:`PITCH_MAX`."""
    return abs(u0) * min(abs(pitch_per_rad) * FIN_SHARE * max_angle, PITCH_MAX)


def steady_gains(p: VehicleParams) -> tuple[float, float]:
    """The design model's steady turn per unit rudder [1/s] and pitch per unit stern plane [-] (signed)."""
    M, N, b = steering_mass_damping(p)
    turn = float(np.linalg.solve(N, b)[1])
    if has_heave(p):
        return turn, heave_trim(p)[0]
    dive = dive_plane_model(p)
    return turn, -float(dive.B[0] / dive.A[0, 1])  # q' = A01 θ + B0 δs = 0


def heave_trim(p: VehicleParams) -> tuple[float, float]:
    """A set with heave: (θ, ż) per unit stern plane [-, m/s per rad] of the steady dive ẇ = q̇ = 0, q = 0."""
    (w_theta, _), (delta_theta, _) = heave_hold(dive_plane_model(p))
    return float(1.0 / delta_theta), float((w_theta - p["u0"]) / delta_theta)


def capacity(p: VehicleParams) -> Capacity:
    """The module docstring's limits for parameter set ``p``."""
    turn_per_rad, pitch_per_rad = steady_gains(p)
    turn_rate = turn_rate_for(turn_per_rad, p.fins.max_angle)
    T_steer = _slowest_time_constant(steering_model(p).A[:2, :2])
    dive = dive_plane_model(p)
    if has_heave(p):
        _, sink_per_rad = heave_trim(p)
        depth_rate = min(abs(sink_per_rad) * FIN_SHARE * p.fins.max_angle, abs(p["u0"]) * PITCH_MAX)
    else:
        depth_rate = depth_rate_for(pitch_per_rad, p.fins.max_angle, p["u0"])
    T_dive = _slowest_time_constant(dive.A[:-1, :-1])
    return Capacity(turn_rate, turn_rate / (2.0 * T_steer), depth_rate, depth_rate / (2.0 * T_dive))
