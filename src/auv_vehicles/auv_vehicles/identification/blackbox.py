"""The cross-check: a black-box state-space model by N4SID (nfoursid) on the same data.

Input the plane's fin (its mean over each control period), outputs the plane's measured
outputs, order 3 (the plant's states). Compared with the grey-box model by their poles
(continuous, ln(z)/dt) and by the gain of fin → first output at a few frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_vehicles.identification.fit import PlaneData, PlaneFit
from auv_vehicles.identification.structure import plant_matrices

FREQUENCIES = (0.01, 0.03, 0.1, 0.3)
"""Frequencies [Hz] of the gain comparison."""
BLOCK_ROWS = 20
"""Block rows of the N4SID Hankel matrices (1 s at 20 Hz)."""


@dataclass(frozen=True)
class CrossCheck:
    """Poles [1/s] and gains fin → first output [output unit/rad] of both models."""

    grey_poles: np.ndarray
    n4sid_poles: np.ndarray
    frequencies: tuple[float, ...]
    grey_gain: np.ndarray
    n4sid_gain: np.ndarray


def n4sid(data: list[PlaneData], order: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B, C, D of nfoursid's N4SID on the records joined (each record's mean removed)."""
    import pandas as pd
    from nfoursid.nfoursid import NFourSID

    u = np.concatenate([d.fins.mean(axis=1) for d in data])
    y = np.concatenate([d.y - d.y.mean(axis=0) for d in data])
    cols = {"u": u - u.mean()} | {f"y{i}": y[:, i] for i in range(y.shape[1])}
    ident = NFourSID(pd.DataFrame(cols), output_columns=[f"y{i}" for i in range(y.shape[1])],
                     input_columns=["u"], num_block_rows=BLOCK_ROWS)
    ident.subspace_identification()
    ss, _ = ident.system_identification(rank=order)
    return ss.a, ss.b, ss.c, ss.d


def cross_check(fit: PlaneFit, data: list[PlaneData]) -> CrossCheck:
    """The grey-box fit against N4SID on ``data``."""
    dt = data[0].dt
    A, B, C = plant_matrices(fit.plane, fit.params)
    a, b, c, d = n4sid(data)
    s = 2j * np.pi * np.array(FREQUENCIES)
    grey = np.array([abs(C[0] @ np.linalg.solve(si * np.eye(A.shape[0]) - A, B)) for si in s])
    z = np.exp(s * dt)
    black = np.array([abs((c[0] @ np.linalg.solve(zi * np.eye(a.shape[0]) - a, b[:, 0])) + d[0, 0]) for zi in z])
    poles = np.log(np.linalg.eigvals(a).astype(complex)) / dt
    return CrossCheck(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(poles), FREQUENCIES, grey, black)
