"""Repair bags whose recorder died without closing them (SIGKILL, power cut, full disk),
and find the chunks of any bag that do not check out.

What such a recorder leaves is an MCAP data section without Data End, summary or footer,
possibly ending in a torn record group. :func:`scan` walks the records from the start,
decompresses and CRC-checks every chunk, and stops at the first record that is cut short
or does not parse. A chunk whose record is whole but whose data does not decompress or
fails its CRC is *corrupt*: the scan notes it, counts the messages it held from the
message indexes that follow it (topic, count, log-time range), and goes on.
:func:`repair_file` then cuts the file there, writes any message indexes the last chunk
lost, and appends a fresh summary and footer, in place: complete chunks are kept byte for
byte, so every message of every readable chunk survives with its original CDR bytes. A
corrupt chunk stays in the data section but out of the new summary's index, so indexed
readers skip it; a closed file with one gets the same new summary (the file is then
reported as corrupt, with what it lost, never as intact). :func:`reindex_bag` does this
for each file of a bag directory and rebuilds metadata.yaml from what the files hold (the
metadata the recorder never wrote), keeping the old file's ``custom_data`` and adding the
lost messages under :data:`LOST_KEY`, and drops the recorder's disk-space reserve file.
"""

from __future__ import annotations

import io
import json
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
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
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
LOST_KEY = "reindex_lost_messages"
"""metadata.yaml ``custom_data`` key: JSON ``{topic: {"count", "first", "last"}}`` of the
messages in chunks that cannot be read (log times in ns; a count of null: not known)."""
UNKNOWN_TOPIC = "(unknown topics)"
_DECODE_ERRORS = (ValueError, EOFError, struct.error, zstandard.ZstdError, RuntimeError)


class CorruptRecordError(ValueError):
    """A record that is complete on disk but does not decode (bad CRC, bad compression)."""


@dataclass
class LostMessages:
    """Messages of one channel that the file holds but cannot give back."""

    count: int | None = 0
    """None: not known (a corrupt chunk without message indexes, or no summary to compare)."""
    first: int = _MAX_TIME
    last: int = 0

    def add(self, count: int | None, first: int, last: int) -> None:
        self.count = None if count is None or self.count is None else self.count + count
        self.first, self.last = min(self.first, first), max(self.last, last)

    def describe(self) -> str:
        """``120 (log time 1.000-1.119 s)``."""
        count = "an unknown number" if self.count is None else str(self.count)
        span = f" (log time {self.first * 1e-9:.3f}-{self.last * 1e-9:.3f} s)" if self.last else ""
        return count + span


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
    corrupt: list[str] = field(default_factory=list)
    """Each corrupt chunk: where it is and what is wrong with it."""
    lost: dict[int, LostMessages] = field(default_factory=dict)
    """Messages of corrupt chunks (or of records past a bad one) by channel id; -1: channel unknown."""

    @property
    def damaged(self) -> bool:
        """Corrupt chunks, or a closed file whose records stop before its Data End."""
        return bool(self.corrupt) or (self.complete and self.stop_reason != "end of data section")

    @property
    def dropped_bytes(self) -> int:
        """Bytes of data that repair discards: a torn tail, or whatever follows a record
        that does not parse (a closed file's old summary is not counted)."""
        kept = self.data_end + len(self.missing_indexes)
        return 0 if self.stop_reason == "end of data section" else max(self.size - kept, 0)

    def topic(self, channel_id: int) -> str:
        channel = self.channels.get(channel_id)
        return channel.topic if channel is not None else UNKNOWN_TOPIC

    def lost_by_topic(self) -> dict[str, LostMessages]:
        out: dict[str, LostMessages] = {}
        for channel_id, lost in sorted(self.lost.items()):
            out.setdefault(self.topic(channel_id), LostMessages()).add(lost.count, lost.first, lost.last)
        return out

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
    lost: _CorruptChunk | None = None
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
        if opcode == Opcode.MESSAGE_INDEX and lost is not None:
            _note_lost(result, lost, body)
            result.data_end = end
            position = end
            continue
        if open_chunk is not None:
            _close_chunk(result, open_chunk, at_end=False)
            open_chunk = None
        _close_lost(result, lost)
        lost = None
        try:
            if opcode == Opcode.CHUNK:
                open_chunk, lost = _chunk(result, body, position, end)
            else:
                _handle(result, opcode, body, position, end)
        except _DECODE_ERRORS as err:
            result.stop_reason = f"bad record at {position}: {err}"
            break
        result.data_end = end
        position = end
    _close_lost(result, lost)
    if open_chunk is not None:
        _close_chunk(result, open_chunk, at_end=True)


@dataclass
class _CorruptChunk:
    """A whole chunk record whose data cannot be read; its message indexes may follow."""

    chunk: Chunk
    indexed: bool = False


def _chunk(result: ScanResult, body: bytes, start: int,
           end: int) -> tuple[_OpenChunk | None, _CorruptChunk | None]:
    """A chunk record: readable (its messages counted), or corrupt (noted, to be skipped)."""
    chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
    try:
        return _read_chunk(result, chunk, start, end), None
    except _DECODE_ERRORS as err:
        result.corrupt.append(f"chunk at offset {start}: {err}")
        return None, _CorruptChunk(chunk)


