"""The per-step messages as the bytes DDS carries (CDR), written and read without rclpy's messages.

A lockstep step's time is mostly Python work around each sample (docs/performance.md, "The
node graph"): rclpy turns a message object into a C struct field by field before it is
serialized, and a taken sample into a new message object (each of whose ``__init__`` checks
every field and imports its nested types) before a callback sees it. The graph's per-step
topics carry a few numbers each, so the nodes publish them as the serialized bytes
``Publisher.publish`` also takes, and read them from a raw subscription, here with
:mod:`struct`.

The bytes are the ones rclpy's ``serialize_message`` gives for the same message (plain CDR,
little endian, ROS 2's encapsulation header ``00 01 00 00``) but for the padding between
fields, which is zero here and whatever was in memory there (readers skip it);
tests/test_cdr.py checks both ways against rclpy's own functions. A sample in any other
encoding (big endian, XCDR2: another vendor's writer), or one these readers cannot parse, is
read by rclpy's ``deserialize_message``, so every sample reads as rclpy would read it.

What is read comes back as plain values: a stamped vector or point as :class:`Stamped`, a
/clock sample as its nanoseconds, a DiagnosticArray as :func:`auv_graph.ros_io.parse_status`'s
dict with its stamp. No rclpy here (the message types are imported only by the fallbacks' callers).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Mapping
from functools import lru_cache
from typing import Any, NamedTuple

CDR_LE = b"\x00\x01\x00\x00"
"""The encapsulation header of plain little-endian CDR, the one rmw_fastrtps writes."""
_U32 = struct.Struct("<I")
_TIME = struct.Struct("<4siI")
_NS = 1_000_000_000

OK, WARN, ERROR = 0, 1, 2
"""diagnostic_msgs/DiagnosticStatus levels."""


class Stamped(NamedTuple):
    """A geometry_msgs Vector3Stamped or PointStamped: header stamp [ns], frame id, (x, y, z)."""

    stamp_ns: int
    frame_id: str
    values: tuple[float, float, float]


def _pad(n: int, align: int) -> int:
    """Padding bytes before a field of ``align`` at byte ``n`` of the message (after the header)."""
    return -(n - len(CDR_LE)) % align


@lru_cache(maxsize=64)
def _stamped_struct(frame_id: str) -> tuple[struct.Struct, bytes]:
    """The layout of a Vector3Stamped / PointStamped with this frame id, and its bytes."""
    frame = frame_id.encode()
    n = len(CDR_LE) + 4 + 4 + 4 + len(frame) + 1
    return struct.Struct(f"<4siII{len(frame) + 1}s{_pad(n, 8)}x3d"), frame


def stamped(ns: int, frame_id: str, x: float, y: float, z: float = 0.0) -> bytes:
    """A Vector3Stamped or PointStamped (the same layout): stamp ``ns``, ``frame_id``, (x, y, z)."""
    layout, frame = _stamped_struct(frame_id)
    sec, nanosec = divmod(int(ns), _NS)
    return layout.pack(CDR_LE, sec, nanosec, len(frame) + 1, frame, float(x), float(y), float(z))


def clock(ns: int) -> bytes:
    """A rosgraph_msgs/Clock at ``ns``."""
    sec, nanosec = divmod(int(ns), _NS)
    return _TIME.pack(CDR_LE, sec, nanosec)


def read_stamped(data: bytes, fallback: Callable[[bytes], Stamped]) -> Stamped:
    """A Vector3Stamped or PointStamped sample; ``fallback`` reads any other encoding."""
    try:
        if data[:4] != CDR_LE:
            raise ValueError("not little-endian plain CDR")
        _, sec, nanosec = _TIME.unpack_from(data)
        (size,) = _U32.unpack_from(data, 12)
        end = 16 + size
        if size == 0 or data[end - 1] != 0:
            raise ValueError("not a CDR string")
        frame = data[16:end - 1].decode()
        x, y, z = struct.unpack_from("<3d", data, end + _pad(end, 8))
    except (ValueError, struct.error, IndexError):
        return fallback(data)
    return Stamped(sec * _NS + nanosec, frame, (x, y, z))


def read_clock(data: bytes, fallback: Callable[[bytes], int]) -> int:
    """A rosgraph_msgs/Clock sample's time [ns]."""
    if data[:4] != CDR_LE or len(data) < _TIME.size:
        return fallback(data)
    _, sec, nanosec = _TIME.unpack_from(data)
    return sec * _NS + nanosec


def status_level(status: Mapping[str, Any], levels: Mapping[str, int]) -> int:
    """controller/status's level: WARN while degraded, else the mode's (WARN for one not in ``levels``)."""
    return WARN if status.get("state") == "degraded" else levels.get(str(status.get("mode", "")), WARN)


def status_text(v: Any) -> str:
    """A status value as controller/status carries it: text as it is, a number as its exact repr."""
    return v if isinstance(v, str) else repr(float(v))


def _string(text: str) -> bytes:
    """A CDR string without its padding: length (with the NUL), UTF-8 bytes, NUL."""
    data = text.encode()
    return _U32.pack(len(data) + 1) + data + b"\0"


_ZEROS = (b"", b"\0", b"\0\0", b"\0\0\0")
_HEAD = struct.Struct("<4siI5s3xIB3x")
"""A status array's start: stamp, frame_id "" (length 1, NUL), the status count, the level (and
the padding before the status's name, so the name starts aligned at byte 28)."""


