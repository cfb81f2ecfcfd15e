"""What every shipped plant model shares: the checked plant step, the fin servos, the seeded
disturbance streams and the command rule (a non-finite command is rejected, counted and the
last one kept). A model adds its state, ``reset`` and ``_advance(fins)``."""

from __future__ import annotations

import math

import numpy as np

from auv_plant_sim.disturbance import DisturbanceConfig, Disturbances
from auv_plant_sim.servo import FinServos
from auv_vehicles.params import VehicleParams


class FinnedPlant:
    """The part of a :class:`auv_plant_sim.models.Plant` that is not the hull's equations."""

    def __init__(self, params: VehicleParams, disturbance: DisturbanceConfig | None = None,
                 seed: int = 0, dt: float = 0.01, initial: dict | None = None) -> None:
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"plant dt must be > 0 s, got {dt}")
        self.params, self.dt, self.seed = params, dt, seed
        self.cfg = disturbance or DisturbanceConfig()
        self.servos = FinServos(params.fins, 2)
        self._initial = dict(initial or {})

    def _start(self) -> None:
        """The fins, the random streams and the counters at their start (every ``reset``). The
        current's first sample is its state at t = 0, so the run does not start with a spurious
        jump in the current (an impulse of −M_RB ν̇_c)."""
        self.servos.reset()
        self.dist = Disturbances(self.cfg, self.dt, self.seed)
        self.k = 0
        self.t = 0.0
        self.rejected_commands = 0
        self._last_cmd = (0.0, 0.0)
        self._speed, self._direction = self.dist.speed.next(), self.dist.direction.next()

    def step(self, command: tuple[float, float] | np.ndarray) -> None:
        """Advance one dt with fin commands (rudder, stern) [rad]; non-finite ones are rejected."""
        cmd = (float(command[0]), float(command[1])) if len(command) == 2 else ()
        if not cmd or not (math.isfinite(cmd[0]) and math.isfinite(cmd[1])):
            self.rejected_commands += 1
            cmd = self._last_cmd
        self._last_cmd = cmd
        self._advance(self.servos.step(cmd, self.dt))
        self.k += 1
        self.t = self.k * self.dt

    def _advance(self, fins: np.ndarray) -> None:
        raise NotImplementedError

    def _true_rates(self) -> tuple[float, float, float]:
        raise NotImplementedError

    def rates(self) -> tuple[float, float, float]:
        """The gyro's reading: the true (p, q, r) plus its bias and noise (:meth:`Disturbances.gyro_error`)."""
        e = self.dist.gyro_error()
        p, q, r = self._true_rates()
        return float(p + e[0]), float(q + e[1]), float(r + e[2])

    @property
    def fins(self) -> np.ndarray:
        return self.servos.angle
