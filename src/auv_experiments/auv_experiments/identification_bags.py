"""The series ``auv identify`` reads from a recorded run's bag (topics of docs/interfaces.md).

Rows are the control steps at which the bag holds ``state/attitude``, ``state/depth`` and the
``cmd/fins`` that answered them (same stamp); ``state/fins`` is used where every row has it,
and so are the references (``reference/yaw`` or ``reference/rudder`` for steering,
``reference/depth`` or ``reference/pitch`` for the dive plane), for the N4SID cross-check.
The steps must be consecutive on one grid: a gap would join two pieces of a run as one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from auv_bag.reader import iter_decoded
from auv_vehicles.identification.data import IdentificationError, Record, make_record

TOPICS = ("state/attitude", "state/depth", "state/fins", "cmd/fins")
REFERENCES = (("reference/yaw", "reference/rudder"), ("reference/depth", "reference/pitch"))
"""Per plane (steering, dive), the reference topics it may have, in order of preference."""
GRID_TOLERANCE = 0.01
"""Largest departure of a step from the median step, relative (1 %)."""


def _stamp(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _columns(bag: Path, ns: str) -> dict[str, dict[int, tuple[float, ...]]]:
    names = {f"{ns.rstrip('/')}/{t}": t for t in (*TOPICS, *(r for pair in REFERENCES for r in pair))}
    cols: dict[str, dict[int, tuple[float, ...]]] = {t: {} for t in names.values()}
    for raw, msg in iter_decoded(bag, list(names)):
        topic = names[raw.topic]
        if topic == "state/depth":
            cols[topic][_stamp(msg)] = (float(msg.point.z),)
        elif topic.startswith("reference/"):
            cols[topic][_stamp(msg)] = (float(msg.point.x),)
        else:
            cols[topic][_stamp(msg)] = (float(msg.vector.x), float(msg.vector.y), float(msg.vector.z))
    return cols


def record_from_bag(bag: str | Path, ns: str = "/auv") -> Record:
    """The :class:`Record` of one bag; IdentificationError (one line) if it holds none."""
    bag = Path(bag)
    cols = _columns(bag, ns)
    missing = [t for t in ("state/attitude", "state/depth", "cmd/fins") if not cols[t]]
    if missing:
        raise IdentificationError(f"{bag}: no messages on {', '.join(f'{ns}/{t}' for t in missing)} "
                                  "(a recording of the graph's topics, docs/interfaces.md, is needed)")
    stamps = sorted(set(cols["state/attitude"]) & set(cols["state/depth"]) & set(cols["cmd/fins"]))
    if len(stamps) < 3:
        raise IdentificationError(f"{bag}: {len(stamps)} control steps with attitude, depth and a command")
    t = np.array(stamps, dtype=np.int64)
    steps = np.diff(t)
    dt_ns = float(np.median(steps))
    bad = int(np.sum(np.abs(steps - dt_ns) > GRID_TOLERANCE * dt_ns))
    if bad:
        raise IdentificationError(f"{bag}: {bad} gaps in the control steps (period {dt_ns * 1e-9:g} s); "
                                  "identify the pieces between them as separate bags")
    att = np.array([cols["state/attitude"][s] for s in stamps])
    cmd = np.array([cols["cmd/fins"][s][:2] for s in stamps])
    fins = (np.array([cols["state/fins"][s][:2] for s in stamps])
            if all(s in cols["state/fins"] for s in stamps) else None)
    depth = np.array([cols["state/depth"][s][0] for s in stamps])
    return make_record(bag.name, dt_ns * 1e-9, cmd, att[:, 2], att[:, 1], depth, fins, _references(cols, stamps))


def _references(cols: dict[str, dict[int, tuple[float, ...]]], stamps: list[int]) -> np.ndarray | None:
    """(n, 2) steering and dive references, if the bag has one of each for every row."""
    out = []
    for pair in REFERENCES:
        topic = next((t for t in pair if all(s in cols[t] for s in stamps)), None)
        if topic is None:
            return None
        out.append([cols[topic][s][0] for s in stamps])
    return np.array(out).T
