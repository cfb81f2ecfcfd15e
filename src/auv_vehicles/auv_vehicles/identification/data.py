"""The series an identification reads: commanded and measured fins, yaw, pitch, depth per control step."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

MIN_DURATION = 60.0
"""Shortest record [s] that is identified: a few periods of the slowest dive-plane mode."""


class IdentificationError(ValueError):
    """Data that cannot be identified; the message is one line for the user."""


@dataclass(frozen=True)
class Record:
    """One run at the control period ``dt`` [s]; row k is the measurement at t_k and the
    command that answered it, held by the vehicle over [t_k, t_k+1).

    Angles in rad (yaw unwrapped), depth in m (NED, down positive). ``fins`` is the
    measured (rudder, stern) angle, None when the vehicle reports none; ``ref`` the
    (steering, dive) channels' references where recorded (for the N4SID cross-check).
    """

    name: str
    dt: float
    cmd: np.ndarray  # (n, 2) rudder, stern command [rad]
    yaw: np.ndarray
    pitch: np.ndarray
    depth: np.ndarray
    fins: np.ndarray | None = None  # (n, 2) [rad]
    ref: np.ndarray | None = None   # (n, 2) [rad or m]

    @property
    def n(self) -> int:
        return int(self.yaw.size)

    @property
    def duration(self) -> float:
        return self.n * self.dt

    def part(self, start: int, stop: int, name: str) -> Record:
        """Rows ``start:stop`` as a record of their own."""
        fins = None if self.fins is None else self.fins[start:stop]
        ref = None if self.ref is None else self.ref[start:stop]
        return replace(self, name=name, cmd=self.cmd[start:stop], yaw=self.yaw[start:stop],
                       pitch=self.pitch[start:stop], depth=self.depth[start:stop], fins=fins, ref=ref)


def make_record(name: str, dt: float, cmd: np.ndarray, yaw: np.ndarray, pitch: np.ndarray,
                depth: np.ndarray, fins: np.ndarray | None = None, ref: np.ndarray | None = None) -> Record:
    """A checked :class:`Record`: equal lengths, finite values, at least :data:`MIN_DURATION`."""
    cols = {"cmd/fins": np.asarray(cmd, float), "yaw": np.asarray(yaw, float), "pitch": np.asarray(pitch, float),
            "depth": np.asarray(depth, float)}
    if fins is not None:
        cols["state/fins"] = np.asarray(fins, float)
    if ref is not None:
        cols["reference"] = np.asarray(ref, float)
    n = cols["yaw"].size
    for key, col in cols.items():
        if col.shape[0] != n:
            raise IdentificationError(f"{name}: {key} has {col.shape[0]} samples, yaw has {n}")
        bad = int(np.sum(~np.isfinite(col)))
        if bad:
            raise IdentificationError(f"{name}: {bad} non-finite values in {key} (NaN or inf); "
                                      "cut the run before them")
    if n * dt < MIN_DURATION:
        raise IdentificationError(f"{name}: {n * dt:.1f} s of data, at least {MIN_DURATION:g} s are needed "
                                  "per run")
    return Record(name, float(dt), cols["cmd/fins"], np.unwrap(cols["yaw"]), cols["pitch"], cols["depth"],
                  cols.get("state/fins"), cols.get("reference"))


def split_held_out(records: list[Record], fraction: float = 0.25) -> tuple[list[Record], Record]:
    """Records to fit on and the one held out: the last record, or with one record its last ``fraction``."""
    if len(records) > 1:
        return records[:-1], records[-1]
    rec = records[0]
    cut = int(round(rec.n * (1.0 - fraction)))
    return [rec.part(0, cut, f"{rec.name}[:{cut}]")], rec.part(cut, rec.n, f"{rec.name}[{cut}:]")
