"""Resilient back-propagation (RPROP) on a flat float64 parameter vector.

Two variants, both full-batch (the gradient is the sum over all training patterns,
paper eq. 20):

* ``"rprop+"``: Riedmiller & Braun (1993) with weight backtracking (paper eq. 15–19).
  When a partial derivative changes sign, the previous weight step is reverted, the
  update value shrinks by η⁻, and the stored derivative is set to 0, so the next step
  does not adapt the update value again (no "double punishment").
* ``"irprop+"``: Igel & Hüsken (2000). As Rprop+, but on a sign change the previous step
  is reverted only if the error grew, E(t) > E(t−1).

Each weight's update value Δ stays in [Δ_min, Δ_max]; a weight never moves by more than
Δ_max in one step, which makes Δ_max the step cap used for online learning.

The paper's composite error (eq. 21) adds a weight decay 10^−α Σw²;
:func:`weight_decay` gives that term and its gradient.
"""

from __future__ import annotations

import math

import numpy as np

from auv_graph.schema import choice, integer, number

VARIANTS = ("rprop+", "irprop+")


class Rprop:
    """RPROP optimiser state for ``n_params`` weights; call :meth:`step` once per batch gradient."""

    def __init__(self, n_params: int, variant: str = "irprop+", eta_plus: float = 1.2,
                 eta_minus: float = 0.5, delta0: float = 0.1, delta_min: float = 1e-6,
                 delta_max: float = 50.0) -> None:
        integer(lo=1).check(n_params, "Rprop.n_params")
        choice(None, VARIANTS).check(variant, "Rprop.variant")
        number(lo=1.0, lo_open=True).check(eta_plus, "Rprop.eta_plus")
        number(lo=0.0, lo_open=True, hi=1.0, hi_open=True).check(eta_minus, "Rprop.eta_minus")
        number(lo=0.0, lo_open=True).check(delta_min, "Rprop.delta_min")
        number(lo=delta_min).check(delta_max, "Rprop.delta_max")
        number(lo=delta_min, hi=delta_max).check(delta0, "Rprop.delta0")
        self.n_params = int(n_params)
        self.variant = variant
        self.eta_plus, self.eta_minus = float(eta_plus), float(eta_minus)
        self.delta0, self.delta_min, self.delta_max = float(delta0), float(delta_min), float(delta_max)
        self.reset()

    def reset(self) -> None:
        """Forget all history: Δ back to Δ₀, stored gradient, last step and last error cleared."""
        self.delta = np.full(self.n_params, self.delta0)
        self.prev_grad = np.zeros(self.n_params)
        self.prev_step = np.zeros(self.n_params)
        self.prev_error = math.inf

    def step(self, w: np.ndarray, grad: np.ndarray, error: float | None = None) -> np.ndarray:
        """Return the new weights given ``grad`` = ∂E/∂w at ``w`` and ``error`` = E(w).

        ``error`` is required for iRprop+ (it decides whether a step is reverted) and is
        ignored by Rprop+. ``w`` is not modified.
        """
        w = np.asarray(w, dtype=np.float64)
        grad = np.asarray(grad, dtype=np.float64)
        if w.shape != (self.n_params,) or grad.shape != (self.n_params,):
            raise ValueError(f"Rprop.step: w and grad must have shape ({self.n_params},), "
                             f"got {w.shape} and {grad.shape}")
        if self.variant == "irprop+" and error is None:
            raise ValueError("Rprop.step: the irprop+ variant needs the error E(t)")
        prod = self.prev_grad * grad
        grow, shrink = prod > 0.0, prod < 0.0
        self.delta = np.where(grow, np.minimum(self.delta * self.eta_plus, self.delta_max), self.delta)
        self.delta = np.where(shrink, np.maximum(self.delta * self.eta_minus, self.delta_min), self.delta)
        step = -np.sign(grad) * self.delta
        revert = shrink
        if self.variant == "irprop+":
            error = float(error)
            revert = shrink & (error > self.prev_error)
            self.prev_error = error
        step = np.where(shrink, np.where(revert, -self.prev_step, 0.0), step)
        self.prev_grad = np.where(shrink, 0.0, grad)
        self.prev_step = step
        return w + step


def weight_decay(w: np.ndarray, alpha: float | None) -> tuple[float, np.ndarray]:
    """The paper's decay term 10^−α Σw² (eq. 21) and its gradient 2·10^−α·w.

    ``alpha=None`` switches the decay off (zero term, zero gradient).
    """
    w = np.asarray(w, dtype=np.float64)
    if alpha is None:
        return 0.0, np.zeros_like(w)
    c = 10.0 ** (-float(alpha))
    return c * float(w @ w), 2.0 * c * w


def decayed_sse(residual: np.ndarray, w: np.ndarray, alpha: float | None) -> float:
    """E = ½Σr² + 10^−α Σw² with r = d − y the output residuals (eq. 21)."""
    r = np.asarray(residual, dtype=np.float64).ravel()
    return 0.5 * float(r @ r) + weight_decay(w, alpha)[0]
