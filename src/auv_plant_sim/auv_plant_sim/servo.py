"""Fin servo: first-order lag, rate limit and saturation, stepped with the plant."""

from __future__ import annotations

import math

import numpy as np

from auv_vehicles.params import FinLimits


def _clamp(x: float, limit: float) -> float:
    """x clipped to ±limit; NaN passes through (min(max(x, −limit), limit) would not say so)."""
    return limit if x > limit else -limit if x < -limit else x


class FinServos:
    """Any number of fins sharing one set of limits; angles in rad.

    Each step the command is clipped to ±max_angle, the exact first-order lag response
    over h is computed, that change is clipped to ±max_rate·h, and the angle clipped to
    ±max_angle again, so neither limit is ever passed.
    """

    def __init__(self, limits: FinLimits, n: int = 2) -> None:
        self.limits = limits
        self.angle = np.zeros(n)

    def reset(self) -> None:
        self.angle[:] = 0.0

    def step(self, command: np.ndarray, h: float) -> np.ndarray:
        """Move every fin one step h towards its command (plain floats: this runs 100 times a second)."""
        lim = self.limits
        amax, dmax, alpha = lim.max_angle, lim.max_rate * h, 1.0 - math.exp(-h / lim.time_constant)
        angle = self.angle
        for i, c in enumerate(command):
            a = float(angle[i])
            change = _clamp(alpha * (_clamp(float(c), amax) - a), dmax)
            angle[i] = _clamp(a + change, amax)  # inside ±amax but for rounding (when alpha is 1.0, e.g.)
        return self.angle
