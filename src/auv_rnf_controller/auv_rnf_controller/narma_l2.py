"""NARMA-L2 neural model ŷ(k+d) = f[φ(k)] + g[φ(k)]·u(k) and its control law (paper eq. 9–14).

φ(k) is a tapped delay line: outputs y(k..k−m+1), past inputs u(k−1..k−n+1) and,
optionally, exogenous signals x(k..k−n_x+1) (the RNF feeds the PD part u_r here, so the
network models the PD-closed loop it sits in). f and g are two sub-networks on the same
φ, each one hidden logistic layer (eq. 11) and a linear output, trained jointly on the
one prediction error with full-batch RPROP and analytic gradients.

With ``increments=True`` the target is y(k+d) − y(k) and each delay line enters as its
newest value followed by its first differences (raw delayed outputs are nearly
collinear, which makes the first layer hard to train); ``y_level=False`` drops y(k)
itself, for outputs such as heading whose level does not change the dynamics.

Everything is normalised with stored means and scales: φ by mean and scale, the target
by mean and scale, u by scale only (so the g·u structure survives). In those units
g = sign·(g_min + softplus(net_g)): g has a fixed sign by construction and |g| ≥ g_min,
so the control law u = (y* − f)/g never divides by zero. u is scaled so that a linear
fit's input gain is 1 in these units; the physical gain is g_phys = g·t_scale/u_scale.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from auv_rnf_controller.rprop import Rprop, weight_decay


@dataclass(frozen=True)
class NarmaConfig:
    """Structure of a NARMA-L2 model (see the module docstring for φ and units)."""

    n_y: int = 3            # m: outputs y(k..k−m+1)
    n_u: int = 3            # n: past inputs u(k−1..k−n+1), i.e. n−1 of them
    n_exo: int = 0          # number of exogenous signals x
    n_x: int = 0            # lags of each exogenous signal, x(k..k−n_x+1)
    n_hidden: int = 10      # logistic neurons in each sub-network
    d: int = 1              # relative degree: predict y(k+d)
    increments: bool = False
    y_level: bool = True
    g_sign: float = 1.0     # +1 or −1
    g_min: float = 0.05     # |g| ≥ g_min in normalised units

    def __post_init__(self) -> None:
        for name, low in (("n_y", 1), ("n_u", 1), ("n_exo", 0), ("n_x", 0), ("n_hidden", 1), ("d", 1)):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < low:
                raise ValueError(f"NarmaConfig: {name} must be an integer >= {low}, got {v!r}")
        if (self.n_exo > 0) != (self.n_x > 0):
            raise ValueError(f"NarmaConfig: n_exo and n_x must both be 0 or both >= 1, "
                             f"got n_exo={self.n_exo}, n_x={self.n_x}")
        if self.g_sign not in (1.0, -1.0):
            raise ValueError(f"NarmaConfig: g_sign must be +1 or -1, got {self.g_sign!r}")
        if not (math.isfinite(self.g_min) and self.g_min > 0):
            raise ValueError(f"NarmaConfig: g_min must be > 0, got {self.g_min!r}")
        if self.n_features < 1:
            raise ValueError("NarmaConfig: no input features (n_y=1 with increments and y_level=False, "
                             "n_u=1, n_x=0); add lags")

    @property
    def n_features(self) -> int:
        ny = self.n_y - (1 if self.increments and not self.y_level else 0)
        return ny + (self.n_u - 1) + self.n_exo * self.n_x

    @property
    def start(self) -> int:
        """First sample index k at which φ(k) is complete."""
        return max(self.n_y - 1, self.n_u - 1, self.n_x - 1, 0)


@dataclass
class Dataset:
    """Regression rows: φ(k) (N, p), the input u(k) (N,), the target y(k+d) or its increment (N,)."""

    phi: np.ndarray
    u: np.ndarray
    target: np.ndarray

    def __len__(self) -> int:
        return int(self.u.shape[0])


@dataclass(frozen=True)
class ControlResult:
    """The control law's answer; f and g in physical units, ``saturated`` if a limit was hit."""

    u: float
    f: float
    g: float
    g_norm: float
    saturated: bool


