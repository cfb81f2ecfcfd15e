"""Read rosbag2-layout MCAP bags: a bag directory or a single ``.mcap`` file.

Messages come out as raw CDR bytes with their topic, type and log time; decoding is
optional (:func:`iter_decoded`, with ``mcap_ros2``) so that a player can republish the
bytes untouched. A directory without metadata.yaml, or a lone file, is described from
the files themselves (their summaries, or a scan when a file has none). Chunks are
CRC-checked as they are read; a bag that cannot be read (a file missing, truncated, not
MCAP, a corrupt chunk) raises :class:`BagError`, whose text is one line for the user.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

import zstandard
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from . import metadata as meta_mod
from . import reindex

_READ_ERRORS = (McapError, ValueError, EOFError, struct.error, zstandard.ZstdError, RuntimeError)
_SQLITE_MAGIC = b"SQLite format 3\x00"


class BagError(ValueError):
    """A bag, or one of its files, that cannot be read; the message says which and why."""


class BagMessage(NamedTuple):
    """One recorded message; ``data`` is the serialised (CDR) message as received."""

    topic: str
    type: str
    log_time: int
    data: bytes
    publish_time: int
    sequence: int


def bag_files(path: str | os.PathLike) -> list[Path]:
    """A bag's storage files in order: metadata.yaml's list, else ``*_N.mcap`` by N."""
    path = Path(path)
    if path.is_file():
        return [path]
    if (path / meta_mod.FILENAME).is_file():
        meta = meta_mod.read(path)
        return [path / name for name in meta.relative_file_paths]
    return reindex.bag_files(path)


def file_scan(path: str | os.PathLike) -> reindex.ScanResult:
    """Schemas, channels and counts of one file, from its summary when it has one."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary() if reindex.has_footer(path) else None
    if summary is None or summary.statistics is None:
        return reindex.scan(path)
    stats = summary.statistics
    return reindex.ScanResult(
        size=os.path.getsize(path), schemas=dict(summary.schemas),
        channels=dict(summary.channels), chunk_indexes=list(summary.chunk_indexes),
        channel_counts=dict(stats.channel_message_counts), message_count=stats.message_count,
        start_time=stats.message_start_time, end_time=stats.message_end_time, complete=True)


def bag_metadata(path: str | os.PathLike) -> meta_mod.BagMetadata:
    """metadata.yaml of a bag directory, or the same built from the files."""
    path = Path(path)
    if path.is_dir() and (path / meta_mod.FILENAME).is_file():
        return meta_mod.read(path)
    files = bag_files(path)
    if not files:
        raise FileNotFoundError(f"no bag at {path}: no metadata.yaml and no .mcap files")
    return reindex.metadata_from_scans([(f, file_scan(f)) for f in files])


def readable_metadata(path: str | os.PathLike) -> meta_mod.BagMetadata:
    """:func:`bag_metadata` of a bag whose every file can be opened: MCAP storage, there,
    MCAP, with a footer. BagError (one line: what and why) otherwise."""
    meta = bag_metadata(path)
    if meta.storage_identifier not in ("mcap", ""):
        raise BagError(f"{path}: storage '{meta.storage_identifier}' is not supported, only MCAP bags are "
                       "(`ros2 bag convert` makes one)")
    for file in bag_files(path):
        check_file(file)
    return meta


def check_file(file: Path) -> None:
    """BagError unless ``file`` is there and is a closed MCAP file."""
    if not file.is_file():
        raise BagError(f"{file}: missing (metadata.yaml lists it)")
    with open(file, "rb") as f:
        head = f.read(len(_SQLITE_MAGIC))
    if head.startswith(_SQLITE_MAGIC):
        raise BagError(f"{file}: a sqlite3 bag file; only MCAP bags are supported (`ros2 bag convert` makes one)")
    if not head.startswith(reindex.MAGIC):
        raise BagError(f"{file}: not an MCAP file")
    if not reindex.has_footer(file):
        raise BagError(f"{file}: truncated (no MCAP footer: its recorder did not finish it); "
                       f"`auv bag reindex {file.parent}` repairs it")


def iter_messages(path: str | os.PathLike, topics: Iterable[str] | None = None,
                  *, start_time: int | None = None,
                  log_time_order: bool = True) -> Iterator[BagMessage]:
    """Every message of a bag (on ``topics``, at or after ``start_time`` ns), file after
    file, each file in log-time order."""
    wanted = list(topics) if topics is not None else None
    for file in bag_files(path):
        with _reading(file) as f:
            reader = make_reader(f, validate_crcs=True)
            for schema, channel, message in reader.iter_messages(
                    topics=wanted, start_time=start_time, log_time_order=log_time_order):
                yield BagMessage(channel.topic, schema.name if schema else "", message.log_time,
                                 message.data, message.publish_time, message.sequence)


def iter_decoded(path: str | os.PathLike,
                 topics: Iterable[str] | None = None) -> Iterator[tuple[BagMessage, Any]]:
    """Messages with their decoded form (``mcap_ros2`` dynamic types, from the schemas)."""
    wanted = list(topics) if topics is not None else None
    for file in bag_files(path):
        with _reading(file) as f:
            reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
            for schema, channel, message, decoded in reader.iter_decoded_messages(topics=wanted):
                raw = BagMessage(channel.topic, schema.name if schema else "", message.log_time,
                                 message.data, message.publish_time, message.sequence)
                yield raw, decoded


@contextmanager
def _reading(file: Path) -> Iterator[BinaryIO]:
    """An open bag file; what goes wrong reading it becomes a BagError naming it."""
    try:
        with open(file, "rb") as f:
            yield f
    except OSError as err:
        raise BagError(f"{file}: {err.strerror or err}") from err
    except _READ_ERRORS as err:
        raise BagError(f"{file}: unreadable ({err}); `auv bag reindex {file.parent}` says what is lost") from err
