"""Robust neural feedback (RNF) controller: u = u_r + u_NN (paper eq. 5).

* u_r = (K_P e + K_D ė)·e^{−R t} (eq. 6), t counted from the last reset, ė filtered
  (first order, ``d_filter_tau``) and by default taken on the measurement (ė = −ẏ), so
  a reference step gives no derivative kick. The PD part must stabilise the loop alone:
  the yaw plant is open-loop unstable and the network may be switched off at any step.
* u_NN comes from a NARMA-L2 model of the loop it sits in: the plant seen through the
  PD, with u_r as an exogenous input of φ and u_NN as the controlled input, so its g is
  identifiable from closed-loop data with a dither (:func:`pretrain`). The network runs
  every ``nn_period`` controller steps and aims at the reference model
  e(k+d) = ρ·e(k), using the previewed y_r(k+d).
* Online identification: a sliding window of the last ``window`` NN samples, with
  ``online_iters`` RPROP iterations per controller step and a small step cap. The
  window moves under the optimiser, so ``online_rprop`` says how a sign change is
  handled: ``rprop+`` reverts every step whose gradient changed sign (it compares
  gradients only, of windows that share all rows but one); ``irprop+`` reverts only if
  the error grew, with both errors on the current window (the previous weights are
  scored on it again, one more pass over the window).
* Measured rates (``rates``, off by default): the gyro's rate about the channel's axis (r on
  yaw, q on pitch; :data:`auv_graph.contract.RATE_OF`, the ``state/rates`` part) enters φ as a
  second exogenous signal beside u_r, with the same ``n_r`` lags, so both sub-networks f and g
  see it. It changes the network's structure, so such a network is trained with it
  (``auv train --rates``) and kept apart from the shipped one (``designs/rnf_<channel>_rates.npz``).
* Guard: if the running RMS of the d-step prediction error passes ``pred_err_max``, or
  the normalised g leaves [g_min, g_max], or the command saturates more than a
  fraction ``sat_max`` of the recent time, or the measured fin moves at its rate limit
  more than a fraction ``rate_sat_max`` of it (1.0: that check off), or anything is
  non-finite, u_NN is rate-limited back to zero and u = u_r (``fallback``); it
  re-engages with hysteresis.

All of it works in positive-gain coordinates (v raises y) and commands
u = plant_sign·v (see :mod:`auv_rnf_controller.base`). Yaw is unwrapped internally.
Status values are in command units (``u_r``, ``u_nn``) and in y units (``nn_pred_err``
= y(k) − ŷ(k), the latest d-step prediction error, NaN until the first one).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from auv_graph.contract import RATE_OF, body_rate
from auv_graph.schema import Section, choice, flag, integer, number
from auv_rnf_controller.base import CHANNELS, ControlOutput, Observation, channel_error, wrap_angle
from auv_rnf_controller.narma_l2 import Dataset, NarmaConfig, NarmaL2, reference_target
from auv_rnf_controller.rprop import Rprop

ONLINE_RPROP = ("rprop+", "irprop+")
"""Online RPROP variants (``online_rprop``); both are checked in tests/test_rnf.py."""

MODES = ("rnf", "pd", "excite")
DERIVATIVES = ("measurement", "error")

_FIELDS = {
    "channel": choice(None, CHANNELS),
    "dt": number(None, lo=0.0, lo_open=True),
    "kp": number(None, lo=0.0),
    "kd": number(None, lo=0.0),
    "r_decay": number(None, lo=0.0),
    "derivative": choice(None, DERIVATIVES),
    "d_filter_tau": number(None, lo=0.0),
    "u_max": number(None, lo=0.0, lo_open=True),
    "mode": choice(None, MODES),
    "nn_period": integer(None, lo=1, hi=1000),
    "d": integer(None, lo=1, hi=50),
    "n_y": integer(None, lo=1, hi=20),
    "n_u": integer(None, lo=1, hi=20),
    "n_r": integer(None, lo=1, hi=20),
    "n_hidden": integer(None, lo=1, hi=200),
    "increments": flag(None),
    "rates": flag(None),
    "y_level": flag(None, nullable=True),
    "g_min": number(None, lo=0.0, lo_open=True),
    "g_max": number(None, lo=0.0, lo_open=True),
    "rho": number(None, lo=0.0, hi=1.0),
    "bias_tau": number(None, lo=0.0),
    "lam_du": number(None, lo=0.0),
    "u_nn_max": number(None, lo=0.0),
    "du_nn_max": number(None, lo=0.0, lo_open=True),
    "window": integer(None, lo=20, hi=100000),
    "online": flag(None),
    "online_iters": integer(None, lo=0, hi=100),
    "online_rprop": choice(None, ONLINE_RPROP),
    "online_g": flag(None),
    "online_min_rows": integer(None, lo=1, hi=100000),
    "online_delta0": number(None, lo=0.0, lo_open=True),
    "online_delta_max": number(None, lo=0.0, lo_open=True),
    "alpha": number(None, lo=-20.0, hi=20.0, nullable=True),
    "online_alpha": number(None, lo=-20.0, hi=20.0, nullable=True),
    "pred_err_max": number(None, lo=0.0, lo_open=True),
    "pred_err_tau": number(None, lo=0.0, lo_open=True),
    "sat_max": number(None, lo=0.0, lo_open=True, hi=1.0),
    "rate_max": number(None, lo=0.0, lo_open=True),
    "rate_sat_max": number(None, lo=0.0, lo_open=True, hi=1.0),
    "pretrain_iters": integer(None, lo=1, hi=10**7),
    "dither_amplitude": number(None, lo=0.0),
    "dither_hold": integer(None, lo=1, hi=10000),
    "seed": integer(None, lo=0, hi=2**63 - 1),
}
"""The range of every RnfConfig setting (defaults: the dataclass's)."""


@dataclass(frozen=True)
class RnfConfig:
    """Every RNF setting. Angles in rad, times in s; g bounds in the network's normalised units."""

    channel: str = "yaw"
    dt: float = 0.05                 # controller sample time
    kp: float = 10.0                 # eq. 6
    kd: float = 7.0
    r_decay: float = 1e-4            # R of e^{−Rt}
    derivative: str = "measurement"  # ė = −ẏ ("measurement") or the error's own derivative
    d_filter_tau: float = 0.1        # derivative low-pass time constant (0 = none)
    u_max: float = math.radians(25.0)  # total command clamp (the fin limit)
    mode: str = "rnf"                # "rnf", "pd" (u_NN = 0) or "excite" (u_NN = dither, for pre-training)
    nn_period: int = 2               # NN sample time = nn_period·dt
    d: int = 3                       # prediction horizon in NN steps
    n_y: int = 3                     # φ: y(k..k−n_y+1)
    n_u: int = 3                     # φ: u_NN(k−1..k−n_u+1)
    n_r: int = 2                     # φ: u_r(k..k−n_r+1)
    n_hidden: int = 10
    increments: bool = True          # target y(k+d) − y(k), differenced inputs
    y_level: bool | None = None      # y(k) itself in φ; None: False for yaw, True otherwise
    rates: bool = False              # the gyro's rate about the channel's axis (r, q) in φ, n_r lags
    g_min: float = 0.05
    g_max: float = 50.0              # guard: fall back if normalised g exceeds this
    rho: float = 0.8                 # reference model e(k+d) = ρ·e(k)
    bias_tau: float = 0.0            # low-pass time constant of the prediction-bias correction [s] (0 = off)
    lam_du: float = 0.1              # penalty on changes of u_NN (normalised units)
    u_nn_max: float = math.radians(8.0)
    du_nn_max: float = math.radians(1.0)  # per NN step
    window: int = 300                # online window, NN samples
    online: bool = True
    online_iters: int = 1            # RPROP iterations per controller step
    online_rprop: str = "rprop+"     # online variant: "rprop+" or "irprop+" (errors on the same window)
    online_g: bool = True            # adapt the g sub-network online too (else f only)
    online_min_rows: int = 50
    online_delta0: float = 0.001
    online_delta_max: float = 0.005
    alpha: float | None = 1.0        # pre-training weight decay 10^−α Σw² (eq. 21; None: off)
    online_alpha: float | None = 2.0  # the same online (the window is shorter, so α is larger)
    pred_err_max: float = 0.01       # guard on the running RMS d-step prediction error [y units]
    pred_err_tau: float = 3.0        # its averaging time (also of the saturation fraction)
    sat_max: float = 0.05            # guard: fall back if the command saturates more often than this
    rate_max: float = math.radians(30.0)  # the fin's rate limit (the factory fills it from the vehicle)
    rate_sat_max: float = 1.0        # guard: fall back if the measured fin moves at >= 0.9·rate_max
                                     # more often than this (1.0: off)
    pretrain_iters: int = 1500
    dither_amplitude: float = math.radians(2.5)
    dither_hold: int = 3             # NN steps per dither level
    seed: int = 0

    def __post_init__(self) -> None:
        for name, f in _FIELDS.items():
            f.check(getattr(self, name), f"rnf.{name}")
        if self.online_delta0 > self.online_delta_max:
            raise ValueError(f"rnf.online_delta0: must be <= online_delta_max ({self.online_delta_max}), "
                             f"got {self.online_delta0}")
        if self.rates and self.channel not in RATE_OF:
            raise ValueError(f"rnf.rates: the {self.channel} channel has no body rate to read "
                             f"({', '.join(RATE_OF)} do: r, q, q)")
        if self.g_max <= self.g_min:
            raise ValueError(f"rnf.g_max: must be > g_min ({self.g_min}), got {self.g_max}")

    @classmethod
    def from_dict(cls, d: dict | None, where: str = "rnf") -> RnfConfig:
        """Build from a mapping (e.g. a scenario's ``controller`` block); unknown keys are errors."""
        return cls(**RNF_SETTINGS.check(d, where))

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def nn_dt(self) -> float:
        return self.nn_period * self.dt

    def network_config(self) -> NarmaConfig:
        """The NARMA-L2 structure these settings imply (g > 0: v raises y by construction)."""
        level = self.y_level if self.y_level is not None else self.channel != "yaw"
        return NarmaConfig(n_y=self.n_y, n_u=self.n_u, n_exo=2 if self.rates else 1, n_x=self.n_r, n_hidden=self.n_hidden,
                           d=self.d, increments=self.increments, y_level=level, g_sign=1.0, g_min=self.g_min)


RNF_SETTINGS = Section({f.name: replace(_FIELDS[f.name], default=f.default) for f in fields(RnfConfig)},
                       "every RNF setting (docs/rnf.md)")
"""The RNF's settings as a config section, each with its RnfConfig default."""


class _Rows:
    """The online training window: the last ``n`` complete normalised rows, stored contiguously."""

    def __init__(self, n: int, p: int) -> None:
        self.n = n
        self.phi, self.u, self.t = np.empty((2 * n, p)), np.empty(2 * n), np.empty(2 * n)
        self.end = 0

    def append(self, phi_n: np.ndarray, u_n: float, t_n: float) -> None:
        if self.end == 2 * self.n:
            keep = self.n - 1
            for a in (self.phi, self.u, self.t):
                a[:keep] = a[self.end - keep:self.end]
            self.end = keep
        self.phi[self.end], self.u[self.end], self.t[self.end] = phi_n, u_n, t_n
        self.end += 1

    def __len__(self) -> int:
        return min(self.end, self.n)

    def view(self) -> Dataset:
        a = self.end - len(self)
        return Dataset(self.phi[a:self.end], self.u[a:self.end], self.t[a:self.end])


class RnfController:
    """PD + NARMA-L2 for one channel; implements :class:`auv_rnf_controller.base.Controller`."""

    def __init__(self, config: RnfConfig | None = None, plant_sign: float = 1.0,
                 network: NarmaL2 | str | Path | None = None) -> None:
        self.config = config or RnfConfig()
        if plant_sign not in (1.0, -1.0):
            raise ValueError(f"rnf: plant_sign must be +1 or -1, got {plant_sign!r}")
        self.channel, self.dt, self.sign = self.config.channel, self.config.dt, float(plant_sign)
        self.network: NarmaL2 | None = None
        if network is not None:
            self.set_network(NarmaL2.load(network) if isinstance(network, (str, Path)) else network)
        else:
            self.reset()

    # ----- network ----------------------------------------------------------------
    def set_network(self, net: NarmaL2) -> None:
        """Use a copy of ``net`` and reset; online learning never changes ``net`` itself."""
        want = self.config.network_config()
        if net.config != want:
            raise ValueError(f"rnf: network structure {net.config} does not match the settings {want}")
        self.network = net.copy()
        self._w0 = net.get_params()
        self.reset()

    def save_network(self, path: str | Path) -> None:
        if self.network is None:
            raise ValueError("rnf: no network to save")
        self.network.save(path)

    # ----- state ------------------------------------------------------------------
    def reset(self) -> None:
        c = self.config
        self.k = 0
        self.t0: float | None = None  # None: the next _pd is the first, and sets y_prev_meas, y_unwrapped, e_prev
        self.rate = 0.0
        self.v_nn = 0.0
        self.fallback = False
        self.fallback_count = 0
        self.pred_ms, self.pred_n, self.pred_err = 0.0, 0, math.nan
        self.bias = 0.0
        self.sat_frac = 0.0
        self.rate_frac = 0.0
        self.fin_prev: float | None = None
        self.g_last = self.g_norm_last = math.nan
        self.nn_saturated = False
        lags = max(c.n_y, c.n_u, c.n_r) + 1
        self.y_hist: deque[float] = deque(maxlen=lags)
        self.r_hist: deque[float] = deque(maxlen=lags)
        self.w_hist: deque[float] = deque(maxlen=lags)  # the gyro's rate (``rates``)
        self.n_hist: deque[float] = deque(maxlen=lags)
        self.pending: deque[tuple] = deque()
        self.dither_rng = np.random.default_rng(c.seed)
        self.dither = 0.0
        self.nn_steps = 0
        if self.network is not None:
            self.network.set_params(self._w0)
            self.rows = _Rows(c.window, self.network.config.n_features)
            self.opt = Rprop(self.network.n_params, c.online_rprop, delta0=c.online_delta0,
                             delta_max=c.online_delta_max)
            self.w_prev: np.ndarray | None = None
            self.online_mask = None if c.online_g else ~self.network.subnet_mask("g")

    # ----- PD part ----------------------------------------------------------------
    def _pd(self, obs: Observation, y: float, e: float) -> float:
        c = self.config
        first = self.t0 is None
        if first:
            self.t0, self.y_prev_meas, self.y_unwrapped, self.e_prev = obs.t, y, y, e
        dy = wrap_angle(y - self.y_prev_meas) if self.channel == "yaw" else y - self.y_prev_meas
        self.y_unwrapped = self.y_unwrapped + dy if self.channel == "yaw" else y
        self.y_prev_meas = y
        de = wrap_angle(e - self.e_prev) if self.channel == "yaw" else e - self.e_prev
        self.e_prev = e
        raw = (de if c.derivative == "error" else -dy) / self.dt
        if not first:
            self.rate += (self.dt / (c.d_filter_tau + self.dt)) * (raw - self.rate)
        return (c.kp * e + c.kd * self.rate) * math.exp(-c.r_decay * (obs.t - self.t0))

    # ----- NN part ----------------------------------------------------------------
    def _aim(self, obs: Observation, y: float, e: float) -> float:
        """Target of the model for y*(k+d) = y_r(k+d) − ρ e(k), using the reference preview."""
        c = self.config
        i = c.d * c.nn_period - 1
        prev = obs.ref_preview
        ref_ahead = prev[min(i, len(prev) - 1)] if prev else obs.ref
        ahead = channel_error(self.channel, ref_ahead, y)
        return reference_target(self.y_unwrapped, e, ahead, c.rho, c.increments)

    def _update_pred_error(self) -> None:
        """Close the oldest pending row once y(k+d) is known: prediction error and training row."""
        c, net = self.config, self.network
        if len(self.pending) < c.d:
            return
        phi_n, u_eff, y_then, y_hat = self.pending.popleft()
        target = self.y_unwrapped - (y_then if c.increments else 0.0)
        self.rows.append(phi_n, u_eff / net.u_scale, (target - net.t_mean) / net.t_scale)
        if y_hat is None:
            return
        self.pred_err = target - y_hat
        a = math.exp(-c.nn_dt / c.pred_err_tau)
        self.pred_ms = a * self.pred_ms + (1.0 - a) * self.pred_err**2
        self.pred_n += 1
        if c.bias_tau > 0.0 and math.isfinite(self.pred_err):
            self.bias += (c.nn_dt / (c.bias_tau + c.nn_dt)) * (self.pred_err - self.bias)

    def _guard(self, g_norm: float, ok: bool) -> bool:
        """True if the network may act; counts entries into fallback (with hysteresis on re-entry)."""
        c = self.config
        rms = math.sqrt(self.pred_ms)
        hyst = 0.7 if self.fallback else 1.0  # a guard once tripped needs a clear margin to let go
        bad = (not ok or not (c.g_min <= g_norm <= c.g_max) or (self.pred_n > 0 and rms > c.pred_err_max * hyst)
               or self.sat_frac > c.sat_max * hyst
               or (c.rate_sat_max < 1.0 and self.rate_frac > c.rate_sat_max * hyst))
        if bad and not self.fallback:
            self.fallback_count += 1
        self.fallback = bad
        return not bad

    def _nn_command(self, obs: Observation, y: float, e: float, phi: np.ndarray) -> tuple:
        """u_NN in positive coordinates for this NN step, and the prediction (f, g) it implies."""
        c = self.config
        if c.mode == "excite":
            f, g = self.network.fg(phi)
            return self.dither, (float(f[0]), float(g[0]))
        res = self.network.control(phi, self._aim(obs, y, e) - self.bias, self.v_nn, c.lam_du,
                                   -c.u_nn_max, c.u_nn_max, c.du_nn_max)
        self.g_last, self.g_norm_last = res.g, res.g_norm
        ok = math.isfinite(res.u) and math.isfinite(res.f) and math.isfinite(res.g)
        if c.mode == "rnf" and self._guard(res.g_norm, ok):
            self.nn_saturated = res.saturated
            return res.u, (res.f, res.g)
        self.nn_saturated = False
        back = min(max(0.0, self.v_nn - c.du_nn_max), self.v_nn + c.du_nn_max)
        return (back if c.mode == "rnf" else 0.0), ((res.f, res.g) if ok else None)

    def _nn_step(self, obs: Observation, y: float, e: float, v_r: float) -> tuple:
        """One NN sample: histories, the closed pending row, and (u_NN, φ_n, prediction)."""
        c, net = self.config, self.network
        self.y_hist.append(self.y_unwrapped)
        self.r_hist.append(v_r)
        if c.rates:
            self.w_hist.append(measured_rate(c.channel, obs))
        if c.mode == "excite" and self.nn_steps % c.dither_hold == 0:
            self.dither = float(self.dither_rng.uniform(-1.0, 1.0)) * c.dither_amplitude
        idle = self.dither  # 0.0 but in excite mode, the only one that draws it
        if net is None:
            return idle, None, None
        self._update_pred_error()
        if len(self.y_hist) < c.n_y or len(self.r_hist) < c.n_r or len(self.n_hist) < c.n_u - 1:
            return idle, None, None
        x_hist = np.column_stack((self.r_hist, self.w_hist)) if c.rates else np.array(self.r_hist)
        phi = net.phi_now(np.array(self.y_hist), np.array(self.n_hist), x_hist)
        v_nn, fg = self._nn_command(obs, y, e, phi)
        return v_nn, (phi - net.phi_mean) / net.phi_scale, fg

    def _after_clamp(self, v_nn_eff: float, phi_n: np.ndarray | None, fg: tuple | None) -> None:
        """Record the u_NN the plant actually got (after the total clamp) for φ and training."""
        self.n_hist.append(v_nn_eff)
        if self.network is None:
            return
        y_then = self.y_unwrapped
        y_hat = None if fg is None else fg[0] + fg[1] * v_nn_eff
        if phi_n is not None:
            self.pending.append((phi_n, v_nn_eff, y_then, y_hat))

    def _train(self) -> None:
        c = self.config
        if self.network is None or not c.online or len(self.rows) < c.online_min_rows:
            return
        data = self.rows.view()
        net = self.network
        w = net.w
        for _ in range(c.online_iters):
            E, grad = net.loss_grad(w, data, c.online_alpha)
            if self.online_mask is not None:
                grad *= self.online_mask
            if c.online_rprop == "irprop+":
                # E(t−1) of the previous weights on this window, so the revert test compares like with like.
                prev = math.inf if self.w_prev is None else net.loss_grad(self.w_prev, data, c.online_alpha)[0]
                self.opt.prev_error = prev / len(data)
            self.w_prev = w
            w = self.opt.step(w, grad, E / len(data))
        if np.all(np.isfinite(w)):
            net.w = w

    # ----- the step ---------------------------------------------------------------
    def step(self, obs: Observation) -> ControlOutput:
        c = self.config
        y = obs.meas.output(self.channel)
        e = channel_error(self.channel, obs.ref, y)
        v_r = self._pd(obs, y, e)
        nn_now = self.k % c.nn_period == 0
        if nn_now:
            v_nn, phi_n, fg = self._nn_step(obs, y, e, v_r)
            self.v_nn = v_nn
        v = v_r + self.v_nn
        v_sat = min(max(v, -c.u_max), c.u_max)
        a = math.exp(-self.dt / c.pred_err_tau)
        self.sat_frac = a * self.sat_frac + (1.0 - a) * float(v_sat != v)
        fin = obs.meas.stern if self.channel in ("pitch", "depth") else obs.meas.rudder
        if self.fin_prev is not None:
            limited = abs(fin - self.fin_prev) >= 0.9 * c.rate_max * self.dt
            self.rate_frac = a * self.rate_frac + (1.0 - a) * float(limited)
        self.fin_prev = fin
        if nn_now:
            self._after_clamp(v_sat - v_r, phi_n, fg)
            self.nn_steps += 1
        self._train()
        self.k += 1
        return ControlOutput(self.sign * v_sat, self._status(e, v_r, v_sat - v_r, v_sat != v))

    def _status(self, e: float, v_r: float, v_nn_eff: float, clamped: bool) -> dict[str, float]:
        return {
            "e": e,
            "u_r": self.sign * v_r,
            "u_nn": self.sign * v_nn_eff,
            "nn_pred_err": self.pred_err,
            "nn_pred_rms": math.sqrt(self.pred_ms) if self.pred_n else math.nan,
            "nn_bias": self.bias,
            "g": self.g_last,
            "g_norm": self.g_norm_last,
            "nn_active": float(self.network is not None and self.config.mode == "rnf" and not self.fallback),
            "fallback": float(self.fallback),
            "fallback_count": float(self.fallback_count),
            "saturated": float(clamped or self.nn_saturated),
            "rate_frac": self.rate_frac,
        }


def measured_rate(channel: str, obs: Observation) -> float:
    """The gyro's rate about ``channel``'s axis in ``obs``; a ValueError if the set holds none (NaN)."""
    w = body_rate(channel, obs.meas)
    if not math.isfinite(w):
        raise ValueError(f"rnf: rates: true reads the gyro's {RATE_OF[channel]} ({channel} axis, state/rates), "
                         f"and the measurement holds none (got {w}): fly it in a loop whose set has the "
                         "'rates' part (a plant with publish_rates, a driver with a gyro)")
    return float(w)


class Recorder:
    """Wraps a controller and keeps (y, u_r, u) of every step: the record :func:`pretrain` takes.

    Drive it like the controller itself (e.g. an ``excite``-mode :class:`RnfController`
    through the offline loop), then call ``pretrain(config, *rec.record(), plant_sign)``
    (with ``rates=rec.rates()`` for a network that reads the gyro).
    """

    def __init__(self, controller: RnfController) -> None:
        self.controller = controller
        self.channel, self.dt = controller.channel, controller.dt
        self.reset()

    def reset(self) -> None:
        self.controller.reset()
        self._rows: list[tuple[float, float, float]] = []
        self._rates: list[float] = []

    def step(self, obs: Observation) -> ControlOutput:
        out = self.controller.step(obs)
        self._rows.append((obs.meas.output(self.channel), out.status["u_r"], out.u))
        if self.controller.config.rates:
            self._rates.append(measured_rate(self.channel, obs))
        return out

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = np.array(self._rows, dtype=np.float64).reshape(-1, 3)
        return a[:, 0], a[:, 1], a[:, 2]

    def rates(self) -> np.ndarray | None:
        """The gyro's rate about the channel's axis at every step (None unless the controller reads it)."""
        return np.array(self._rates, dtype=np.float64) if self.controller.config.rates else None


def pretrain(config: RnfConfig, y: np.ndarray, u_r: np.ndarray, u: np.ndarray, plant_sign: float,
             n_iter: int | None = None, seed: int | None = None, rates: np.ndarray | None = None) -> NarmaL2:
    """Fit the network to a closed-loop excitation record (PD plus dither) before a run.

    ``y``, ``u_r`` and ``u`` are the controller-rate sequences of the measured output,
    the status ``u_r`` and the command u (all in command units, as an ``excite`` run
    reports them); they are sampled at the NN instants (every ``nn_period`` steps from
    the first), the output unwrapped for yaw, and mapped to positive coordinates. ``rates``: the
    gyro's rate about the channel's axis at the same steps (:meth:`Recorder.rates`), which a
    ``config.rates`` network reads and no other takes.
    """
    y, u_r, u = (np.asarray(a, dtype=np.float64) for a in (y, u_r, u))
    if config.rates != (rates is not None):
        raise ValueError("pretrain: rates are the gyro record of a network with rates: true, and only of one "
                         f"(rates: {config.rates}, rates record {'given' if rates is not None else 'none'})")
    if rates is not None and (np.shape(rates) != y.shape or not np.all(np.isfinite(rates))):
        raise ValueError(f"pretrain: the rates record must be finite and of y's shape {y.shape}, "
                         f"got {np.shape(rates)}")
    if not (y.shape == u_r.shape == u.shape and y.ndim == 1):
        raise ValueError(f"pretrain: y, u_r, u must be 1-D of equal length, "
                         f"got {y.shape}, {u_r.shape}, {u.shape}")
    if not np.all(np.isfinite(y) & np.isfinite(u_r) & np.isfinite(u)):
        raise ValueError("pretrain: the record has non-finite samples")
    s = slice(0, None, config.nn_period)
    ys = np.unwrap(y[s]) if config.channel == "yaw" else y[s]
    v_r, v_nn = plant_sign * u_r[s], plant_sign * (u[s] - u_r[s])
    seed = config.seed if seed is None else seed
    net = NarmaL2(config.network_config())  # fit re-initialises the weights from the seed
    x = v_r if rates is None else np.column_stack((v_r, np.asarray(rates, dtype=np.float64)[s]))
    data = net.build(ys, v_nn, x)
    net.fit(data, config.pretrain_iters if n_iter is None else n_iter, alpha=config.alpha, seed=seed)
    return net
