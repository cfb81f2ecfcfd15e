"""The fin servo as the controllers model it: first-order lag, rate limit and saturation.

The MPC oracle predicts its fin path with it, and a controller whose driver has no fin
feedback (``fin_feedback: false``) estimates the fin angle from its own commands with it.
It steps exactly as the simulator's servo does (``auv_plant_sim.servo``, which the
controller package may not import): command clipped to ±max_angle, the exact lag response
over one plant step, the change clipped to ±max_rate·h, the angle clipped again.
"""

from __future__ import annotations

import math

import numpy as np

from auv_vehicles.params import FinLimits


def servo_constants(limits: FinLimits, h: float) -> tuple[float, float, float]:
    """(max angle, max change per step, lag factor 1 − e^(−h/T)) for plant step h."""
    return limits.max_angle, limits.max_rate * h, 1.0 - math.exp(-h / limits.time_constant)


def servo_path(delta: float, cmd: float, steps: int, amax: float, dmax: float, alpha: float) -> np.ndarray:
    """The fin angles after each of ``steps`` plant steps from ``delta`` towards ``cmd``."""
    cmd = min(max(cmd, -amax), amax)
    out = np.empty(steps)
    for j in range(steps):
        change = min(max(alpha * (cmd - delta), -dmax), dmax)
        delta = min(max(delta + change, -amax), amax)
        out[j] = delta
    return out


class FinEstimate:
    """Rudder and stern-plane angles estimated from the commands sent (no fin feedback)."""

    def __init__(self, limits: FinLimits, plant_dt: float, substeps: int) -> None:
        self.constants = servo_constants(limits, plant_dt)
        self.substeps = substeps
        self.angle = [0.0, 0.0]

    def advance(self, command: tuple[float, float]) -> None:
        """One control step: each fin moves ``substeps`` plant steps towards its command."""
        for i in (0, 1):
            if math.isfinite(command[i]):
                self.angle[i] = float(servo_path(self.angle[i], command[i], self.substeps, *self.constants)[-1])

    def part(self) -> tuple[float, float, float]:
        """The estimate as the ``state/fins`` part carries it (rudder, stern, 0)."""
        return self.angle[0], self.angle[1], 0.0
