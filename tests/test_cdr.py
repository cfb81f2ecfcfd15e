"""auv_graph.cdr writes and reads the per-step messages as rclpy's own serialization does (no DDS).

Each writer's bytes deserialize (rclpy's ``deserialize_message``) to the message the node built
before, and rclpy's serialized bytes read back to the same values; the bytes themselves are
rclpy's but for the padding (Fast DDS leaves it uninitialised). A sample in another encoding
goes to the fallback.
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from auv_graph import cdr
from auv_graph.contract import FRAME_BODY, FRAME_NED
from auv_graph.ros_io import LEVELS, parse_status, point, stamp_ns, status_array, to_time, vector3

VALUES = [0.0, -0.0, 1.0, -1.5e-300, 1e300, math.pi, 5e-324, math.inf, -math.inf, math.nan]
STAMPS = [0, 1, 999_999_999, 1_000_000_000, 50_000_000 * 12_345, 2**31 * 1_000_000_000 - 1]
FRAMES = [FRAME_NED, FRAME_BODY, "", "a", "ab", "abc", "abcd", "abcde", "base_link", "gr\u00fc\u00dfe"]


def bits(values) -> list[bytes]:
    return [struct.pack("<d", v) for v in values]


def rclpy_stamped(msg) -> tuple[int, str, tuple[float, float, float]]:
    v = msg.vector if hasattr(msg, "vector") else msg.point
    return stamp_ns(msg), msg.header.frame_id, (v.x, v.y, v.z)


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("kind", ["vector", "point"])
def test_stamped_both_ways(frame, kind):
    rng = np.random.default_rng(len(frame))
    make, msg_type = (vector3, Vector3Stamped) if kind == "vector" else (point, PointStamped)
    for ns in STAMPS:
        for _ in range(5):
            x, y, z = (float(v) for v in rng.choice(VALUES + list(rng.normal(size=5)), 3))
            ours = cdr.stamped(ns, frame, x, y, z)
            theirs = serialize_message(make(ns, frame, x, y, z))
            assert len(ours) == len(theirs)
            back = deserialize_message(ours, msg_type)
            assert rclpy_stamped(back)[:2] == (ns, frame)
            assert bits(rclpy_stamped(back)[2]) == bits((x, y, z))
            read = cdr.read_stamped(theirs, None)
            assert (read.stamp_ns, read.frame_id) == (ns, frame)
            assert bits(read.values) == bits((x, y, z))


def test_stamped_takes_numpy_and_int_values_as_floats():
    ours = cdr.stamped(7, FRAME_NED, np.float64(0.25), 1, np.float32(0.5))
    assert ours == cdr.stamped(7, FRAME_NED, 0.25, 1.0, 0.5)


def test_a_sample_in_another_encoding_goes_to_the_fallback():
    big_endian = b"\x00\x00\x00\x00" + serialize_message(vector3(3, FRAME_NED, 1, 2, 3))[4:]
    assert cdr.read_stamped(big_endian, lambda data: "fallback") == "fallback"
    assert cdr.read_stamped(b"\x00\x01\x00\x00\x01", lambda data: "short") == "short"
    assert cdr.read_clock(b"\x00\x00\x00\x00" + bytes(8), lambda data: "fallback") == "fallback"
    assert cdr.read_status(b"\x00\x01\x00\x00" + bytes(3), lambda data: "short") == "short"
    bad = cdr.StatusWriter("/c", "x", LEVELS).write(1, {"mode": "running", "a": "\u00e9", "b": 1.0})
    bad = bad.replace("\u00e9".encode(), b"\xff\xfe")  # no UTF-8: rclpy's read fails, so ours goes to it
    assert cdr.read_status(bad, lambda data: "rclpy", frozenset({b"b"})) == "rclpy"


@pytest.mark.parametrize("ns", STAMPS)
def test_clock_both_ways(ns):
    ours = cdr.clock(ns)
    assert deserialize_message(ours, Clock).clock == to_time(ns)
    assert ours == serialize_message(Clock(clock=to_time(ns)))
    assert cdr.read_clock(serialize_message(Clock(clock=to_time(ns))), None) == ns


STATUSES = [
    {"mode": "running", "state": "ok", "u": 0.1, "ref": -2.5e-7, "nn_pred_err": math.nan, "guard": 0.0,
     "reason": "", "count": 3, "flag": True, "big": 1e300, "tiny": 5e-324, "inf": -math.inf},
    {"mode": "waiting", "state": "ok", "reason": "no reference yet: waiting for reference/yaw"},
    {"mode": "measurement-timeout", "state": "fault", "x": 1.0},
    {"mode": "running", "state": "degraded", "reason": "rejected a set: yaw moved 3.2 rad in 0.05 s \u00b0"},
    {"mode": "something else", "a": 1.0},
    {"state": "ok"},
    {"mode": "running"},
    {"mode": "running", "y": 1.0, "ab": 2.0, "abc": 3.0, "abcd": 4.0, "abcde": "t", "": "e"},
    {"mode": "running", **{f"yaw.{k}": 0.1 * i for i, k in enumerate("abcdefghijklmnopqrstu")}},
]


@pytest.mark.parametrize("status", STATUSES)
@pytest.mark.parametrize("name,hw", [("/auv/controller", "pid-tuned"), ("/c", "rnf"), ("", ""), ("/n/x", "a+b")])
def test_status_both_ways(status, name, hw):
    ns = 123_456_789_012
    built = status_array(ns, name, hw, status)
    ours = cdr.StatusWriter(name, hw, LEVELS).write(ns, status)
    theirs = serialize_message(built)
    assert len(ours) == len(theirs)
    back = deserialize_message(ours, DiagnosticArray)
    assert back.header == built.header
    st, want = back.status[0], built.status[0]
    assert (st.level, st.name, st.message, st.hardware_id) == (want.level, want.name, want.message, want.hardware_id)
    assert [(kv.key, kv.value) for kv in st.values] == [(kv.key, kv.value) for kv in want.values]
    assert repr(cdr.read_status(theirs, None)) == repr((ns, parse_status(built)))
    assert repr(cdr.read_status(ours, None)) == repr((ns, parse_status(built)))


def test_status_of_several_statuses_reads_the_first_as_parse_status():
    msg = status_array(5, "/a", "x", {"mode": "running", "u": 1.0})
    msg.status.append(status_array(5, "/b", "y", {"mode": "waiting", "u": 2.0, "v": "t"}).status[0])
    msg.header.frame_id = "frame"
    assert cdr.read_status(serialize_message(msg), None) == (5, parse_status(msg))
    assert cdr.read_status(serialize_message(DiagnosticArray()), None) == (0, parse_status(DiagnosticArray()))


@pytest.mark.parametrize("status", STATUSES)
def test_status_read_of_some_keys_is_parse_status_of_those(status):
    data = cdr.StatusWriter("/c", "rnf", LEVELS).write(9, status)
    full = parse_status(deserialize_message(data, DiagnosticArray))
    for keys in ([], ["u", "ref"], list(status), ["absent", "yaw.c"]):
        ns, some = cdr.read_status(data, None, frozenset(k.encode() for k in keys))
        assert ns == 9
        assert repr(some) == repr({k: v for k, v in full.items() if k in keys or k == "mode"})
