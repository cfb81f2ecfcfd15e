"""Playback timing: when each recorded message and each /clock tick goes out.

Wall time runs ``rate`` times slower than bag time from the first played instant (the
bag start plus the start offset); /clock ticks carry bag time at ``clock_hz`` per wall
second, interleaved with the messages in time order.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import NamedTuple

from .reader import BagMessage


class Event(NamedTuple):
    """``kind`` is ``"message"`` or ``"clock"``; ``wall`` is seconds after playback start."""

    kind: str
    wall: float
    bag_time: int
    message: BagMessage | None = None


def parse_remaps(rules: Iterable[str]) -> dict[str, str]:
    """``["/a:=/b", ...]`` as ``{"/a": "/b"}``."""
    remaps = {}
    for rule in rules:
        source, sep, target = rule.partition(":=")
        if not sep or not source or not target:
            raise ValueError(f"remap rule {rule!r} is not FROM:=TO")
        remaps[source] = target
    return remaps


def playback_events(messages: Iterable[BagMessage], *, start: int, rate: float = 1.0,
                    clock_hz: float | None = None) -> Iterator[Event]:
    """Events in wall order for messages at or after bag time ``start`` (ns)."""
    if rate <= 0:
        raise ValueError("rate must be > 0")
    period = int(round(rate * 1e9 / clock_hz)) if clock_hz else 0
    next_tick = start
    for message in messages:
        if message.log_time < start:
            continue
        while period and next_tick <= message.log_time:
            yield Event("clock", (next_tick - start) / 1e9 / rate, next_tick)
            next_tick += period
        yield Event("message", (message.log_time - start) / 1e9 / rate, message.log_time, message)
