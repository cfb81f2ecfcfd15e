"""The cross-check: a black-box state-space model by N4SID (nfoursid) on the same data.

Closed-loop data biases N4SID run from the fin to the output (the fin is correlated with
the past disturbance through the controller): its poles land near the closed loop's. Where
the channel's reference is recorded the check is therefore **indirect**: N4SID of the closed
loop from the reference (which no disturbance drives) to the fin and the output, order 6, and
the plant's response is the ratio G(jω) = T_yr(jω) / T_ur(jω). Without a reference it is
**direct** (fin → output, order 3; said to be biased in closed loop). Either is compared with
the grey-box model by the gain and phase of fin → first output at :data:`FREQUENCIES`, inside
the band a random reference excites, and the N4SID model's poles are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_vehicles.identification.fit import PlaneData, PlaneFit
from auv_vehicles.identification.structure import plant_matrices

FREQUENCIES = (0.01, 0.02, 0.05, 0.1)
"""Frequencies [Hz] of the response comparison."""
BLOCK_ROWS = 40
"""Block rows of the N4SID Hankel matrices (2 s at 20 Hz)."""
ORDER_INDIRECT, ORDER_DIRECT = 6, 3


@dataclass(frozen=True)
class CrossCheck:
    """Both models' fin → first output response at ``frequencies`` [Hz], and the N4SID model's poles [1/s]."""

    method: str
    grey_poles: np.ndarray
    n4sid_poles: np.ndarray
    frequencies: tuple[float, ...]
    grey: np.ndarray    # complex responses
    n4sid: np.ndarray

    @property
    def gain_ratio(self) -> np.ndarray:
        """|N4SID| / |grey-box| per frequency."""
        return np.abs(self.n4sid) / np.abs(self.grey)

    @property
    def phase_difference(self) -> np.ndarray:
        """arg(N4SID / grey-box) [deg] per frequency."""
        return np.degrees(np.angle(self.n4sid / self.grey))


def _thin_svd_n4sid():
    """nfoursid's ``NFourSID`` with the SVD of its observability estimate in the thin form.

    nfoursid (1.0.2) takes that SVD with numpy's default ``full_matrices=True``: for a (block rows ×
    outputs) × N matrix of N samples it builds the N × N right factor, and keeps only its first
    ``x_dim`` rows. At N = 9,600 that is a 740 MB matrix and most of an identification's time. The
    thin SVD has the same singular values and the same leading vectors (to rounding), so the same
    model; everything else is nfoursid's own."""
    from nfoursid.nfoursid import NFourSID
    from nfoursid.utils import Decomposition, Utils

    class ThinSvdN4sid(NFourSID):
        def _get_observability_matrix_decomposition(self) -> Decomposition:
            hankels = [Utils.block_hankel_matrix(a, self.num_block_rows) for a in (self.u_array, self.y_array)]
            observability = self.R32 @ np.linalg.pinv(self.R22) @ np.concatenate(hankels)
            u, s, vh = np.linalg.svd(observability, full_matrices=False)
            k = self.x_dim
            return Decomposition(u[:, :k], np.diag(s[:k]), vh[:k])

    return ThinSvdN4sid


def n4sid(inputs: np.ndarray, outputs: np.ndarray, order: int) -> tuple[np.ndarray, ...]:
    """A, B, C, D of nfoursid's N4SID (columns' means removed; :func:`_thin_svd_n4sid`)."""
    import pandas as pd

    u, y = inputs - inputs.mean(axis=0), outputs - outputs.mean(axis=0)
    cols = {f"u{i}": u[:, i] for i in range(u.shape[1])} | {f"y{i}": y[:, i] for i in range(y.shape[1])}
    ident = _thin_svd_n4sid()(pd.DataFrame(cols), output_columns=[f"y{i}" for i in range(y.shape[1])],
                     input_columns=[f"u{i}" for i in range(u.shape[1])], num_block_rows=BLOCK_ROWS)
    ident.subspace_identification()
    ss, _ = ident.system_identification(rank=order)
    return ss.a, ss.b, ss.c, ss.d


def _response(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(len(z), ny, nu) frequency response of a discrete model."""
    eye = np.eye(a.shape[0])
    return np.array([c @ np.linalg.solve(zi * eye - a, b) + d for zi in z])


def cross_check(fit: PlaneFit, data: list[PlaneData]) -> CrossCheck:
    """The grey-box fit against N4SID on ``data`` (indirect where every record has its reference)."""
    dt = data[0].dt
    A, B, C = plant_matrices(fit.plane, fit.params)
    s = 2j * np.pi * np.array(FREQUENCIES)
    grey = np.array([C[0] @ np.linalg.solve(si * np.eye(A.shape[0]) - A, B) for si in s])
    fin = np.concatenate([d.fins.mean(axis=1) for d in data])[:, None]
    y = np.concatenate([d.y[:, :1] for d in data])
    z = np.exp(s * dt)
    if all(d.ref is not None for d in data):
        ref = np.concatenate([d.ref for d in data])[:, None]
        a, b, c, dd = n4sid(ref, np.hstack([fin, y]), ORDER_INDIRECT)
        t = _response(a, b, c, dd, z)[:, :, 0]
        black, method = t[:, 1] / t[:, 0], "indirect (reference → fin, output), closed-loop poles"
    else:
        a, b, c, dd = n4sid(fin, y, ORDER_DIRECT)
        black, method = _response(a, b, c, dd, z)[:, 0, 0], "direct (fin → output; biased in closed loop)"
    poles = np.log(np.linalg.eigvals(a).astype(complex)) / dt
    return CrossCheck(method, np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(poles), FREQUENCIES,
                      grey, black)