def logistic(x: np.ndarray) -> np.ndarray:
    """1/(1 + e^−x) (eq. 11), written with tanh so it never overflows."""
    return 0.5 + 0.5 * np.tanh(0.5 * x)


def _logistic_inplace(a: np.ndarray) -> np.ndarray:
    """logistic(a), overwriting ``a`` (saves allocations in the training loop)."""
    a *= 0.5
    np.tanh(a, out=a)
    a *= 0.5
    a += 0.5
    return a


def _block(lags: np.ndarray, increments: bool, level: bool) -> np.ndarray:
    """Lags (…, L), newest first → newest value and first differences (or raw lags)."""
    if not increments:
        return lags
    diffs = lags[..., :-1] - lags[..., 1:]
    return np.concatenate((lags[..., :1], diffs), axis=-1) if level else diffs


def reference_target(y_k: float, e_k: float, ahead: float, rho: float, increments: bool) -> float:
    """The reference-model aim y*(k+d) = y_r(k+d) − ρ·e(k), in the model's target space.

    ``ahead`` = y_r(k+d) − y(k) and ``e_k`` = y_r(k) − y(k) (both already wrapped for
    angles), so the increment aim is ahead − ρ·e(k); ρ = 0 is deadbeat.
    """
    inc = ahead - rho * e_k
    return inc if increments else y_k + inc


