"""Designs from a vehicle's model by loop shaping: the RNF's PD part, and where `auv tune` starts.

The loop is the linear one the controllers fly (:mod:`auv_rnf_controller.linear_loop`: the
channel's model behind the fin servo, discretised exactly at the control step, and the
discrete PID or the RNF's PD). Depth is the cascade: an outer PID on the inner pitch loop
closed by its own controller.

The rule is MIGO (M-constrained integral gain optimisation, Åström & Hägglund, *Advanced
PID Control*, 2006). Take the largest integral gain Ki (a PD: the largest Kp) such that:

* the closed loop is stable (every pole inside the unit circle);
* the peak sensitivity M_s = max |1/(1 + L)| is at most :data:`MS_MAX`;
* white sensor noise at the suite's level moves the fin by at most :data:`NOISE_SHARE` of
  its rate limit (RMS).

The search is over a grid of Kp, derivative times Td = Kd/Kp, integral times Ti = Kp/Ki
and derivative filter time constants :data:`FILTER_GRID` (on a vehicle with a fast
unstable yaw, the filter's lag is what limits the loop). Saturation and the rate limit are
not in the linear model; the tuner (:mod:`auv_experiments.tuning`) scores the design on
the nonlinear simulation from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_rnf_controller.linear_loop import THETA as _THETA
from auv_rnf_controller.linear_loop import closed_loop_poles, controller_tf, outer_plant, peak_sensitivity, pid_terms, plant
from auv_rnf_controller.linear_loop import freq as _freq
from auv_vehicles.capacity import capacity
from auv_vehicles.params import VehicleParams

__all__ = ["MS_MAX", "NOISE_SHARE", "Design", "as_design", "controller_tf", "design_depth_outer", "design_loop",
           "feedforward_rate", "migo", "peak_sensitivity"]

MS_MAX = 1.6
"""Peak sensitivity bound: gain margin ≥ M_s/(M_s − 1) = 2.7, phase margin ≥ 2·asin(1/(2 M_s)) = 36°."""
NOISE_SHARE = 0.25
"""Fin rate from sensor noise, RMS, as a share of the fin's rate limit."""
KP_GRID = np.logspace(-3.0, 3.0, 121)
TD_GRID = np.concatenate(([0.0], np.logspace(-1.5, 1.5, 21)))
TI_GRID = np.logspace(-0.5, 2.5, 16)
FILTER_GRID = (0.02, 0.05, 0.1)
"""Derivative filter time constants tried [s] (the RNF's default is 0.1 s)."""
_THETA_UNIFORM = (np.arange(1024) + 0.5) * math.pi / 1024  # for the noise integral


@dataclass(frozen=True)
class Design:
    """One design: gains, derivative filter, and the loop's measured margins."""

    kp: float
    ki: float
    kd: float
    filter_tau: float  # derivative filter time constant [s]
    ms: float  # peak sensitivity
    fin_rate_noise: float  # rad/s RMS
    poles_max: float  # largest closed-loop pole magnitude

    def gains(self) -> dict:
        """As :class:`~auv_rnf_controller.pid.PidGains` (the filter as N = Td/τ)."""
        n = self.kd / self.kp / self.filter_tau if self.kd > 0 and self.kp > 0 else 10.0
        return {"kp": self.kp, "ki": self.ki, "kd": self.kd, "derivative_filter": n}

    def rnf_pd(self) -> dict:
        """As the RNF's PD settings, with no decay (``r_decay`` 0).

        The paper's robust term decays, u_r = PD·e^{−Rt} (R = 1e−4 1/s), for the network to
        take over. The loop-shaped PD is the loop's only stabiliser and its margins hold at
        full gain: decayed, an open-loop unstable hull loses the margin on a long mission
        (after 1 h the PD is at 0.70 ×; remus100's PD alone then tracked yaw 1.5 × worse than
        at the start, and the network does not take the PD's place: docs/results.md)."""
        return {"kp": self.kp, "kd": self.kd, "d_filter_tau": self.filter_tau, "r_decay": 0.0}


def _noise_rms(transfer: np.ndarray, sigma: float, h: float) -> np.ndarray:
    """RMS rate [1/s] of a signal ``transfer``·(white noise σ per sample), over ``_THETA_UNIFORM``."""
    rate = transfer * (1.0 - np.exp(-1j * _THETA_UNIFORM)) / h
    return sigma * np.sqrt(np.mean(np.abs(rate) ** 2, axis=-1))


