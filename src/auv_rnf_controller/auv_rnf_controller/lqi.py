"""LQI: discrete LQR with integral action on the true (also a perturbed) model.

It flies on the state a Kalman filter estimates from the measurements
(:mod:`auv_rnf_controller.estimator`: the channel's output, the measured fin angle), as a real
vehicle would; without a filter it reads the simulator's noise-free state
(``Observation.true_state``), which no real vehicle offers. A model-based baseline beside the
MPC oracle (:mod:`oracle`), the best achievable. The design model
(:mod:`auv_rnf_controller.design_model`) includes the fin servo lag as a state. Reference
tracking: the state is driven towards the reference trajectory's steady state x_r(r, ṙ, r̈)
with the feedforward fin u_r that holds it, and the integrator removes what the feedforward
misses. Anti-windup: the integrator is frozen while the command is saturated and the error would drive it further.

Depth with a ``ff_rate_max`` (a vehicle's design, as the depth cascades'): the reference
pitch θ_r = −ż_r/u₀ moves at most that fast, from 0 at the start, and its rate q_r is the
limited one's while the limit acts. A sine's θ_r(0) is otherwise a pitch step (10° on
remus100) that the LQI overshoots past the linear range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

from auv_graph.contract import body_rate
from auv_rnf_controller.base import ControlOutput, Observation, channel_error, channel_state
from auv_rnf_controller.design_model import channel_model, design_states, plane_model
from auv_rnf_controller.estimator import KalmanFilter, measurement_vector
from auv_vehicles.models import discretize, heave_hold
from auv_vehicles.params import VehicleParams


@dataclass(frozen=True)
class LqiWeights:
    """Cost weights: output error [1/unit²], integral, fin command [1/rad²]."""

    q_output: float = 1000.0
    q_rate: float = 1.0
    q_integral: float = 100.0
    r_input: float = 1.0


# Chosen on tuning seed 101 (200 s sine runs, the suite's disturbance): the largest
# output weights that keep the fins out of saturation; yaw softer (100/10), since at
# 1000 the oracle saturated on random references, and at 300 it saturated at the start
# of runs on a plant with 0.7 x N_r and the unstable yaw ran away (docs/tuning.md).
DEFAULT_WEIGHTS = {
    "rudder": LqiWeights(q_output=1000.0, q_rate=0.0, q_integral=100.0, r_input=1.0),
    "yaw": LqiWeights(q_output=100.0, q_rate=1.0, q_integral=10.0, r_input=1.0),
    "pitch": LqiWeights(q_output=1000.0, q_rate=1.0, q_integral=100.0, r_input=1.0),
    "depth": LqiWeights(q_output=10.0, q_rate=1.0, q_integral=1.0, r_input=1.0),
}


def lqi_gain(A: np.ndarray, B: np.ndarray, out: int, dt: float, w: LqiWeights,
             rate_index: int | None) -> np.ndarray:
    """Discrete LQI gain over [x, ∫e] for the ZOH model at dt."""
    Ad, Bd = discretize(A, B, dt)
    n = A.shape[0]
    Aa = np.eye(n + 1)
    Aa[:n, :n] = Ad
    Aa[n, out] = -dt  # ∫(r − y): the state error is x − x_r, so the integrator sees −y
    Ba = np.concatenate((Bd, [0.0])).reshape(-1, 1)
    Q = np.zeros((n + 1, n + 1))
    Q[out, out] = w.q_output
    if rate_index is not None:
        Q[rate_index, rate_index] = w.q_rate
    Q[n, n] = w.q_integral
    R = np.array([[w.r_input]])
    P = solve_discrete_are(Aa, Ba, Q, R)
    return np.linalg.solve(R + Ba.T @ P @ Ba, Ba.T @ P @ Aa).ravel()


class Lqi:
    """Controller protocol; on the ``estimator``'s state, or without one on ``obs.true_state``."""

    def __init__(self, channel: str, params: VehicleParams, dt: float, u_max: float,
                 weights: LqiWeights | None = None, ff_rate_max: float = math.inf,
                 estimator: KalmanFilter | None = None) -> None:
        if not ff_rate_max > 0:
            raise ValueError(f"LQI: ff_rate_max must be > 0 rad/s, got {ff_rate_max}")
        self.channel, self.dt, self.u_max, self.p = channel, dt, u_max, params
        self.max_step = ff_rate_max * dt
        self.estimator = estimator
        self._reads_rate = estimator is not None and "rate" in estimator.model.measured
        self.A, self.B, self.out, self.idx = channel_model(params, channel)
        self.states = design_states(params, channel)
        if estimator is None and "w" in self.states:
            raise ValueError(f"LQI on the true state: the {channel} design of set '{params.name}' has the heave "
                             "velocity w as a state, which sim/true_state does not carry; fly it on the "
                             "estimate (state: estimated)")
        rate = {"yaw": "r", "pitch": "q", "depth": "theta"}.get(channel)  # depth: θ, its rate/u₀
        self.K = lqi_gain(self.A, self.B, self.out, dt, weights or DEFAULT_WEIGHTS[channel],
                          None if rate is None else self.states.index(rate))
        self._hold = heave_hold(plane_model(params, channel)) if "w" in self.states else None
        if channel == "yaw":
            # Steady turn at unit yaw rate: 0 = A[:2] x + B δ solved for (v, δ); scales with ψ̇_r.
            M = np.column_stack((self.A[:2, 0], self.A[:2, 3]))
            self._turn = np.linalg.solve(M, -self.A[:2, 1])
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self.theta_prev = 0.0
        self.u_last = 0.0
        if self.estimator is not None:
            self.estimator.reset()

    def _state(self, obs: Observation) -> np.ndarray:
        """[plant states…, δ]: the filter's estimate after this step's measurement, or the true state."""
        if self.estimator is None:
            return channel_state(obs, self.channel, self.idx, "LQI")
        rate = body_rate(self.channel, obs.meas) if self._reads_rate else None
        x = self.estimator.step(self.u_last, measurement_vector(self.channel, obs.meas, rate))
        return x[: self.A.shape[0]].copy()

    def _derivatives(self, obs: Observation) -> tuple[float, float]:
        seq = np.array((obs.ref,) + tuple(obs.ref_preview[:2]))
        d1 = (seq[1] - seq[0]) / self.dt if seq.size > 1 else 0.0
        d2 = (seq[2] - 2 * seq[1] + seq[0]) / self.dt**2 if seq.size > 2 else 0.0
        return d1, d2

    def _reference_state(self, obs: Observation) -> np.ndarray:
        """Steady trajectory state x_r (incl. the feedforward fin angle) for r, ṙ, r̈."""
        r, (r1, r2) = obs.ref, self._derivatives(obs)
        n = self.A.shape[0]
        xr = np.zeros(n)
        xr[self.out] = r
        if self.channel == "yaw":
            xr[1] = r1
            xr[0], xr[3] = self._turn * r1
        elif self._hold is not None:
            self._heave_reference(xr, r, r1, r2)
        elif self.channel == "pitch":
            xr[0] = r1
            xr[2] = -(self.A[0, 0] * r1 + self.A[0, 1] * r) / self.A[0, 2]
        elif self.channel == "depth":
            u0 = self.p["u0"]
            theta_r, q_r = self._limited_pitch(-r1 / u0, -r2 / u0)
            xr[0], xr[1] = q_r, theta_r
            xr[3] = -(self.A[0, 0] * q_r + self.A[0, 1] * theta_r) / self.A[0, 3]
        return xr

    def _limited_pitch(self, theta_r: float, q_r: float) -> tuple[float, float]:
        """The depth reference pitch and its rate under ``ff_rate_max`` (the module docstring)."""
        if math.isfinite(self.max_step):
            limited = min(max(theta_r, self.theta_prev - self.max_step), self.theta_prev + self.max_step)
            if limited != theta_r:
                theta_r, q_r = limited, (limited - self.theta_prev) / self.dt
            self.theta_prev = theta_r
        return theta_r, q_r

    def _heave_reference(self, xr: np.ndarray, r: float, r1: float, r2: float) -> None:
        """x_r of a design with heave (:func:`auv_vehicles.models.heave_hold`): pitch θ_r = r, q_r = ṙ; depth θ_r and
        q_r from ż_r and z̈_r, then limited; w and δ hold them."""
        s = self.states
        if self.channel == "pitch":
            theta_r, q_r = r, r1
        else:
            slope = 1.0 / (self._hold[0, 0] - self.p["u0"])  # θ per unit ż at q = 0 (heave_hold)
            theta_r, q_r = self._limited_pitch(slope * r1, slope * r2)
        w, delta = self._hold @ np.array((theta_r, q_r))
        xr[s.index("theta")], xr[s.index("q")], xr[s.index("w")], xr[-1] = theta_r, q_r, w, delta

    def step(self, obs: Observation) -> ControlOutput:
        x = self._state(obs)
        xr = self._reference_state(obs)
        e = channel_error(self.channel, obs.ref, x[self.out])
        dx = x - xr
        dx[self.out] = -e
        u_ff = xr[-1]
        u = u_ff - self.K[:-1] @ dx - self.K[-1] * self.integral
        u_sat = min(max(u, -self.u_max), self.u_max)
        pushing = (u > self.u_max and -self.K[-1] * e > 0) or (u < -self.u_max and -self.K[-1] * e < 0)
        if not pushing:
            self.integral += self.dt * e
        self.u_last = u_sat
        status = {"saturated": float(u_sat != u), "error": e}
        if self.estimator is not None:
            status["estimate_skipped"] = float(self.estimator.counts["skipped_updates"])
        return ControlOutput(float(u_sat), status)

