"""Write rosbag2-layout MCAP bags: ``<dir>/<name>_0.mcap``, ``<name>_1.mcap``... and metadata.yaml.

Each file: profile ``ros2``, schemas ``ros2msg`` (see :mod:`.schema`; rosbag2's empty
schema for a type without an installed definition), message encoding
``cdr``, channel metadata ``offered_qos_profiles`` (rosbag2's text) and ``topic_type_hash``,
chunks compressed with zstd, lz4 or not at all, message indexes after each chunk, and a
summary (schemas, channels, statistics, chunk and metadata indexes) with summary offsets.

The file is written in whole record groups straight to the descriptor (no user-space
buffer): schema and channel records as soon as they are added, a chunk with its message
indexes when it is full or flushed. So whatever kills the process, the file on disk is a
run of complete records plus at most one torn group, which :mod:`.reindex` cuts off; and
on a write error (a full disk) :meth:`McapFile.close_after_error` cuts the torn group
itself and finishes the file from what it knows was written. A hidden reserve file
holds back the disk space the summary and metadata.yaml need, so a full disk still
leaves room to finish the bag.

Records are serialised with the ``mcap`` library's record classes (messages packed
directly, they are the hot path). The file handling is our own because
``mcap.writer.Writer`` buffers in user space (a killed process loses more than the open
chunk), keeps its chunk indexes private and cannot end a file cleanly after a failed
write.
"""

from __future__ import annotations

import errno
import os
import struct
import sys
import zlib
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import lz4.frame
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

from . import metadata as meta_mod
from . import qos as qos_mod
from . import schema as schema_mod
from . import yamltext

MAGIC = b"\x89MCAP0\r\n"
PROFILE = "ros2"
LIBRARY = "auv_bringup rosbag2-mcap"
COMPRESSIONS = ("zstd", "lz4", "none")
DEFAULT_CHUNK_SIZE = 768 * 1024
"""Uncompressed bytes per chunk, the mcap C++ writer's default that rosbag2 uses."""

_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_INDEX = struct.Struct("<BQHI")
_FOOTER_PREFIX = struct.Struct("<BQQQ")
_MAX_TIME = 2**64 - 1
assert sys.byteorder == "little", "message indexes are written from native uint64 arrays"


def compressor(name: str) -> tuple[str, Callable[[bytes], bytes]]:
    """MCAP compression string and function for ``zstd``, ``lz4`` or ``none``."""
    if name == "zstd":
        return "zstd", zstandard.ZstdCompressor(level=3).compress
    if name == "lz4":
        return "lz4", lz4.frame.compress
    if name == "none":
        return "", bytes
    raise ValueError(f"unknown compression {name!r}; expected one of {', '.join(COMPRESSIONS)}")


def record_bytes(record: McapRecord) -> bytes:
    """Serialised MCAP record (opcode, length, body)."""
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


def message_index_bytes(channel_id: int, entries: array) -> bytes:
    """A Message Index record from a flat ``array('Q')`` of (log_time, offset) pairs."""
    body = entries.tobytes()
    return _MESSAGE_INDEX.pack(Opcode.MESSAGE_INDEX, 6 + len(body), channel_id, len(body)) + body


def minimal_tail() -> bytes:
    """Data End plus a footer without summary: the smallest valid end of an MCAP file."""
    footer = _FOOTER_PREFIX.pack(Opcode.FOOTER, 20, 0, 0) + struct.pack("<I", 0)
    return record_bytes(DataEnd(0)) + footer + MAGIC


