"""The plane's Kalman one-step predictor at the control period, and its H-step-ahead predictions.

The fin moves within a control period (servo lag, rate limit), so the input is the fin's
angle on each of ``substeps`` substeps h = dt/substeps, each held over its substep (exact
ZOH): x_{k+1} = Φ x_k + Σ_j Φ_h^{N−1−j} Γ_h δ_{k,j}, Φ = Φ_h^N. Process noise drives the
disturbance states only, measurement noise is white; the steady-state Kalman gain K of that
model gives the innovations e_k = y_k − C x̂_{k|k−1}, x̂_{k+1|k} = Φ x̂ + G δ_k + K e_k. The
recursion is solved in the modal coordinates of Φ − K C with :func:`scipy.signal.lfilter`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are
from scipy.signal import lfilter

from auv_vehicles.identification.structure import Augmented
from auv_vehicles.models import discretize


@dataclass(frozen=True)
class Discrete:
    """x_{k+1} = Phi x_k + G δ_k (δ_k the substep angles of period k), y = C x."""

    Phi: np.ndarray
    G: np.ndarray   # (nx, substeps)
    C: np.ndarray


def lift(aug: Augmented, dt: float, substeps: int) -> Discrete:
    """The control-period model whose input is the fin angle on each substep."""
    phi_h, gam_h = discretize(aug.A, aug.B, dt / substeps)
    cols = [gam_h]
    for _ in range(substeps - 1):
        cols.append(phi_h @ cols[-1])
    G = np.stack(cols[::-1], axis=1)
    return Discrete(np.linalg.matrix_power(phi_h, substeps), G, aug.C)


def kalman_gain(model: Discrete, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Steady-state predictor gain for process noise ``q`` on the disturbance states (the last
    len(q) states) and measurement noise ``r`` per output; a floor of 1e-12 max(q) on every state
    keeps the Riccati equation solvable when a mode is barely driven."""
    nx = model.Phi.shape[0]
    Q = np.zeros((nx, nx))
    Q[nx - q.size:, nx - q.size:] = np.diag(q)
    Q += np.eye(nx) * 1e-12 * float(np.max(q))
    R = np.diag(r)
    P = solve_discrete_are(model.Phi.T, model.C.T, Q, R)
    return model.Phi @ P @ model.C.T @ np.linalg.inv(model.C @ P @ model.C.T + R)


def _linear_recursion(F: np.ndarray, s: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """x_0 = x0, x_{k+1} = F x_k + s_k for k < n−1: the (n, nx) states."""
    lam, V = np.linalg.eig(F)
    if np.linalg.cond(V) < 1e8:
        w = np.linalg.solve(V, s.T.astype(complex))        # (nx, n)
        z = np.empty_like(w)
        for i, li in enumerate(lam):
            z[i, 0] = 0.0
            z[i, 1:] = lfilter([1.0], [1.0, -li], w[i, :-1])
        z += np.power.outer(lam, np.arange(s.shape[0])) * np.linalg.solve(V, x0.astype(complex))[:, None]
        return (V @ z).real.T
    x = np.empty((s.shape[0], F.shape[0]))
    x[0] = x0
    for k in range(s.shape[0] - 1):
        x[k + 1] = F @ x[k] + s[k]
    return x


def innovations(model: Discrete, K: np.ndarray, fins: np.ndarray, y: np.ndarray,
                x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-step innovations (n, ny) and the predicted states x̂_{k|k−1} (n, nx).

    ``fins`` (n, substeps) the fin angle on each substep, ``y`` (n, ny) the measured outputs.
    """
    F = model.Phi - K @ model.C
    s = fins @ model.G.T + y @ K.T
    x = _linear_recursion(F, s, x0)
    return y - x @ model.C.T, x


def predict_ahead(model: Discrete, states: np.ndarray, fins: np.ndarray, horizon: int) -> np.ndarray:
    """ŷ_{k+H} from the predicted state x̂_{k|k−1} and the fins of periods k … k+H−1, for every
    k with k+H in the record: (n − H, ny), row i the prediction of y_{i+H}."""
    n = states.shape[0] - horizon
    u = fins @ model.G.T
    x = states[:n].copy()
    for i in range(horizon):
        x = x @ model.Phi.T + u[i:i + n]
    return x @ model.C.T


def initial_state(model: Discrete, y0: np.ndarray, n_plant: int) -> np.ndarray:
    """The state that reproduces the first measurement, everything else at rest."""
    x0 = np.zeros(model.Phi.shape[0])
    x0[:n_plant] = np.linalg.lstsq(model.C[:, :n_plant], y0, rcond=None)[0]
    return x0