def _octet(v: int | bytes) -> int:
    """A byte field's value (rosidl's constants are one-byte ``bytes``) as an int."""
    return v[0] if isinstance(v, bytes) else int(v)


class StatusWriter:
    """controller/status (one DiagnosticStatus in a DiagnosticArray, ``header.frame_id`` empty) as bytes.

    ``write(ns, status)``: what :func:`auv_graph.ros_io.status_array` builds, serialized:
    level from the mode and state (``levels``), message = mode, every other key with its value
    as text (:func:`status_text`).
    """

    def __init__(self, name: str, hardware_id: str, levels: Mapping[str, int | bytes]) -> None:
        self.levels = {mode: _octet(level) for mode, level in levels.items()}
        self.name, self.hardware_id = _string(name), _string(hardware_id)
        self.keys: dict[str, bytes] = {}

    def write(self, ns: int, status: Mapping[str, Any]) -> bytes:
        sec, nanosec = divmod(int(ns), _NS)
        level = status_level(status, self.levels)
        parts = [_HEAD.pack(CDR_LE, sec, nanosec, b"\x01\0\0\0", 1, level), self.name]
        n = _HEAD.size + len(self.name)
        for body in (_string(str(status.get("mode", ""))), self.hardware_id):
            pad = -n % 4
            parts += (_ZEROS[pad], body)
            n += pad + len(body)
        pad = -n % 4
        count = len(status) - ("mode" in status)
        parts += (_ZEROS[pad], _U32.pack(count))
        # Each value is a key and a text, from an aligned byte on: the key's bytes and their padding
        # are made once (_key_chunk); a text's padding goes before the next key, none after the last.
        pack, zeros, keys = _U32.pack, _ZEROS, self.keys
        after = b""
        for k, v in status.items():
            if k == "mode":
                continue
            key = keys.get(k)
            if key is None:
                key = keys[k] = _key_chunk(k)
            value = (v if isinstance(v, str) else repr(v if type(v) is float else float(v))).encode()
            parts += (after, key, pack(len(value) + 1), value, b"\0")
            after = zeros[-(len(value) + 1) & 3]
        return b"".join(parts)


def _key_chunk(key: str) -> bytes:
    body = _string(key)
    return body + _ZEROS[-len(body) & 3]


def read_status(data: bytes, fallback: Callable[[bytes], tuple[int, dict[str, float | str]]],
                keep: frozenset[bytes] | None = None) -> tuple[int, dict[str, float | str]]:
    """A DiagnosticArray sample's stamp [ns] and its values as :func:`auv_graph.ros_io.parse_status`
    reads them: the first status's message as ``mode``, each value a float where it is one, else text.
    ``keep``: the keys (UTF-8) to read; the others are skipped (the fallback reads them all)."""
    try:
        return _read_status(data, keep)
    except (ValueError, struct.error, IndexError):
        return fallback(data)


def _read_status(data: bytes, keep: frozenset[bytes] | None) -> tuple[int, dict[str, float | str]]:
    if data[:4] != CDR_LE:
        raise ValueError("not little-endian plain CDR")
    _, sec, nanosec = _TIME.unpack_from(data)
    _, n = _read_string(data, 12)  # header.frame_id
    n += -n % 4
    (count,) = _U32.unpack_from(data, n)
    n += 4
    out: dict[str, float | str] = {}
    for i in range(count):
        n += 1  # level
        _, n = _read_string(data, n)  # name
        message, n = _read_string(data, n)
        _, n = _read_string(data, n)  # hardware_id
        n += -n % 4
        (values,) = _U32.unpack_from(data, n)
        n += 4
        if i == 0:
            out["mode"] = message
            n = _read_values(data, n, values, out, keep)
        else:
            n = _read_values(data, n, values, {}, frozenset())
    if n > len(data):
        raise ValueError("truncated")
    return sec * _NS + nanosec, out


def _read_values(data: bytes, n: int, count: int, out: dict[str, float | str], keep: frozenset[bytes] | None) -> int:
    """``count`` KeyValues from byte ``n`` into ``out`` (numbers as floats; only the keys in ``keep``,
    unless None); the byte after them."""
    unpack = _U32.unpack_from
    for _ in range(count):
        n += -n % 4
        (size,) = unpack(data, n)
        end = n + 4 + size
        if size == 0 or data[end - 1] != 0:
            raise ValueError("not a CDR string")
        key = data[n + 4:end - 1]
        n = end + -end % 4
        (size,) = unpack(data, n)
        end = n + 4 + size
        if size == 0 or data[end - 1] != 0:
            raise ValueError("not a CDR string")
        text = data[n + 4:end - 1].decode()  # each string, kept or not, must be UTF-8 (as rclpy reads it)
        if keep is not None and key not in keep:
            key.decode()
            n = end
            continue
        key = key.decode()
        try:
            out[key] = float(text)
        except ValueError:
            out[key] = text
        n = end
    return n


def _read_string(data: bytes, n: int) -> tuple[str, int]:
    """The CDR string at byte ``n`` (after its padding) and the byte after it."""
    n += -n % 4
    (size,) = _U32.unpack_from(data, n)
    end = n + 4 + size
    if size == 0 or data[end - 1] != 0:
        raise ValueError("not a CDR string")
    return data[n + 4:end - 1].decode(), end