def summary_tail(
    data_end_offset: int,
    schemas: Sequence[Schema],
    channels: Sequence[Channel],
    statistics: Statistics,
    chunk_indexes: Sequence[ChunkIndex],
    metadata_indexes: Sequence[MetadataIndex] = (),
) -> bytes:
    """Data End, summary section, summary offsets, footer and magic for a data section
    that ends at ``data_end_offset``."""
    data_end = record_bytes(DataEnd(0))
    summary_start = data_end_offset + len(data_end)
    groups = (
        (Opcode.SCHEMA, schemas),
        (Opcode.CHANNEL, channels),
        (Opcode.STATISTICS, [statistics]),
        (Opcode.CHUNK_INDEX, chunk_indexes),
        (Opcode.METADATA_INDEX, metadata_indexes),
    )
    summary = bytearray()
    offsets = []
    for opcode, records in groups:
        if not records:
            continue
        start = len(summary)
        for record in records:
            summary += record_bytes(record)
        offsets.append(SummaryOffset(opcode, summary_start + start, len(summary) - start))
    summary_offset_start = summary_start + len(summary)
    for offset in offsets:
        summary += record_bytes(offset)
    prefix = _FOOTER_PREFIX.pack(Opcode.FOOTER, 20, summary_start, summary_offset_start)
    crc = zlib.crc32(prefix, zlib.crc32(summary))
    return data_end + bytes(summary) + prefix + struct.pack("<I", crc) + MAGIC


