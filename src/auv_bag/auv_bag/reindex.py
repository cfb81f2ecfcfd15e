"""Repair bags whose recorder died without closing them (SIGKILL, power cut, full disk).

What such a recorder leaves is an MCAP data section without Data End, summary or footer,
possibly ending in a torn record group. :func:`scan` walks the records from the start,
decompresses and CRC-checks every chunk, and stops at the first record that is cut short
or does not check out. :func:`repair_file` then cuts the file there, writes any message
indexes the last chunk lost, and appends a fresh summary and footer, in place: complete
chunks are kept byte for byte, so every message of every closed chunk survives with its
original CDR bytes. :func:`reindex_bag` does this for each file of a bag directory and
rebuilds metadata.yaml from what the files hold (the metadata the recorder never wrote),
and drops the recorder's disk-space reserve file.
"""

from __future__ import annotations

import io
import os
import re
import struct
import zlib
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    Header,
    MetadataIndex,
    Schema,
    Statistics,
)

from . import metadata as meta_mod
from . import qos as qos_mod
from .writer import (
    MAGIC,
    PROFILE,
    message_index_bytes,
    record_bytes,
    reserve_path,
    summary_tail,
)

_RECORD_HEADER = struct.Struct("<BQ")
_MESSAGE_PREFIX = struct.Struct("<HIQ")
_FOOTER_SIZE = 9 + 20
_SUMMARY_OPCODES = {Opcode.CHUNK_INDEX, Opcode.ATTACHMENT_INDEX, Opcode.STATISTICS,
                    Opcode.METADATA_INDEX, Opcode.SUMMARY_OFFSET, Opcode.FOOTER}
_MAX_TIME = 2**64 - 1


class CorruptRecordError(ValueError):
    """A record that is complete on disk but does not decode (bad CRC, bad compression)."""


@dataclass
class _OpenChunk:
    """A chunk whose message indexes may still follow it in the file."""

    index: ChunkIndex
    entries: dict[int, array]
    end: int


@dataclass
class ScanResult:
    """What the complete records of one MCAP file hold."""

    size: int = 0
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunk_indexes: list[ChunkIndex] = field(default_factory=list)
    metadata_indexes: list[MetadataIndex] = field(default_factory=list)
    channel_counts: dict[int, int] = field(default_factory=dict)
    message_count: int = 0
    start_time: int = _MAX_TIME
    end_time: int = 0
    data_end: int = 0
    """Offset just past the last record that is kept."""
    missing_indexes: bytes = b""
    """Message index records to write after ``data_end`` (the last chunk lost its own)."""
    complete: bool = False
    """The file already ends in a valid footer."""
    stop_reason: str = ""

    @property
    def dropped_bytes(self) -> int:
        """Bytes of the torn tail that repair discards."""
        kept = self.data_end + len(self.missing_indexes)
        return 0 if self.complete else max(self.size - kept, 0)

    def count(self, channel_id: int, log_time: int) -> None:
        self.channel_counts[channel_id] = self.channel_counts.get(channel_id, 0) + 1
        self.message_count += 1
        self.start_time = min(self.start_time, log_time)
        self.end_time = max(self.end_time, log_time)

    def statistics(self) -> Statistics:
        return Statistics(
            message_count=self.message_count, schema_count=len(self.schemas),
            channel_count=len(self.channels), attachment_count=0,
            metadata_count=len(self.metadata_indexes), chunk_count=len(self.chunk_indexes),
            message_start_time=self.start_time if self.message_count else 0,
            message_end_time=self.end_time, channel_message_counts=dict(self.channel_counts),
        )


def has_footer(path: str | os.PathLike) -> bool:
    """Whether a file ends in an MCAP footer and magic (a writer closed it)."""
    with open(path, "rb") as f:
        f.seek(0, io.SEEK_END)
        size = f.tell()
        if size < 8 + _FOOTER_SIZE + 8:
            return False
        f.seek(size - _FOOTER_SIZE - 8)
        tail = f.read()
    opcode, length = _RECORD_HEADER.unpack_from(tail)
    return tail[-8:] == MAGIC and opcode == Opcode.FOOTER and length == 20


def scan(path: str | os.PathLike) -> ScanResult:
    """Walk the data section of an MCAP file and keep what is complete and valid."""
    result = ScanResult(size=os.path.getsize(path), complete=has_footer(path))
    with open(path, "rb") as f:
        if f.read(8) != MAGIC:
            result.stop_reason = "no MCAP magic"
            return result
        result.data_end = 8
        _scan_records(f, result)
    return result