class NarmaL2:
    """The two sub-networks, their normalisation, training and control law."""

    def __init__(self, config: NarmaConfig | None = None, seed: int = 0) -> None:
        self.config = config or NarmaConfig()
        c = self.config
        p, H = c.n_features, c.n_hidden
        sizes = (("W1", 2 * H * p, (2 * H, p)), ("b1", 2 * H, (2 * H,)), ("wf", H, (H,)), ("bf", 1, ()),
                 ("wg", H, (H,)), ("bg", 1, ()))
        self._layout, i = [], 0
        for name, n, shape in sizes:
            self._layout.append((name, i, i + n, shape))
            i += n
        self.n_params = i
        self.phi_mean, self.phi_scale = np.zeros(p), np.ones(p)
        self.t_mean, self.t_scale, self.u_scale = 0.0, 1.0, 1.0
        self.init_weights(seed)

    # ----- parameters -------------------------------------------------------------
    def init_weights(self, seed: int) -> None:
        """Seeded random first layers, zero f output, g output starting at |g| ≈ 1 (normalised)."""
        rng = np.random.default_rng(seed)
        c = self.config
        w = np.zeros(self.n_params)
        v = self._views(w)
        v["W1"][:] = rng.standard_normal(v["W1"].shape) / math.sqrt(c.n_features)
        v["b1"][:] = 0.1 * rng.standard_normal(v["b1"].shape)
        v["wf"][:] = 0.1 * rng.standard_normal(c.n_hidden) / math.sqrt(c.n_hidden)
        v["wg"][:] = 0.1 * rng.standard_normal(c.n_hidden) / math.sqrt(c.n_hidden)
        v["bg"][...] = math.log(math.expm1(max(1.0 - c.g_min, 1e-3)))
        self.w = w

    def copy(self) -> NarmaL2:
        """An independent model with the same structure, weights and normalisation."""
        net = NarmaL2(self.config)
        net.w = self.w.copy()
        net.phi_mean, net.phi_scale = self.phi_mean.copy(), self.phi_scale.copy()
        net.t_mean, net.t_scale, net.u_scale = self.t_mean, self.t_scale, self.u_scale
        return net

    def get_params(self) -> np.ndarray:
        """A copy of the flat weight vector."""
        return self.w.copy()

    def set_params(self, w: np.ndarray) -> None:
        w = np.asarray(w, dtype=np.float64)
        if w.shape != (self.n_params,):
            raise ValueError(f"NarmaL2.set_params: expected shape ({self.n_params},), got {w.shape}")
        self.w = w.copy()

    def subnet_mask(self, name: str) -> np.ndarray:
        """Boolean mask of the flat parameters of sub-network ``"f"`` or ``"g"``."""
        if name not in ("f", "g"):
            raise ValueError(f"NarmaL2.subnet_mask: name must be 'f' or 'g', got {name!r}")
        m = np.zeros(self.n_params, dtype=bool)
        v = self._views(m)
        H = self.config.n_hidden
        rows = slice(0, H) if name == "f" else slice(H, 2 * H)
        v["W1"][rows] = True
        v["b1"][rows] = True
        v["w" + name][:] = True
        v["b" + name][...] = True
        return m

    def _views(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """Named reshaped views into a flat vector (writes go through to ``w``)."""
        return {name: w[a:b].reshape(shape) for name, a, b, shape in self._layout}

    # ----- regressors ---------------------------------------------------------------
    def _features(self, Y: np.ndarray, U: np.ndarray, X: np.ndarray | None) -> np.ndarray:
        """Lag matrices (newest first): Y (N, m), U (N, n−1), X (N, n_exo, n_x) → raw φ (N, p)."""
        c = self.config
        parts = [_block(Y, c.increments, c.y_level)]
        if c.n_u > 1:
            parts.append(_block(U, c.increments, True))
        if c.n_exo > 0:
            parts.append(_block(X, c.increments, True).reshape(X.shape[0], -1))
        return np.concatenate(parts, axis=1)

    def _check_x(self, x: np.ndarray | None, n: int) -> np.ndarray | None:
        c = self.config
        if c.n_exo == 0:
            return None
        if x is None:
            raise ValueError(f"NarmaL2: this model needs {c.n_exo} exogenous signal(s) x")
        x = np.asarray(x, dtype=np.float64).reshape(n, -1)
        if x.shape[1] != c.n_exo:
            raise ValueError(f"NarmaL2: x must have {c.n_exo} column(s), got {x.shape[1]}")
        return x

    def build(self, y: np.ndarray, u: np.ndarray, x: np.ndarray | None = None) -> Dataset:
        """All complete regression rows of aligned sequences y(k), u(k), x(k), k = 0..T−1."""
        c = self.config
        y, u = np.asarray(y, dtype=np.float64), np.asarray(u, dtype=np.float64)
        T = y.shape[0]
        if u.shape != (T,):
            raise ValueError(f"NarmaL2.build: y and u must be 1-D of equal length, got {y.shape}, {u.shape}")
        x = self._check_x(x, T)
        ks = np.arange(c.start, T - c.d)
        if ks.size == 0:
            raise ValueError(f"NarmaL2.build: need more than {c.start + c.d} samples, got {T}")
        Y = y[ks[:, None] - np.arange(c.n_y)]
        U = u[ks[:, None] - 1 - np.arange(c.n_u - 1)]
        X = None if x is None else x[ks[:, None] - np.arange(c.n_x)].transpose(0, 2, 1)
        target = y[ks + c.d] - (y[ks] if c.increments else 0.0)
        return Dataset(self._features(Y, U, X), u[ks].copy(), target)

    def phi_now(self, y_hist: np.ndarray, u_hist: np.ndarray, x_hist: np.ndarray | None = None) -> np.ndarray:
        """Raw φ(k) from histories ending at y(k), u(k−1) and x(k) (newest last)."""
        c = self.config
        Y = np.asarray(y_hist, dtype=np.float64)[::-1][: c.n_y][None, :]
        U = np.asarray(u_hist, dtype=np.float64)[::-1][: c.n_u - 1][None, :]
        if Y.shape[1] < c.n_y or U.shape[1] < c.n_u - 1:
            raise ValueError(f"NarmaL2.phi_now: need {c.n_y} outputs and {c.n_u - 1} past inputs")
        X = None
        if c.n_exo > 0:
            xh = np.asarray(x_hist, dtype=np.float64).reshape(-1, c.n_exo)
            if xh.shape[0] < c.n_x:
                raise ValueError(f"NarmaL2.phi_now: need {c.n_x} exogenous samples")
            X = xh[::-1][: c.n_x].T[None, :, :]
        return self._features(Y, U, X)[0]

    # ----- normalisation ----------------------------------------------------------
    def fit_normalisation(self, data: Dataset) -> None:
        """Store means and scales of φ and the target, and the scale of u.

        u is scaled by the inverse of the input gain of a linear least-squares fit, so
        the normalised g starts near 1 and g_min is a fraction of that gain. If that fit
        gives the wrong sign or u explains almost nothing, the RMS of u is used instead.
        """
        def scale(a: np.ndarray) -> np.ndarray:
            s = np.std(a, axis=0)
            return np.where(s > 1e-12, s, 1.0)

        self.phi_mean, self.phi_scale = data.phi.mean(axis=0), scale(data.phi)
        self.t_mean, self.t_scale = float(data.target.mean()), float(scale(data.target))
        u_rms = float(np.sqrt(np.mean(data.u**2)))
        self.u_scale = u_rms if u_rms > 1e-12 else 1.0
        phi_n = (data.phi - self.phi_mean) / self.phi_scale
        A = np.column_stack((phi_n, np.ones(len(data)), data.u))
        coef = np.linalg.lstsq(A, (data.target - self.t_mean) / self.t_scale, rcond=None)[0]
        b = float(coef[-1]) * self.config.g_sign
        if b * u_rms > 1e-3:
            self.u_scale = 1.0 / b

    def normalise(self, data: Dataset) -> Dataset:
        return Dataset((data.phi - self.phi_mean) / self.phi_scale, data.u / self.u_scale,
                       (data.target - self.t_mean) / self.t_scale)

    # ----- forward and gradient ---------------------------------------------------
    def _forward(self, w: np.ndarray, phi_n: np.ndarray) -> tuple:
        v = self._views(w)
        c = self.config
        H = c.n_hidden
        a = phi_n @ v["W1"].T
        a += v["b1"]
        A = _logistic_inplace(a)
        f = A[:, :H] @ v["wf"] + v["bf"]
        z = A[:, H:] @ v["wg"] + v["bg"]
        g = c.g_sign * (c.g_min + np.logaddexp(0.0, z))
        return v, A, f, z, g

    def fg_norm(self, phi_n: np.ndarray, w: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """f and g in normalised units for normalised rows φ (N, p)."""
        _, _, f, _, g = self._forward(self.w if w is None else w, np.atleast_2d(phi_n))
        return f, g

    def fg(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f and g in physical units for raw rows φ (N, p) or one row (p,)."""
        phi_n = (np.atleast_2d(phi) - self.phi_mean) / self.phi_scale
        f, g = self.fg_norm(phi_n)
        return self.t_mean + self.t_scale * f, g * self.t_scale / self.u_scale

    def predict(self, data: Dataset) -> np.ndarray:
        """ŷ(k+d) (or its increment, with ``increments``) for every row, physical units."""
        f, g = self.fg(data.phi)
        return f + g * data.u

    def loss_grad(self, w: np.ndarray, data_n: Dataset,
                  alpha: float | None = None) -> tuple[float, np.ndarray]:
        """E = ½Σ(ŷ − t)² + 10^−α Σw² on normalised rows, and ∂E/∂w (analytic, vectorised)."""
        c = self.config
        H = c.n_hidden
        v, A, f, z, g = self._forward(w, data_n.phi)
        r = f + g * data_n.u - data_n.target
        dz = r * data_n.u * c.g_sign * logistic(z)
        # ∂E/∂a = A(1 − A)·[r·wf, dz·wg], built as one (N, 2H) product: the same numbers as
        # two half-width in-place products, in about half the time.
        out_w = np.empty((r.shape[0], 2 * H))
        out_w[:, :H], out_w[:, H:] = r[:, None], dz[:, None]
        out_w *= np.concatenate((v["wf"], v["wg"]))
        dA = 1.0 - A
        dA *= A
        dA *= out_w
        grad = np.empty_like(w)
        gv = self._views(grad)
        gv["W1"][:] = dA.T @ data_n.phi
        gv["b1"][:] = np.ones(r.shape[0]) @ dA
        gv["wf"][:] = r @ A[:, :H]
        gv["bf"][...] = r.sum()
        gv["wg"][:] = dz @ A[:, H:]
        gv["bg"][...] = dz.sum()
        E = 0.5 * float(r @ r)
        if alpha is None:
            return E, grad
        decay, dgrad = weight_decay(w, alpha)
        return E + decay, grad + dgrad

    # ----- training ---------------------------------------------------------------
    def train(self, data: Dataset, n_iter: int, optimiser: Rprop | None = None,
              alpha: float | None = None) -> list[float]:
        """Full-batch RPROP on ``data`` (raw units; normalisation as stored). Returns E per iteration."""
        data_n = self.normalise(data)
        opt = optimiser or Rprop(self.n_params, "irprop+")
        history = []
        w = self.w
        for _ in range(int(n_iter)):
            E, grad = self.loss_grad(w, data_n, alpha)
            history.append(E)
            w = opt.step(w, grad, E)
        self.w = w
        return history

    def fit(self, data: Dataset, n_iter: int = 500, alpha: float | None = None, seed: int = 0,
            **rprop_kwargs: float | str) -> list[float]:
        """Normalise on ``data``, re-initialise the weights (seeded) and train with a fresh RPROP."""
        self.fit_normalisation(data)
        self.init_weights(seed)
        return self.train(data, n_iter, Rprop(self.n_params, **rprop_kwargs), alpha)

    # ----- control ----------------------------------------------------------------
    def control(self, phi: np.ndarray, target: float, u_prev: float = 0.0, lam: float = 0.0,
                u_min: float = -math.inf, u_max: float = math.inf, du_max: float = math.inf) -> ControlResult:
        """u solving min (t − f − g·u)² + λ(u − u_prev)² in normalised units, then clipped.

        With λ = 0 this is the NARMA-L2 law u = (t − f)/g (eq. 12/14). The clip is to
        [u_min, u_max] and to u_prev ± du_max (rate limit per model step).
        """
        phi_n = (np.atleast_2d(phi) - self.phi_mean) / self.phi_scale
        f_n, g_n = (float(a[0]) for a in self.fg_norm(phi_n))
        t_n = (target - self.t_mean) / self.t_scale
        up_n = u_prev / self.u_scale
        u_n = (g_n * (t_n - f_n) + lam * up_n) / (g_n * g_n + lam)
        u_raw = u_n * self.u_scale
        lo, hi = max(u_min, u_prev - du_max), min(u_max, u_prev + du_max)
        if lo > hi:  # the bounds moved past u_prev (a live u_nn_max cut): back toward them at du_max
            lo = hi = u_prev - du_max if u_prev > u_max else u_prev + du_max
        u = min(max(u_raw, lo), hi) if math.isfinite(u_raw) else min(max(u_prev, lo), hi)
        f = self.t_mean + self.t_scale * f_n
        g = g_n * self.t_scale / self.u_scale
        return ControlResult(u, f, g, g_n, saturated=bool(u != u_raw))

    # ----- persistence ------------------------------------------------------------
    def save(self, path: str | Path) -> None:
        """Weights, normalisation and config in one .npz file."""
        np.savez(path, w=self.w, phi_mean=self.phi_mean, phi_scale=self.phi_scale,
                 scalars=np.array([self.t_mean, self.t_scale, self.u_scale]),
                 config=np.array(json.dumps(asdict(self.config))))

    @classmethod
    def load(cls, path: str | Path) -> NarmaL2:
        with np.load(path, allow_pickle=False) as z:
            cfg = json.loads(str(z["config"]))
            names = {f.name for f in fields(NarmaConfig)}
            bad = sorted(set(cfg) - names)
            if bad:
                raise ValueError(f"NarmaL2.load: {path}: unknown config key(s) {bad}")
            net = cls(NarmaConfig(**cfg))
            p = net.config.n_features
            if z["phi_mean"].shape != (p,) or z["phi_scale"].shape != (p,):
                raise ValueError(f"NarmaL2.load: {path}: normalisation does not have {p} features")
            net.set_params(z["w"])
            net.phi_mean, net.phi_scale = z["phi_mean"].copy(), z["phi_scale"].copy()
            net.t_mean, net.t_scale, net.u_scale = (float(s) for s in z["scalars"])
        return net
