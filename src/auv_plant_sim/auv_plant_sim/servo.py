"""Fin servo: first-order lag, rate limit and saturation, stepped with the plant."""

from __future__ import annotations

import math

import numpy as np

from auv_vehicles.params import FinLimits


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
        # Clamps written out (min(max(x, lo), hi) without the calls, NaN passing through).
        for i, c in enumerate(command):
            a, cmd = float(angle[i]), float(c)
            cmd = amax if cmd > amax else -amax if cmd < -amax else cmd
            change = alpha * (cmd - a)
            change = dmax if change > dmax else -dmax if change < -dmax else change
            new = a + change  # inside ±amax but for rounding (when alpha is 1.0, e.g.)
            angle[i] = amax if new > amax else -amax if new < -amax else new
        return self.angle