def _scan_records(f: io.BufferedReader, result: ScanResult) -> None:
    open_chunk: _OpenChunk | None = None
    position = 8
    while True:
        head = f.read(9)
        if len(head) < 9:
            result.stop_reason = "end of file" if not head else "torn record header"
            break
        opcode, length = _RECORD_HEADER.unpack(head)
        if opcode in _SUMMARY_OPCODES or opcode == Opcode.DATA_END:
            result.stop_reason = "end of data section"
            break
        if position + 9 + length > result.size:
            result.stop_reason = f"torn record (opcode {opcode:#04x})"
            break
        body = f.read(length)
        end = position + 9 + length
        if opcode == Opcode.MESSAGE_INDEX and open_chunk is not None:
            _note_index(open_chunk, body, position, end)
            result.data_end = end
            position = end
            continue
        if open_chunk is not None:
            _close_chunk(result, open_chunk, at_end=False)
            open_chunk = None
        try:
            open_chunk = _handle(result, opcode, body, position, end)
        except (CorruptRecordError, ValueError, EOFError, struct.error, zstandard.ZstdError,
                RuntimeError) as err:
            result.stop_reason = f"bad record at {position}: {err}"
            break
        result.data_end = end
        position = end
    if open_chunk is not None:
        _close_chunk(result, open_chunk, at_end=True)


def _handle(result: ScanResult, opcode: int, body: bytes, start: int, end: int) -> _OpenChunk | None:
    stream = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.HEADER:
        result.header = Header.read(stream)
    elif opcode == Opcode.SCHEMA:
        schema = Schema.read(stream)
        result.schemas[schema.id] = schema
    elif opcode == Opcode.CHANNEL:
        channel = Channel.read(stream)
        result.channels[channel.id] = channel
    elif opcode == Opcode.MESSAGE:
        channel_id, _sequence, log_time = _MESSAGE_PREFIX.unpack_from(body)
        result.count(channel_id, log_time)
    elif opcode == Opcode.CHUNK:
        return _read_chunk(result, Chunk.read(stream), start, end)
    elif opcode == Opcode.METADATA:
        name_length = struct.unpack_from("<I", body)[0]
        name = body[4:4 + name_length].decode()
        result.metadata_indexes.append(MetadataIndex(offset=start, length=end - start, name=name))
    return None


def decompress(chunk: Chunk) -> bytes:
    """A chunk's records, CRC-checked when the chunk carries a CRC."""
    if chunk.compression == "zstd":
        data = zstandard.ZstdDecompressor().decompress(chunk.data,
                                                       max_output_size=chunk.uncompressed_size)
    elif chunk.compression == "lz4":
        data = lz4.frame.decompress(chunk.data)
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise CorruptRecordError(f"unknown chunk compression {chunk.compression!r}")
    if len(data) != chunk.uncompressed_size:
        raise CorruptRecordError("chunk size does not match")
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise CorruptRecordError("chunk CRC does not match")
    return data


def _read_chunk(result: ScanResult, chunk: Chunk, start: int, end: int) -> _OpenChunk:
    data = decompress(chunk)
    entries: dict[int, array] = {}
    found: list[tuple[int, int]] = []
    offset = 0
    while offset < len(data):
        opcode, length = _RECORD_HEADER.unpack_from(data, offset)
        body = offset + 9
        if body + length > len(data):
            raise CorruptRecordError("record overruns its chunk")
        if opcode == Opcode.MESSAGE:
            channel_id, _sequence, log_time = _MESSAGE_PREFIX.unpack_from(data, body)
            entries.setdefault(channel_id, array("Q")).extend((log_time, offset))
            found.append((channel_id, log_time))
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            _handle(result, opcode, data[body:body + length], 0, 0)
        offset = body + length
    for channel_id, log_time in found:
        result.count(channel_id, log_time)
    index = ChunkIndex(
        message_start_time=chunk.message_start_time, message_end_time=chunk.message_end_time,
        chunk_start_offset=start, chunk_length=end - start, message_index_offsets={},
        message_index_length=0, compression=chunk.compression, compressed_size=len(chunk.data),
        uncompressed_size=chunk.uncompressed_size,
    )
    return _OpenChunk(index, entries, end)


def _note_index(chunk: _OpenChunk, body: bytes, start: int, end: int) -> None:
    channel_id = struct.unpack_from("<H", body)[0]
    chunk.index.message_index_offsets[channel_id] = start
    chunk.index.message_index_length = end - chunk.end


