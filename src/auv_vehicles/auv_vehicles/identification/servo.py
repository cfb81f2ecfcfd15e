"""The fin servo between command and fin: first-order lag, rate limit, saturation.

Stepped as the simulator's servo (``auv_plant_sim.servo``): each substep h the exact lag
response, its change clipped to ±max_rate·h, the angle to ±max_angle. The time constant is
fitted where the record has measured fins (least squares of the measured angle at each
control instant against the servo driven by the commands); rate limit and saturation are
held at the vehicle's values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from auv_vehicles.identification.data import Record
from auv_vehicles.params import FinLimits

Z95 = 1.959963984540054
"""The two-sided 95 % quantile of the normal distribution."""


def fin_substeps(cmd: np.ndarray, start: float, limits: FinLimits, tau: float, dt: float,
                 substeps: int) -> np.ndarray:
    """(n, substeps) fin angle over each substep of each control period, from the commands (n,)."""
    h = dt / substeps
    amax, dmax, alpha = limits.max_angle, limits.max_rate * h, 1.0 - math.exp(-h / tau)
    out = np.empty((cmd.size, substeps))
    a = float(start)
    for k, c in enumerate(np.clip(cmd, -amax, amax).tolist()):
        for j in range(substeps):
            change = min(max(alpha * (c - a), -dmax), dmax)
            a = min(max(a + change, -amax), amax)
            out[k, j] = a
    return out


def record_fins(rec: Record, limits: FinLimits, tau: float, substeps: int) -> np.ndarray:
    """(2, n, substeps) rudder and stern angles of a record, starting from the first measured angle (else 0)."""
    start = rec.fins[0] if rec.fins is not None else np.zeros(2)
    return np.stack([fin_substeps(rec.cmd[:, i], start[i], limits, tau, rec.dt, substeps) for i in range(2)])


@dataclass(frozen=True)
class ServoFit:
    """The fitted time constant [s], its standard error and 95 % interval, and the fin residual's std [rad]."""

    tau: float
    std: float
    residual_std: float
    samples: int

    @property
    def ci95(self) -> float:
        return Z95 * self.std


def _residuals(log_tau: np.ndarray, records: list[Record], limits: FinLimits, substeps: int) -> np.ndarray:
    tau = float(np.exp(log_tau[0]))
    parts = []
    for rec in records:
        fins = record_fins(rec, limits, tau, substeps)
        parts.append((fins[:, :-1, -1].T - rec.fins[1:]).ravel())
    return np.concatenate(parts)


def fit_time_constant(records: list[Record], limits: FinLimits, substeps: int) -> ServoFit:
    """Least-squares time constant of both fins' servo from records with measured fins."""
    res = least_squares(_residuals, [math.log(limits.time_constant)], args=(records, limits, substeps),
                        bounds=([math.log(1e-3)], [math.log(10.0)]), x_scale=1.0, diff_step=1e-4)
    tau = float(np.exp(res.x[0]))
    dof = max(res.fun.size - 1, 1)
    s2 = float(res.fun @ res.fun) / dof
    jac = res.jac[:, 0]
    std_log = math.sqrt(s2 / float(jac @ jac)) if float(jac @ jac) > 0 else math.inf
    return ServoFit(tau, tau * std_log, math.sqrt(s2), int(res.fun.size))