def _note_lost(result: ScanResult, corrupt: _CorruptChunk, body: bytes) -> None:
    """A message index of a corrupt chunk: its channel's messages are the lost ones."""
    channel_id, size = struct.unpack_from("<HI", body)
    entries = array("Q", body[6:6 + size])
    times = entries[0::2]
    if times:
        result.lost.setdefault(channel_id, LostMessages()).add(len(times), min(times), max(times))
    corrupt.indexed = True


def _close_lost(result: ScanResult, corrupt: _CorruptChunk | None) -> None:
    """A corrupt chunk without message indexes lost an unknown number of messages in its time span."""
    if corrupt is not None and not corrupt.indexed:
        chunk = corrupt.chunk
        result.lost.setdefault(-1, LostMessages()).add(None, chunk.message_start_time,
                                                       chunk.message_end_time)


def _handle(result: ScanResult, opcode: int, body: bytes, start: int, end: int) -> None:
    """A record outside chunks, or a schema or channel inside one."""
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
    elif opcode == Opcode.METADATA:
        name_length = struct.unpack_from("<I", body)[0]
        name = body[4:4 + name_length].decode()
        result.metadata_indexes.append(MetadataIndex(offset=start, length=end - start, name=name))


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
    """The file was rewritten: a torn tail cut, or a new summary written."""
    message_count: int
    dropped_bytes: int
    stop_reason: str
    corrupt: list[str] = field(default_factory=list)
    """What does not check out: each corrupt chunk, or records that stop parsing."""
    lost: dict[str, LostMessages] = field(default_factory=dict)
    """By topic: messages the file held that cannot be read."""

    @property
    def state(self) -> str:
        """``intact``, ``repaired`` (a torn file made whole) or ``corrupt`` (messages lost)."""
        return "corrupt" if self.corrupt else "repaired" if self.repaired else "intact"


def repair_file(path: str | os.PathLike) -> tuple[FileReport, ScanResult]:
    """Make ``path`` a valid MCAP file in place, keeping every readable chunk; a file with
    corrupt chunks gets a summary that indexes the readable ones only."""
    path = Path(path)
    result = scan(path)
    if result.stop_reason == "no MCAP magic" and result.size >= len(MAGIC):
        raise ValueError(f"{path} is not an MCAP file")
    if result.complete and not result.damaged:
        return FileReport(path, False, result.message_count, 0, ""), result
    if result.complete and result.stop_reason != "end of data section":
        _count_lost_past_break(path, result)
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
                        result.stop_reason, list(result.corrupt), result.lost_by_topic())
    return report, result


def _count_lost_past_break(path: Path, result: ScanResult) -> None:
    """A closed file whose records stop parsing before its Data End: the messages its old
    summary counts beyond what was read are lost (their number unknown without one)."""
    result.corrupt.append(f"records from offset {result.data_end} on do not parse ({result.stop_reason})")
    summary = _old_summary(path)
    if summary is None or summary.statistics is None:
        result.lost.setdefault(-1, LostMessages()).add(None, 0, 0)
        return
    cut = [c for c in summary.chunk_indexes if c.chunk_start_offset >= result.data_end]
    first = min((c.message_start_time for c in cut), default=_MAX_TIME)
    last = max((c.message_end_time for c in cut), default=0)
    for channel_id, count in summary.statistics.channel_message_counts.items():
        missing = count - result.channel_counts.get(channel_id, 0)
        if missing > 0:
            result.lost.setdefault(channel_id, LostMessages()).add(missing, first, last)


def _old_summary(path: Path):
    """The summary a closed file ends with, or None if it does not read."""
    try:
        with open(path, "rb") as f:
            return make_reader(f).get_summary()
    except (McapError, *_DECODE_ERRORS):
        return None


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


def previous_metadata(path: str | os.PathLike) -> meta_mod.BagMetadata | None:
    """A bag directory's metadata.yaml as it is, or None (none there, or unreadable)."""
    try:
        return meta_mod.read(path) if Path(path).is_dir() else None
    except (OSError, ValueError):
        return None


def lost_custom_data(reports: list[FileReport], previous: dict[str, str]) -> dict[str, str]:
    """``custom_data`` with the messages lost in ``reports`` under :data:`LOST_KEY`, joined
    with those an earlier reindex recorded there (a cut tail is not found again)."""
    try:
        lost = json.loads(previous.get(LOST_KEY, "{}"))
    except ValueError:
        lost = {}
    for report in reports:
        for topic, entry in report.lost.items():
            lost[topic] = {"count": entry.count, "first": entry.first if entry.last else None,
                           "last": entry.last or None}
    return {**previous, LOST_KEY: json.dumps(lost, sort_keys=True)} if lost else dict(previous)


def reindex_bag(path: str | os.PathLike) -> tuple[meta_mod.BagMetadata, list[FileReport]]:
    """Repair every file of a bag directory (or one .mcap file) and, for a directory,
    rewrite metadata.yaml from the files: its ``custom_data`` kept, any lost messages added."""
    path = Path(path)
    previous = previous_metadata(path)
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
    meta.custom_data = lost_custom_data(reports, previous.custom_data if previous else {})
    if path.is_dir():
        meta_mod.write(path, meta)
    return meta, reports
