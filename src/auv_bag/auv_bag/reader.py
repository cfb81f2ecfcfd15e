"""Read rosbag2-layout MCAP bags: a bag directory or a single ``.mcap`` file.

Messages come out as raw CDR bytes with their topic, type and log time; decoding is
optional (:func:`iter_decoded`, with ``mcap_ros2``) so that a player can republish the
bytes untouched. A directory without metadata.yaml, or a lone file, is described from
the files themselves (their summaries, or a scan when a file has none).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, NamedTuple

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from . import metadata as meta_mod
from . import reindex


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


def iter_messages(path: str | os.PathLike, topics: Iterable[str] | None = None,
                  *, start_time: int | None = None,
                  log_time_order: bool = True) -> Iterator[BagMessage]:
    """Every message of a bag (on ``topics``, at or after ``start_time`` ns), file after
    file, each file in log-time order."""
    wanted = list(topics) if topics is not None else None
    for file in bag_files(path):
        with open(file, "rb") as f:
            reader = make_reader(f)
            for schema, channel, message in reader.iter_messages(
                    topics=wanted, start_time=start_time, log_time_order=log_time_order):
                yield BagMessage(channel.topic, schema.name if schema else "", message.log_time,
                                 message.data, message.publish_time, message.sequence)


def iter_decoded(path: str | os.PathLike,
                 topics: Iterable[str] | None = None) -> Iterator[tuple[BagMessage, Any]]:
    """Messages with their decoded form (``mcap_ros2`` dynamic types, from the schemas)."""
    wanted = list(topics) if topics is not None else None
    for file in bag_files(path):
        with open(file, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for schema, channel, message, decoded in reader.iter_decoded_messages(topics=wanted):
                raw = BagMessage(channel.topic, schema.name if schema else "", message.log_time,
                                 message.data, message.publish_time, message.sequence)
                yield raw, decoded