def _close_chunk(result: ScanResult, chunk: _OpenChunk, at_end: bool) -> None:
    """Account a chunk. The last chunk kept may have lost some of its message indexes to
    the tear: then they are all cut and written anew."""
    missing = set(chunk.entries) - set(chunk.index.message_index_offsets)
    if at_end and missing:
        chunk.index.message_index_offsets = {}
        chunk.index.message_index_length = 0
        result.data_end = chunk.end
        pieces = []
        position = chunk.end
        for channel_id in sorted(chunk.entries):
            record = message_index_bytes(channel_id, chunk.entries[channel_id])
            chunk.index.message_index_offsets[channel_id] = position
            position += len(record)
            pieces.append(record)
        chunk.index.message_index_length = position - chunk.end
        result.missing_indexes = b"".join(pieces)
    result.chunk_indexes.append(chunk.index)


@dataclass
class FileReport:
    """What reindexing did to one file."""

    path: Path
    repaired: bool
    message_count: int
    dropped_bytes: int
    stop_reason: str


def repair_file(path: str | os.PathLike) -> tuple[FileReport, ScanResult]:
    """Make ``path`` a valid MCAP file in place, keeping every complete chunk."""
    path = Path(path)
    result = scan(path)
    if result.stop_reason == "no MCAP magic" and result.size >= len(MAGIC):
        raise ValueError(f"{path} is not an MCAP file")
    if result.complete:
        return FileReport(path, False, result.message_count, 0, ""), result
    if result.header is None:
        _rewrite_empty(path)
        result.data_end = 0
        return FileReport(path, True, 0, result.size, result.stop_reason or "no header"), result
    tail = result.missing_indexes + summary_tail(
        result.data_end + len(result.missing_indexes), list(result.schemas.values()),
        list(result.channels.values()), result.statistics(), result.chunk_indexes,
        result.metadata_indexes)
    with open(path, "r+b") as f:
        f.truncate(result.data_end)
        f.seek(result.data_end)
        f.write(tail)
    report = FileReport(path, True, result.message_count, result.dropped_bytes,
                        result.stop_reason)
    return report, result


def _rewrite_empty(path: Path) -> None:
    """A file torn before its header was complete: write an empty valid file instead."""
    head = MAGIC + record_bytes(Header(PROFILE, "auv_bringup reindex"))
    stats = Statistics(message_count=0, schema_count=0, channel_count=0, attachment_count=0,
                       metadata_count=0, chunk_count=0, message_start_time=0,
                       message_end_time=0, channel_message_counts={})
    path.write_bytes(head + summary_tail(len(head), [], [], stats, []))


def bag_files(bag_dir: str | os.PathLike) -> list[Path]:
    """The ``.mcap`` files of a bag directory in split order (``_0``, ``_1``, ..., ``_10``)."""
    def order(path: Path) -> tuple[int, str]:
        match = re.search(r"_(\d+)\.mcap$", path.name)
        return (int(match[1]) if match else -1, path.name)

    return sorted(Path(bag_dir).glob("*.mcap"), key=order)


def metadata_from_scans(scans: list[tuple[Path, ScanResult]]) -> meta_mod.BagMetadata:
    """metadata.yaml content for files described by their scans."""
    files, topics = [], {}
    for path, result in scans:
        count = result.message_count
        files.append(meta_mod.FileInfo(
            path=path.name, starting_time=result.start_time if count else 0,
            duration=result.end_time - result.start_time if count else 0, message_count=count))
        for channel_id, channel in result.channels.items():
            schema = result.schemas.get(channel.schema_id)
            type_name = schema.name if schema else ""
            key = (channel.topic, type_name)
            if key not in topics:
                topics[key] = meta_mod.TopicInfo(
                    name=channel.topic, type=type_name,
                    serialization_format=channel.message_encoding,
                    offered_qos_profiles=qos_mod.parse_profiles(
                        channel.metadata.get("offered_qos_profiles", "")),
                    type_description_hash=channel.metadata.get("topic_type_hash", ""))
            topics[key].message_count += result.channel_counts.get(channel_id, 0)
    start, duration, count = meta_mod.summarize_files(files)
    return meta_mod.BagMetadata(topics=list(topics.values()), files=files, starting_time=start,
                                duration=duration, message_count=count)


def reindex_bag(path: str | os.PathLike) -> tuple[meta_mod.BagMetadata, list[FileReport]]:
    """Repair every file of a bag directory (or one .mcap file) and, for a directory,
    rewrite metadata.yaml from the files."""
    path = Path(path)
    if path.is_dir():
        reserve_path(path).unlink(missing_ok=True)
    files = [path] if path.is_file() else bag_files(path)
    if not files:
        raise FileNotFoundError(f"no .mcap files in {path}")
    reports, scans = [], []
    for file in files:
        report, result = repair_file(file)
        reports.append(report)
        scans.append((file, result))
    meta = metadata_from_scans(scans)
    if path.is_dir():
        meta_mod.write(path, meta)
    return meta, reports