def migo(num: np.ndarray, den: np.ndarray, fin_path, h: float, sigma: float, max_rate: float,
         integral: bool, filters=FILTER_GRID, kp_grid: np.ndarray = KP_GRID, ms_max: float = MS_MAX) -> Design:
    """The module docstring's rule on the plant ``num/den``.

    ``fin_path(theta)`` is the fin angle per unit of controller output at those frequencies;
    ``filters`` the derivative filter time constants to try.
    """
    g_s, g_n = _freq(num, _THETA) / _freq(den, _THETA), _freq(num, _THETA_UNIFORM) / _freq(den, _THETA_UNIFORM)
    fin_n = fin_path(_THETA_UNIFORM)
    best: Design | None = None
    for td in TD_GRID:
        for tau in filters if td > 0 else filters[-1:]:
            for ti in TI_GRID if integral else (math.inf,):
                cand = _best_gain(num, den, g_s, g_n, fin_n, h, sigma, max_rate, td, tau, ti, kp_grid, ms_max)
                if cand is not None and (best is None or _score(cand, integral) > _score(best, integral)):
                    best = cand
    if best is None:
        raise ValueError(f"no gains on the grid stabilise this loop with M_s ≤ {ms_max} and fin-rate noise ≤ "
                         f"{NOISE_SHARE:.0%} of the rate limit")
    return best


def _score(d: Design, integral: bool) -> float:
    return d.ki if integral else d.kp


def _best_gain(num, den, g_s, g_n, fin_n, h, sigma, max_rate, td, tau, ti, kp_grid, ms_max) -> Design | None:
    """The largest Kp of the grid meeting the bounds for one (Td, τ, Ti)."""
    integral = math.isfinite(ti)
    c1 = controller_tf(1.0, 1.0 / ti if integral else 0.0, td, h, tau)
    c1s = _freq(c1[0], _THETA) / _freq(c1[2], _THETA)
    c1n = _freq(c1[0], _THETA_UNIFORM) / _freq(c1[2], _THETA_UNIFORM)
    k = kp_grid[:, None]
    ms = np.max(1.0 / np.abs(1.0 + k * g_s * c1s), axis=1)
    noise = _noise_rms(fin_n * k * c1n / (1.0 + k * g_n * c1n), sigma, h)
    for i in np.flatnonzero((ms <= ms_max) & (noise <= NOISE_SHARE * max_rate))[::-1]:
        kp = float(kp_grid[i])
        ki = kp / ti if integral else 0.0
        c = controller_tf(kp, ki, kp * td, h, tau)
        poles = np.abs(closed_loop_poles(num, den, c[0], c[2]))
        if poles.max() < 1.0 - 1e-9:
            return Design(kp, float(ki), float(kp * td), float(tau), float(ms[i]), float(noise[i]), float(poles.max()))
    return None


def design_loop(p: VehicleParams, channel: str, h: float, sigma: float, integral: bool,
                ms_max: float = MS_MAX) -> Design:
    """A PID (``integral``) or PD for rudder, yaw or pitch."""
    pl = plant(p, channel, h)
    return migo(pl.num, pl.den, lambda th: _freq(pl.fin_num, th) / _freq(pl.den, th), h, sigma,
                p.fins.max_rate, integral, ms_max=ms_max)


def design_depth_outer(p: VehicleParams, h: float, inner: Design, sigma: float, ms_max: float = MS_MAX) -> Design:
    """The cascade's outer depth PID around the pitch loop closed by the ``inner`` design.

    Its plant is pitch reference to depth; its fin path is pitch reference to fin angle, so
    the noise bound holds for the depth sensor's noise at the fin."""
    op = outer_plant(p, h, inner.rnf_pd() | {"ki": inner.ki})
    return migo(op.num, op.den, lambda th: _freq(op.fin_num, th) / _freq(op.fin_den, th), h, sigma,
                p.fins.max_rate, integral=True, kp_grid=np.logspace(-4.0, 1.0, 101), ms_max=ms_max)


def as_design(gains: dict) -> Design:
    """A PID's gains (PidGains keys) or an RNF's PD settings as a Design, for the cascade's inner loop."""
    return Design(*pid_terms(gains), math.nan, math.nan, math.nan)


def feedforward_rate(p: VehicleParams) -> float:
    """The depth cascade's feedforward rate limit [rad/s]: the pitch rate at which the vehicle's
    capacity builds its depth rate, θ̇ = ẅ_max/u₀ (:func:`auv_vehicles.capacity.capacity`: the
    depth acceleration a shaped mission may ask for, on half the fins), so an unshaped reference's
    feedforward asks the inner pitch loop no more than a shaped one would."""
    return capacity(p).depth_accel / abs(p["u0"])
