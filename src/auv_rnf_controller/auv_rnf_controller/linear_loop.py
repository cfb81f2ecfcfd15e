"""The linear loop the controllers fly, on a vehicle's model: plants, the discrete PID, margins.

The plant is the channel's model (:mod:`auv_vehicles.models`) behind the first-order fin
servo, discretised exactly (zero-order hold) at the control step, because the command
computed from y(k) is held over [k, k+1). The controller is the discrete PID of
:mod:`auv_rnf_controller.pid`, or the PD of :mod:`auv_rnf_controller.rnf`: P and I on the
error, D on the measurement through a first-order filter, I(k) the sum of h·Ki·e before
step k. Depth is either one loop on the stern planes (Table 3's PID) or the cascade: an
outer PID on the inner pitch loop closed by its own controller.

Two users: the loop-shaping designs (:mod:`auv_experiments.loop_shaping`) and the
controller node's live settings (:mod:`auv_rnf_controller.live_settings`), which refuse a
change that leaves this loop unstable or with too little margin.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from auv_rnf_controller.design_model import OUTPUT, plane_model, plane_states
from auv_vehicles.models import channel_sign, discretize, dive_plane_model
from auv_vehicles.params import VehicleParams

THETA = np.logspace(-5.0, 0.0, 600) * math.pi
"""Frequency grid (rad/sample) for the peak sensitivity."""


@dataclass(frozen=True)
class Plant:
    """Fin command to output (and to fin angle) in z, positive-gain sign folded in: ``num/den``."""

    num: np.ndarray
    fin_num: np.ndarray
    den: np.ndarray


def ss2tf(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.signal.ss2tf(A, B, C, 0)`` for one input, by the same numpy operations (the
    characteristic polynomials of A and of A − B C_k), so the same numbers: importing
    ``scipy.signal`` costs about a second, at every controller node's start (tests/test_linear_loop_tf.py)."""
    den = np.poly(A)
    num = np.empty((C.shape[0], A.shape[0] + 1))
    for k in range(C.shape[0]):
        num[k] = np.poly(A - np.dot(B, np.atleast_2d(C[k, :]))) + (0.0 - 1.0) * den
    return num, den


def _tf(A: np.ndarray, B: np.ndarray, rows: list[int], h: float, time_constant: float) -> tuple:
    """Discrete transfer functions from the fin command to ``rows`` of [x; fin] (servo in front)."""
    n = A.shape[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n], Aa[:n, n] = A, B
    Aa[n, n] = -1.0 / time_constant
    Ba = np.zeros(n + 1)
    Ba[n] = 1.0 / time_constant
    Ad, Bd = discretize(Aa, Ba, h)
    C = np.zeros((len(rows) + 1, n + 1))
    for i, r in enumerate(rows):
        C[i, r] = 1.0
    C[-1, n] = 1.0
    num, den = ss2tf(Ad, Bd.reshape(-1, 1), C)
    # Leading numerator terms of ~1e-17 are zeros (the relative degree).
    tiny = 1e-12 * np.max(np.abs(num), axis=1, keepdims=True)
    num = np.where(np.abs(num) < tiny, 0.0, num)
    return [np.trim_zeros(r, "f") if np.any(r) else np.zeros(1) for r in num], den


def plant(p: VehicleParams, channel: str, h: float) -> Plant:
    """The loop's plant for ``channel`` at control step ``h`` (depth: one loop on the stern planes)."""
    tc = p.fins.time_constant
    if channel == "rudder":
        a = math.exp(-h / tc)
        return Plant(np.array([1.0 - a]), np.array([1.0 - a]), np.array([1.0, -a]))
    # The design model's plane states (pitch: without the depth, which does not act back on pitch).
    model = plane_model(p, channel)
    idx = plane_states(model, channel)
    out = [model.states[i] for i in idx].index(OUTPUT[channel])
    (num, fin), den = _tf(model.A[np.ix_(idx, idx)], model.B[idx], [out], h, tc)
    return Plant(channel_sign(p, channel) * num, fin, den)


