"""Take a subscription's samples with the GID of the publisher that sent each one.

rclpy 7.1 (Jazzy) hands a callback only four fields of the middleware's message info
(timestamps and sequence numbers, measured here): not ``publisher_gid``, which rcl's
``rmw_message_info_t`` carries. A plant must know who sent a fin command
(:mod:`auv_graph.command_owner`), so this module takes the sample itself through rcl's C
API, ``rcl_take_serialized_message`` (via ctypes, on the subscription rclpy created), and
deserializes it with rclpy's own ``deserialize_message``.

The structures below are Jazzy's (rmw 7.x, ``RMW_GID_STORAGE_SIZE`` 16):
``rcutils_uint8_array_t`` and ``rmw_message_info_t``; tests/test_publisher_gid.py checks
over DDS that each sample's GID is its publisher's endpoint GID as the graph lists it.

:class:`~auv_graph.step_executor.StepExecutor` takes a subscription that has a
``gid_take`` attribute through it and calls its callback with ``(msg, gid)``.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from functools import cache
from typing import Any

from rclpy.serialization import deserialize_message

RCL_RET_OK, RCL_RET_SUBSCRIPTION_TAKE_FAILED = 0, 401
GID_SIZE = 16
BUFFER_BYTES = 1024


class _Allocator(ctypes.Structure):
    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p), ("state", ctypes.c_void_p)]


class _Bytes(ctypes.Structure):
    _fields_ = [("buffer", ctypes.POINTER(ctypes.c_uint8)), ("buffer_length", ctypes.c_size_t),
                ("buffer_capacity", ctypes.c_size_t), ("allocator", _Allocator)]


class _Gid(ctypes.Structure):
    _fields_ = [("implementation_identifier", ctypes.c_char_p), ("data", ctypes.c_uint8 * GID_SIZE)]


class _MessageInfo(ctypes.Structure):
    _fields_ = [("source_timestamp", ctypes.c_int64), ("received_timestamp", ctypes.c_int64),
                ("publication_sequence_number", ctypes.c_uint64), ("reception_sequence_number", ctypes.c_uint64),
                ("publisher_gid", _Gid), ("from_intra_process", ctypes.c_bool)]


class GidTakeError(RuntimeError):
    """rcl could not be loaded or refused a take."""


@cache
def _libraries() -> tuple[Any, Any]:
    try:
        rcl, rcutils = ctypes.CDLL("librcl.so"), ctypes.CDLL("librcutils.so")
    except OSError as exc:
        raise GidTakeError(f"cannot load rcl for publisher GIDs: {exc}") from None
    rcutils.rcutils_get_default_allocator.restype = _Allocator
    rcutils.rcutils_uint8_array_init.argtypes = [ctypes.POINTER(_Bytes), ctypes.c_size_t, ctypes.POINTER(_Allocator)]
    rcl.rcl_take_serialized_message.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Bytes),
                                                ctypes.POINTER(_MessageInfo), ctypes.c_void_p]
    return rcl, rcutils


class GidTake:
    """``take()``: the next sample of ``subscription`` and its publisher's GID, or None. The sample
    is ``read`` from its bytes (default: rclpy's ``deserialize_message``, a message object)."""

    def __init__(self, subscription: Any, read: Callable[[bytes], Any] | None = None) -> None:
        self.rcl, rcutils = _libraries()
        self.sub, self.msg_type = subscription, subscription.msg_type
        self.read = read if read is not None else self._deserialize
        self.buffer = _Bytes()
        self.allocator = rcutils.rcutils_get_default_allocator()
        if rcutils.rcutils_uint8_array_init(ctypes.byref(self.buffer), BUFFER_BYTES, ctypes.byref(self.allocator)):
            raise GidTakeError("cannot allocate the take buffer")
        self.info = _MessageInfo()

    def take(self) -> tuple[Any, bytes] | None:
        with self.sub.handle:
            rc = self.rcl.rcl_take_serialized_message(self.sub.handle.pointer, ctypes.byref(self.buffer),
                                                      ctypes.byref(self.info), None)
        if rc == RCL_RET_SUBSCRIPTION_TAKE_FAILED:
            return None
        if rc != RCL_RET_OK:
            raise GidTakeError(f"rcl_take_serialized_message on {self.sub.topic_name} returned {rc}")
        data = ctypes.string_at(self.buffer.buffer, self.buffer.buffer_length)
        return self.read(data), bytes(self.info.publisher_gid.data)

    def _deserialize(self, data: bytes) -> Any:
        return deserialize_message(data, self.msg_type)


def endpoint_gid(info: Any) -> bytes:
    """A TopicEndpointInfo's GID as the bytes :meth:`GidTake.take` returns."""
    return bytes(info.endpoint_gid[:GID_SIZE])
