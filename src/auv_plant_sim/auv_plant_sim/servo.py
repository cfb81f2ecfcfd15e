"""Fin servo: first-order lag, rate limit and saturation, stepped with the plant."""

from __future__ import annotations

import math

import numpy as np

from auv_plant_sim.params import FinLimits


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
        amax, dmax = lim.max_angle, lim.max_rate * h
        alpha = 1.0 - math.exp(-h / lim.time_constant)
        for i, c in enumerate(command):
            a = float(self.angle[i])
            cmd = min(max(float(c), -amax), amax)
            change = min(max(alpha * (cmd - a), -dmax), dmax)
            self.angle[i] = min(max(a + change, -amax), amax)
        return self.angle