def depth_plant(p: VehicleParams, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pitch num, depth num, den) from the stern-plane command, positive-gain for pitch."""
    model = dive_plane_model(p)
    rows = [model.states.index("theta"), model.states.index("z")]
    (theta, z, _), den = _tf(model.A, model.B, rows, h, p.fins.time_constant)
    return channel_sign(p, "pitch") * theta, channel_sign(p, "pitch") * z, den


def polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.polymul(a, b)``, the same floats: where neither has a leading zero to trim it is the
    convolution itself, without the two ``poly1d`` objects numpy builds (a loop design asks for
    hundreds of thousands of these products)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim == b.ndim == 1 and a.size and b.size and a[0] != 0.0 and b[0] != 0.0:
        return np.convolve(a, b)
    return np.polymul(a, b)


def controller_tf(kp: float, ki: float, kd: float, h: float, filter_tau: float) -> tuple:
    """(feedback numerator, reference-path numerator, common denominator) of the discrete PID.

    Feedback: Kp + h·Ki/(z − 1) + (Kd·a/h)(z − 1)/(z − b), a = h/(τ + h), b = 1 − a; the
    reference path has no derivative (it acts on the measurement)."""
    a = h / (filter_tau + h)
    b = 1.0 - a
    zb = np.array([1.0, -b])
    z1 = np.array([1.0, -1.0])
    d = kd * a / h
    if ki > 0:
        den = polymul(z1, zb)
        ref = kp * den + h * ki * np.array([0.0, 1.0, -b])  # (z − b) in degree-2 coefficients
        fb = np.polyadd(ref, d * polymul(z1, z1))
        return fb, ref, den
    return np.polyadd(kp * zb, d * z1), kp * zb, zb


def freq(poly: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """A polynomial in z at z = e^{jθ}."""
    return np.polyval(poly, np.exp(1j * theta))


def closed_loop_poles(num: np.ndarray, den: np.ndarray, c_num: np.ndarray, c_den: np.ndarray) -> np.ndarray:
    """Roots of den·c_den + num·c_num: the poles of the loop closed by the controller."""
    return np.roots(np.polyadd(polymul(den, c_den), polymul(num, c_num)))


def pid_terms(gains: Mapping[str, float]) -> tuple[float, float, float, float]:
    """(Kp, Ki, Kd, derivative filter τ) of a PID's gains (PidGains keys) or an RNF's PD settings
    (``d_filter_tau``); a PID's τ is Td/N."""
    kp, ki, kd = float(gains["kp"]), float(gains.get("ki", 0.0)), float(gains.get("kd", 0.0))
    if "d_filter_tau" in gains:
        return kp, ki, kd, float(gains["d_filter_tau"])
    tau = kd / kp / float(gains.get("derivative_filter", 10.0)) if kp > 0 and kd > 0 else 0.0
    return kp, ki, kd, tau


@dataclass(frozen=True)
class OuterPlant:
    """The depth cascade's outer loop: pitch reference to depth (``num/den``, positive-gain)
    and to the fin angle (``fin_num/fin_den``), around the pitch loop closed by its controller."""

    num: np.ndarray
    den: np.ndarray
    fin_num: np.ndarray
    fin_den: np.ndarray


def outer_plant(p: VehicleParams, h: float, inner: Mapping[str, float],
                depth: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> OuterPlant:
    """:class:`OuterPlant` around the pitch loop closed by the ``inner`` gains (:func:`pid_terms`);
    ``depth``: :func:`depth_plant`'s result for ``p`` and ``h``, if already computed."""
    n_th, n_z, den = depth or depth_plant(p, h)
    kp, ki, kd, tau = pid_terms(inner)
    fb, ref, c_den = controller_tf(kp, ki, kd, h, tau)
    closed_den = np.polyadd(polymul(den, c_den), polymul(n_th, fb))
    a = math.exp(-h / p.fins.time_constant)
    fin_num = polymul(ref, polymul(den, [1.0 - a]))  # fin per pitch ref: C_r·S·servo
    fin_den = polymul(closed_den, [1.0, -a])
    num = -polymul(n_z, ref)  # deeper needs the nose down: the outer plant sign is −1
    return OuterPlant(num, closed_den, fin_num, fin_den)


def sensitivity_peak(num: np.ndarray, den: np.ndarray, gains: Mapping[str, float], h: float) -> float:
    """M_s = max |1/(1 + L)| of the plant ``num/den`` closed by ``gains``; inf if the loop is unstable."""
    kp, ki, kd, tau = pid_terms(gains)
    c = controller_tf(kp, ki, kd, h, tau)
    if np.abs(closed_loop_poles(num, den, c[0], c[2])).max() >= 1.0:
        return math.inf
    loop = freq(num, THETA) / freq(den, THETA) * freq(c[0], THETA) / freq(c[2], THETA)
    return float(np.max(1.0 / np.abs(1.0 + loop)))


class LoopModel:
    """A channel's plants at one control step, discretised once (the matrix exponential and
    ``scipy.signal`` are the costly part): a margin check then costs only the controller's
    frequency response. The controller node builds one per channel at start, so a live change
    never loads or computes them in the control thread."""

    def __init__(self, p: VehicleParams, channel: str, h: float, cascade: bool = False) -> None:
        self.p, self.channel, self.h = p, channel, h
        self.loop = plant(p, "pitch" if cascade else channel, h)
        self.depth = depth_plant(p, h) if cascade else None

    def peak(self, gains: Mapping[str, float]) -> float:
        """M_s of a PID (PidGains keys) or an RNF's PD on the channel's loop (the cascade: its inner
        pitch loop); inf if that loop is unstable."""
        return sensitivity_peak(self.loop.num, self.loop.den, gains, self.h)

    def outer_peak(self, inner: Mapping[str, float], outer: Mapping[str, float]) -> float:
        """M_s of the depth cascade's outer loop (inf if the inner or the outer loop is unstable)."""
        if not math.isfinite(self.peak(inner)):
            return math.inf
        op = outer_plant(self.p, self.h, inner, self.depth)
        return sensitivity_peak(op.num, op.den, outer, self.h)


def peak_sensitivity(p: VehicleParams, channel: str, h: float, gains: Mapping[str, float]) -> float:
    """M_s of a PID (PidGains keys) or an RNF's PD on a channel's loop; inf if that loop is unstable."""
    return LoopModel(p, channel, h).peak(gains)