class McapFile:
    """One MCAP file with the ``ros2`` profile. Channel and schema ids are the caller's."""

    def __init__(self, path: str | os.PathLike, compression: str = "zstd",
                 chunk_size: int = DEFAULT_CHUNK_SIZE) -> None:
        self.path = Path(path)
        self._compression, self._compress = compressor(compression)
        self._chunk_size = max(int(chunk_size), 1)
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self.channel_counts: dict[int, int] = {}
        self.message_count = 0
        self.start_time = _MAX_TIME
        self.end_time = 0
        self.written = 0
        self._summary_size = 512
        self._reset_chunk()
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._closed = False
        try:
            self._append(MAGIC + record_bytes(Header(PROFILE, LIBRARY)))
        except OSError:
            self.discard()
            raise

    def _reset_chunk(self) -> None:
        self._pending = 0
        self._chunk = bytearray()
        self._index: dict[int, array] = {}
        self._chunk_start = _MAX_TIME
        self._chunk_end = 0

    @property
    def size(self) -> int:
        """An upper bound of the file's size if it were closed now: bytes on disk, the open
        chunk uncompressed with its message indexes, and the summary."""
        return (self.written + len(self._chunk) + 16 * self._pending + 15 * len(self._index)
                + self._summary_size)

    @property
    def summary_size(self) -> int:
        """An upper bound of what the summary, footer and metadata records will take."""
        return self._summary_size

    @property
    def pending_count(self) -> int:
        """Messages in the open chunk, not yet on disk."""
        return self._pending

    def add_schema(self, schema_id: int, name: str, encoding: str, data: bytes) -> None:
        schema = Schema(id=schema_id, name=name, encoding=encoding, data=data)
        record = record_bytes(schema)
        self._append(record)
        self._schemas[schema_id] = schema
        self._summary_size += len(record)

    def add_channel(self, channel_id: int, topic: str, message_encoding: str, schema_id: int,
                    metadata: dict[str, str]) -> None:
        channel = Channel(id=channel_id, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata=dict(metadata))
        record = record_bytes(channel)
        self._append(record)
        self._channels[channel_id] = channel
        self._summary_size += len(record) + 25

    def write(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
              sequence: int = 0) -> None:
        """Add one message to the open chunk; the chunk goes to disk when it is full."""
        chunk = self._chunk
        entries = self._index.get(channel_id)
        if entries is None:
            entries = self._index[channel_id] = array("Q")
        entries.append(log_time)
        entries.append(len(chunk))
        self._pending += 1
        chunk += _MESSAGE.pack(5, 22 + len(data), channel_id, sequence, log_time, publish_time)
        chunk += data
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        if len(chunk) >= self._chunk_size:
            self.flush()

    def flush(self) -> None:
        """Compress the open chunk and write it with its message indexes."""
        if not self._index:
            return
        raw = bytes(self._chunk)
        data = self._compress(raw)
        chunk = record_bytes(Chunk(
            compression=self._compression, data=data, message_start_time=self._chunk_start,
            message_end_time=self._chunk_end, uncompressed_crc=zlib.crc32(raw),
            uncompressed_size=len(raw),
        ))
        pieces, offsets = [chunk], {}
        position = self.written + len(chunk)
        for channel_id in sorted(self._index):
            record = message_index_bytes(channel_id, self._index[channel_id])
            offsets[channel_id] = position
            position += len(record)
            pieces.append(record)
        start = self.written
        self._append(b"".join(pieces))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=start, chunk_length=len(chunk), message_index_offsets=offsets,
            message_index_length=position - start - len(chunk), compression=self._compression,
            compressed_size=len(data), uncompressed_size=len(raw),
        ))
        self._count_chunk()
        self._summary_size += 90 + 10 * len(offsets)
        self._reset_chunk()

    def _count_chunk(self) -> None:
        for channel_id, entries in self._index.items():
            count = len(entries) // 2
            self.channel_counts[channel_id] = self.channel_counts.get(channel_id, 0) + count
            self.message_count += count
        self.start_time = min(self.start_time, self._chunk_start)
        self.end_time = max(self.end_time, self._chunk_end)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        record = record_bytes(Metadata(name=name, metadata=dict(data)))
        offset = self.written
        self._append(record)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=len(record), name=name))

    def statistics(self) -> Statistics:
        return Statistics(
            message_count=self.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self.start_time if self.message_count else 0,
            message_end_time=self.end_time, channel_message_counts=dict(self.channel_counts),
        )

    def close(self, metadata: dict[str, dict[str, str]] | None = None) -> None:
        """Flush, write metadata records, the summary and the footer, and close."""
        self.flush()
        for name, data in (metadata or {}).items():
            self.add_metadata(name, data)
        self._append(self._tail())
        self._close_fd()

    def close_after_error(self) -> None:
        """Finish a file after a failed write (full disk): drop the open chunk, cut the torn
        record group, then write the summary, or if even that does not fit, the minimal tail."""
        self._reset_chunk()
        try:
            self._truncate()
            try:
                self._append(self._tail())
            except OSError:
                self._truncate()
                self._append(minimal_tail())
        finally:
            self._close_fd()

    def discard(self) -> None:
        """Close and delete the file (one that could not even get its first records)."""
        self._close_fd()
        self.path.unlink(missing_ok=True)

    def _tail(self) -> bytes:
        return summary_tail(self.written, list(self._schemas.values()),
                            list(self._channels.values()), self.statistics(),
                            self._chunk_indexes, self._metadata_indexes)

    def _truncate(self) -> None:
        os.ftruncate(self._fd, self.written)
        os.lseek(self._fd, self.written, os.SEEK_SET)

    def _append(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            view = view[os.write(self._fd, view):]
        self.written += len(data)

    def _close_fd(self) -> None:
        if not self._closed:
            self._closed = True
            os.close(self._fd)


class SpaceReserve:
    """Disk space held in a hidden file, released first when a bag is closed, so that a
    full disk still leaves room to finish the bag: the summary, the footer and
    metadata.yaml. When the reserve cannot grow, the disk counts as full."""

    STEP = 64 * 1024

    def __init__(self, path: Path) -> None:
        self.path = path
        self.size = 0
        self._fd: int | None = None

    def ensure(self, size: int) -> None:
        """Hold at least ``size`` bytes (in steps of 64 KiB); OSError when the disk is full."""
        if size <= self.size:
            return
        target = -(-size // self.STEP) * self.STEP
        if self._fd is None:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            os.posix_fallocate(self._fd, 0, target)
        except OSError as err:
            if err.errno not in (errno.EOPNOTSUPP, errno.EINVAL):
                raise
            os.pwrite(self._fd, bytes(target - self.size), self.size)
        self.size = target

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        self.path.unlink(missing_ok=True)
        self.size = 0


def reserve_path(bag_dir: Path) -> Path:
    return bag_dir / f".{bag_dir.name}.reserve"


@dataclass
class _Topic:
    info: meta_mod.TopicInfo
    schema_id: int
    channel_metadata: dict[str, str]


def channel_metadata(offered_qos_profiles: Sequence[dict], type_hash: str) -> dict[str, str]:
    """rosbag2 Jazzy's channel metadata; the QoS text is what metadata.yaml holds as a list."""
    return {
        "offered_qos_profiles": qos_mod.profiles_yaml(offered_qos_profiles),
        "topic_type_hash": type_hash,
    }


def file_name(bag_dir: Path, index: int) -> str:
    return f"{bag_dir.name}_{index}.mcap"


class BagWriter:
    """A rosbag2 bag directory, split into files by size and by duration.

    ``max_bag_size`` bounds each file's data (bytes, 0 = no limit; the summary adds a
    little), ``max_bag_duration`` each file's span of log times (ns, 0 = no limit).
    Topic ids returned by :meth:`add_topic` are the MCAP channel ids in every file.
    """

    def __init__(self, bag_dir: str | os.PathLike, *, compression: str = "zstd",
                 chunk_size: int = DEFAULT_CHUNK_SIZE, max_bag_size: int = 0,
                 max_bag_duration: int = 0) -> None:
        compressor(compression)
        self.dir = Path(bag_dir)
        if self.dir.exists() and any(self.dir.iterdir()):
            raise FileExistsError(f"bag directory {self.dir} exists and is not empty")
        self.dir.mkdir(parents=True, exist_ok=True)
        self.compression = compression
        self._chunk_size = chunk_size
        self._max_size = max(int(max_bag_size), 0)
        self._max_duration = max(int(max_bag_duration), 0)
        self._topics: list[_Topic] = []
        self._schemas: dict[str, tuple[int, str, str]] = {}
        self._files: list[meta_mod.FileInfo] = []
        self._counts: dict[int, int] = {}
        self._file_first = -1
        self._metadata_room = 0
        self.custom_data: dict[str, str] = {}
        """metadata.yaml's ``custom_data`` (the recorder's loss counts), written at close."""
        self.closed = False
        self._space = SpaceReserve(reserve_path(self.dir))
        self._file: McapFile | None = None
        self._file = self._open_file()

    @property
    def message_count(self) -> int:
        """Messages on disk (closed chunks of every file)."""
        return sum(self._counts.values()) + (self._file.message_count if self._file else 0)

    @property
    def files(self) -> list[Path]:
        """Paths of the files written so far, the open one last."""
        done = [self.dir / f.path for f in self._files]
        return done + ([self._file.path] if self._file and not self.closed else [])

    def _open_file(self) -> McapFile:
        mcap = McapFile(self.dir / file_name(self.dir, len(self._files)), self.compression,
                        self._chunk_size)
        try:
            for name, (schema_id, encoding, text) in self._schemas.items():
                mcap.add_schema(schema_id, name, encoding, text.encode())
            for channel_id, topic in enumerate(self._topics, start=1):
                mcap.add_channel(channel_id, topic.info.name, topic.info.serialization_format,
                                 topic.schema_id, topic.channel_metadata)
        except OSError:
            mcap.discard()
            raise
        self._file_first = -1
        self._file = mcap
        self._update_room()
        return mcap

    def _update_room(self) -> None:
        """Room for the ``rosbag2`` metadata record written at close (size splits) and,
        held on disk, for the summary and metadata.yaml."""
        self._metadata_room = len(serialized_metadata(self.metadata())) + 512
        self._space.ensure(self._space_needed())

    def _space_needed(self) -> int:
        return self._file.summary_size + 2 * self._metadata_room + 16 * 1024

    def add_topic(self, name: str, type_name: str, offered_qos_profiles: Sequence[dict] = (),
                  type_hash: str = "", serialization_format: str = "cdr") -> int:
        """Register a topic (its schema once per type); returns its channel id."""
        type_name = schema_mod.full_type_name(type_name)
        schema_id = self._schema_for(type_name)
        profiles = [qos_mod.normalize(p) for p in offered_qos_profiles]
        type_hash = type_hash or schema_mod.type_hash(type_name)
        info = meta_mod.TopicInfo(name=name, type=type_name,
                                  serialization_format=serialization_format,
                                  offered_qos_profiles=profiles, type_description_hash=type_hash)
        topic = _Topic(info, schema_id, channel_metadata(profiles, type_hash))
        self._topics.append(topic)
        channel_id = len(self._topics)
        self._live_file().add_channel(channel_id, name, serialization_format, schema_id,
                                      topic.channel_metadata)
        self._update_room()
        return channel_id

    def _schema_for(self, type_name: str) -> int:
        """The type's schema id, adding its schema once. A type without an installed
        definition gets rosbag2's empty schema (the type's name, no encoding, no data), as
        rosbag2_storage_mcap writes one: readers need a schema for the type's name, and
        rosbag2's reader rejects a channel of schema id 0."""
        if type_name in self._schemas:
            return self._schemas[type_name][0]
        try:
            encoding, text = schema_mod.message_definition(type_name)
        except schema_mod.DefinitionNotFoundError:
            encoding, text = "", ""
        schema_id = len(self._schemas) + 1
        self._schemas[type_name] = (schema_id, encoding, text)
        self._live_file().add_schema(schema_id, type_name, encoding, text.encode())
        return schema_id

    def _live_file(self) -> McapFile:
        if self._file is None or self.closed:
            raise RuntimeError("bag writer is closed")
        return self._file

    def write(self, topic_id: int, log_time: int, data: bytes, publish_time: int | None = None,
              sequence: int = 0) -> None:
        """Write one serialised message (raw CDR as received) with its receive time (ns)."""
        if self._file_first < 0:
            self._file_first = log_time
        elif self._split_due(log_time):
            self._split()
            self._file_first = log_time
        self._file.write(topic_id, log_time, data,
                         log_time if publish_time is None else publish_time, sequence)
        if self._space_needed() > self._space.size:
            self._space.ensure(self._space_needed())

    def _split_due(self, log_time: int) -> bool:
        if self._max_size and self._file.size + self._metadata_room >= self._max_size:
            return True
        return bool(self._max_duration) and log_time - self._file_first >= self._max_duration

    def _split(self) -> None:
        self._finish_file()
        self._file = None
        self._file = self._open_file()

    def flush(self) -> None:
        """Put the open chunk on disk (bounds what a killed recorder can lose)."""
        self._live_file().flush()

    def metadata(self) -> meta_mod.BagMetadata:
        """The bag's metadata for what is on disk now."""
        files = list(self._files)
        counts = dict(self._counts)
        if self._file is not None and not self.closed:
            files.append(file_info(self._file))
            for channel_id, count in self._file.channel_counts.items():
                counts[channel_id] = counts.get(channel_id, 0) + count
        topics = [replace(t.info, message_count=counts.get(i, 0))
                  for i, t in enumerate(self._topics, start=1)]
        start, duration, count = meta_mod.summarize_files(files)
        return meta_mod.BagMetadata(topics=topics, files=files, starting_time=start,
                                    duration=duration, message_count=count,
                                    custom_data=dict(self.custom_data))

    def _finish_file(self) -> None:
        """Close the current file with rosbag2's metadata record and account for it."""
        mcap = self._live_file()
        mcap.flush()
        mcap.close({"rosbag2": {"serialized_metadata": serialized_metadata(self.metadata())}})
        self._account(mcap)

    def _account(self, mcap: McapFile) -> None:
        self._files.append(file_info(mcap))
        for channel_id, count in mcap.channel_counts.items():
            self._counts[channel_id] = self._counts.get(channel_id, 0) + count

    def close(self) -> meta_mod.BagMetadata:
        """Finish the current file and write metadata.yaml; returns the metadata."""
        if not self.closed:
            self._space.release()
            self._finish_file()
            self.closed = True
            meta_mod.write(self.dir, self.metadata())
        return self.metadata()

    def close_after_error(self) -> meta_mod.BagMetadata:
        """After a write error (a full disk): end the current file at its last complete
        record, then write metadata.yaml. An OSError from the latter propagates (the files
        are valid MCAP by then); calling again retries metadata.yaml."""
        if not self.closed:
            self.closed = True
            self._space.release()
            if self._file is not None:
                try:
                    self._file.close_after_error()
                finally:
                    self._account(self._file)
        meta = self.metadata()
        meta_mod.write(self.dir, meta)
        return meta


def file_info(mcap: McapFile) -> meta_mod.FileInfo:
    """metadata.yaml's entry for one file, from what is on disk."""
    count = mcap.message_count
    return meta_mod.FileInfo(
        path=mcap.path.name,
        starting_time=mcap.start_time if count else 0,
        duration=mcap.end_time - mcap.start_time if count else 0,
        message_count=count,
    )


def serialized_metadata(meta: meta_mod.BagMetadata) -> str:
    """The text rosbag2 keeps in each file's ``rosbag2`` metadata record."""
    return yamltext.dump(meta_mod.to_dict(meta)["rosbag2_bagfile_information"])
