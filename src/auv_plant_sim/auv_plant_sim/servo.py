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
        """Move every fin one step h towards its command. Plain floats, the clamps written out
        (this runs 100 times a simulated second); a NaN passes through them, as min/max would not
        say."""
        lim = self.limits
        amax, dmax, alpha = lim.max_angle, lim.max_rate * h, 1.0 - math.exp(-h / lim.time_constant)
        angle = self.angle
        for i, c in enumerate(command):
            a, c = float(angle[i]), float(c)
            c = amax if c > amax else -amax if c < -amax else c
            change = alpha * (c - a)
            change = dmax if change > dmax else -dmax if change < -dmax else change
            a += change
            angle[i] = amax if a > amax else -amax if a < -amax else a  # inside ±amax but for rounding (alpha 1.0)
        return angle
