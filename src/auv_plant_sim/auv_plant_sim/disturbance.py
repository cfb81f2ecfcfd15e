"""Seeded disturbances: first-order Gauss–Markov processes (Fossen 2011, ch. 8).

A Gauss–Markov process ẋ = −x/τ + w with stationary standard deviation σ is sampled
exactly: x_{k+1} = a x_k + σ √(1 − a²) n_k, a = e^{−h/τ}. Samples are made in blocks
(the recursion carrying its state from block to block), so a process gives the same numbers
however long the run and however it is stepped.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields
from itertools import accumulate, chain, repeat

import numpy as np

from auv_graph.schema import Field, Section, number

BLOCK = 4096


class GaussMarkov:
    """First-order Gauss–Markov process with mean ``mean``, stationary std ``sigma``.

    ``next()`` gives the next sample (one step h later). It is the ``__next__`` of an iterator
    over the blocks (or of ``repeat(mean)`` when σ is 0): a plant takes five samples every
    plant step, and a C-level call costs a fraction of a Python method's.
    """

    def __init__(self, sigma: float, tau: float, h: float, rng: np.random.Generator, mean: float = 0.0):
        if sigma < 0 or tau <= 0 or h <= 0:
            raise ValueError(f"GaussMarkov needs sigma >= 0, tau > 0, h > 0 (got {sigma}, {tau}, {h})")
        self.sigma, self.tau, self.h, self.mean = sigma, tau, h, mean
        self.a = math.exp(-h / tau)
        self._rng = rng
        self._x = sigma * rng.standard_normal()
        self.next: Callable[[], float] = (repeat(mean).__next__ if sigma == 0.0
                                          else chain.from_iterable(self._blocks()).__next__)

    def _blocks(self) -> Iterator[list[float]]:
        """Block after block of samples, the mean added; each drawn when the last is used up."""
        a, mean = self.a, self.mean
        while True:
            drive = self.sigma * math.sqrt(1.0 - a**2) * self._rng.standard_normal(BLOCK)
            # x_{k+1} = a x_k + drive_k: the products and sums of scipy.signal.lfilter([1], [1, −a]),
            # float for float (tests/test_disturbance.py), without importing scipy.signal (a second
            # at every plant's start).
            block = list(accumulate(drive.tolist(), lambda x, d: a * x + d, initial=self._x))[1:]
            self._x = block[-1]
            yield [mean + x for x in block]


@dataclass(frozen=True)
class DisturbanceConfig:
    """Disturbance levels (SI, angles in rad). Zero sigma switches a process off."""

    current_speed: float = 0.0          # mean horizontal current [m/s]
    current_speed_sigma: float = 0.0    # [m/s]
    current_speed_tau: float = 60.0     # [s]
    current_direction: float = 0.0      # mean direction the current flows to, from north [rad]
    current_direction_sigma: float = 0.0  # [rad]
    current_direction_tau: float = 120.0  # [s]
    vertical_current_sigma: float = 0.0  # w_c, positive down [m/s]
    vertical_current_tau: float = 30.0   # [s]
    yaw_moment_sigma: float = 0.0       # N_ext [N·m]
    yaw_moment_tau: float = 5.0         # [s]
    pitch_moment_sigma: float = 0.0     # M_ext [N·m]
    pitch_moment_tau: float = 5.0       # [s]
    noise_yaw: float = 0.0              # sensor noise std [rad]
    noise_pitch: float = 0.0            # [rad]
    noise_depth: float = 0.0            # [m]
    noise_fins: float = 0.0             # [rad]
    noise_gyro: float = 0.0             # gyro white noise std per sample, each axis [rad/s]
    gyro_bias: float = 0.0              # std of the gyro's turn-on bias, each axis [rad/s]

    @classmethod
    def from_dict(cls, d: dict | None, where: str = "disturbance") -> DisturbanceConfig:
        """From a scenario's ``disturbance`` section; ConfigError names a bad key's path."""
        return cls(**DISTURBANCE.check(d, where))


class Disturbances:
    """All processes of one run, each on its own child generator of the run's seed."""

    def __init__(self, cfg: DisturbanceConfig, h: float, seed: int) -> None:
        self.cfg = cfg
        # spawn(7)'s first six children are spawn(6)'s: the gyro's stream changes no other's numbers.
        rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(7)]
        self.speed = GaussMarkov(cfg.current_speed_sigma, cfg.current_speed_tau, h, rngs[0], cfg.current_speed)
        self.direction = GaussMarkov(cfg.current_direction_sigma, cfg.current_direction_tau, h, rngs[1],
                                     cfg.current_direction)
        self.vertical = GaussMarkov(cfg.vertical_current_sigma, cfg.vertical_current_tau, h, rngs[2])
        self.yaw_moment = GaussMarkov(cfg.yaw_moment_sigma, cfg.yaw_moment_tau, h, rngs[3])
        self.pitch_moment = GaussMarkov(cfg.pitch_moment_sigma, cfg.pitch_moment_tau, h, rngs[4])
        self.noise_rng = rngs[5]
        self.gyro_rng = rngs[6]
        self.gyro_bias = cfg.gyro_bias * self.gyro_rng.standard_normal(3)
        """[rad/s] The gyro's turn-on bias (p, q, r), drawn once a run."""

    def sensor_noise(self) -> np.ndarray:
        """Noise for [yaw, pitch, depth, rudder, stern], one draw per measurement."""
        c = self.cfg
        scale = np.array([c.noise_yaw, c.noise_pitch, c.noise_depth, c.noise_fins, c.noise_fins])
        return scale * self.noise_rng.standard_normal(5)

    def gyro_error(self) -> np.ndarray:
        """The gyro's error on (p, q, r): its bias plus white noise, one draw per reading."""
        return self.gyro_bias + self.cfg.noise_gyro * self.gyro_rng.standard_normal(3)


def _field(name: str, default: float) -> Field:
    unit = {"current_speed": "m/s", "current_direction": "rad", "vertical_current": "m/s",
            "yaw_moment": "N·m", "pitch_moment": "N·m", "noise_yaw": "rad", "noise_pitch": "rad",
            "noise_depth": "m", "noise_fins": "rad", "noise_gyro": "rad/s", "gyro_bias": "rad/s"}
    if name.endswith("_tau"):
        return number(default, "Gauss–Markov time constant", "s", lo=0.0, lo_open=True)
    base = name.removesuffix("_sigma")
    if name == "current_direction":
        return number(default, "mean direction the current flows to, from north", "rad")
    if name == "gyro_bias":
        return number(default, "standard deviation of the gyro's turn-on bias, each axis", "rad/s", lo=0.0)
    doc = "stationary standard deviation" if name.endswith("_sigma") else "level"
    return number(default, doc, unit[base], lo=0.0)


def disturbance_section() -> Section:
    """The ``disturbance`` section: one field per DisturbanceConfig field, same name and default
    (a function so the tests can build it again; DISTURBANCE is its value at import)."""
    return Section({f.name: _field(f.name, f.default) for f in fields(DisturbanceConfig)},
                   "disturbance levels (zero sigma: that process off)")


DISTURBANCE = disturbance_section()
