"""Messages a recorder did not get, counted from the publishers' sequence numbers.

Every DDS writer numbers its samples 1, 2, 3, ... (``publication_sequence_number`` in
rclpy's message info, kept as the MCAP message ``sequence``). On a topic with one writer a
jump from n to n + 1 + k means k samples never reached the recorder: dropped best-effort
samples, or reliable ones the writer's keep-last history overwrote before they were
repaired. Samples published before the recorder joined are not counted (the first number
seen is the start). A number that does not increase means a second writer (or a restarted
one); such a topic cannot be checked this way and is reported as unchecked, as is one
whose middleware reports no sequence numbers (0). Losses at the very end of a stream
leave no gap and cannot be seen here.

The recorder writes its counts into the bag's metadata (``custom_data``, key
:data:`LOST_KEY`: JSON ``{topic: lost}`` for every checked topic, and
:data:`UNCHECKED_KEY`: a JSON list), and :func:`recorded_losses` reads them back.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field

from . import metadata as meta_mod

LOST_KEY = "recorder_lost_messages"
UNCHECKED_KEY = "recorder_unchecked_topics"
_MAX_RANGES = 5


@dataclass
class SequenceGaps:
    """The sequence numbers of one topic's samples as they arrive."""

    received: int = 0
    lost: int = 0
    first: int = 0
    last: int = 0
    checked: bool = True
    ranges: list[tuple[int, int]] = field(default_factory=list)
    """The first few lost ranges, inclusive sequence numbers."""

    def note(self, sequence: int) -> None:
        """Account one received sample by its writer's sequence number."""
        self.received += 1
        if not self.checked:
            return
        if sequence <= 0 or sequence <= self.last:
            self.checked = False
            return
        if self.last and sequence > self.last + 1:
            self.lost += sequence - self.last - 1
            if len(self.ranges) < _MAX_RANGES:
                self.ranges.append((self.last + 1, sequence - 1))
        self.first = self.first or sequence
        self.last = sequence

    def describe(self) -> str:
        """``21 lost in 3 gaps (sequence numbers 120-130, ...)``, or why it is unchecked."""
        if not self.checked:
            return "not checked (several publishers, or no sequence numbers)"
        if not self.lost:
            return f"none lost of {self.received}"
        spans = ", ".join(f"{a}-{b}" if a != b else str(a) for a, b in self.ranges)
        more = ", ..." if len(self.ranges) == _MAX_RANGES else ""
        return f"{self.lost} lost, {self.received} received (sequence numbers {spans}{more})"


def custom_data(gaps: dict[str, SequenceGaps]) -> dict[str, str]:
    """The bag metadata entries that carry the recorder's counts."""
    lost = {topic: g.lost for topic, g in sorted(gaps.items()) if g.checked}
    unchecked = sorted(topic for topic, g in gaps.items() if not g.checked)
    return {LOST_KEY: json.dumps(lost), UNCHECKED_KEY: json.dumps(unchecked)}


def recorded_losses(meta: meta_mod.BagMetadata) -> dict[str, int] | None:
    """``{topic: lost}`` as the recorder counted it, or None for a bag without its counts
    (another recorder's, or one rebuilt by reindex after the recorder was killed)."""
    text = meta.custom_data.get(LOST_KEY)
    if text is None:
        return None
    try:
        doc = json.loads(text)
    except ValueError:
        return None
    return {str(k): int(v) for k, v in doc.items()} if isinstance(doc, dict) else None


def sequence_gaps(messages: Iterable[tuple[str, int]]) -> dict[str, SequenceGaps]:
    """Gaps per topic of ``(topic, sequence)`` pairs in arrival order."""
    out: dict[str, SequenceGaps] = {}
    for topic, sequence in messages:
        out.setdefault(topic, SequenceGaps()).note(sequence)
    return out


def bag_sequence_gaps(path: str | os.PathLike) -> dict[str, SequenceGaps]:
    """:func:`sequence_gaps` of a bag's messages (their MCAP ``sequence``), file by file in
    log-time order: what a bag shows of its losses, whoever recorded it."""
    from .reader import iter_messages

    return sequence_gaps((m.topic, m.sequence) for m in iter_messages(path))
