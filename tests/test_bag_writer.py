"""The bag writer's bytes (auv_bag.writer), read back by the ``mcap`` library and by a record
walker written here from the MCAP specification (opcode, uint64 length, body): every record's
place, the summary's offsets and CRC, the chunk rule, the statistics, metadata.yaml's numbers,
the space reserve, and a full disk (a folder of a fixed capacity: os.write writes what fits,
then fails with ENOSPC) at each place it can strike. No ROS process."""

from __future__ import annotations

import errno
import os
import struct
import zlib
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
import zstandard
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk, DataEnd, Footer, Message, MessageIndex, SummaryOffset
from mcap.stream_reader import StreamReader
from rosbags.highlevel import AnyReader
from test_bag_core import FLOAT64, JAZZY, VECTOR3_STAMPED, float64_cdr, vector3_stamped_cdr

from auv_bag import qos
from auv_bag.writer import BagWriter, McapFile, SpaceReserve, compressor, minimal_tail, reserve_path

pytestmark = pytest.mark.timeout(60)

MAGIC = b"\x89MCAP0\r\n"
MESSAGE_RECORD = 1 + 8 + 2 + 4 + 8 + 8
"""A Message record without its data: opcode, length, channel id, sequence, log and publish time."""
CHUNK_RECORD = 1 + 8 + 8 + 8 + 8 + 4 + 4 + 8
"""A Chunk record of compression "" without its records: opcode, length, start and end time,
uncompressed size, CRC, the empty compression string, the records' length."""
FLOAT64_DATA = len(float64_cdr(0.0))


def index_record(entries: int) -> int:
    """A Message Index record's bytes: opcode, length, channel id, array length, (time, offset) pairs."""
    return 1 + 8 + 2 + 4 + 16 * entries


def walk(data: bytes) -> Iterator[tuple[int, int, int]]:
    """(offset, opcode, record length with its 9-byte prefix) of every record after the magic."""
    assert data[:8] == MAGIC and data[-8:] == MAGIC
    at = 8
    while at < len(data) - 8:
        opcode, length = struct.unpack_from("<BQ", data, at)
        yield at, opcode, 9 + length
        at += 9 + length
    assert at == len(data) - 8


def placed(path: Path) -> list[tuple[int, int, object]]:
    """(offset, length, record) of every record, the records as the mcap library parses them
    (chunks not broken up, every CRC checked)."""
    data = path.read_bytes()
    with open(path, "rb") as f:
        records = list(StreamReader(f, emit_chunks=True, validate_crcs=True).records)
    spots = list(walk(data))
    assert len(spots) == len(records)
    return [(at, n, r) for (at, _op, n), r in zip(spots, records, strict=True)]


def messages(path: Path) -> list[Message]:
    with open(path, "rb") as f:
        return [r for r in StreamReader(f, validate_crcs=True).records if isinstance(r, Message)]


def one_topic_file(path: Path, **kw) -> McapFile:
    f = McapFile(path, compression="none", **kw)
    f.add_schema(1, FLOAT64, "ros2msg", b"float64 data\n")
    f.add_channel(1, "/a", "cdr", 1, {"offered_qos_profiles": qos.profiles_yaml([qos.make_profile()])})
    return f


def test_every_record_is_where_the_summary_and_the_footer_say(tmp_path):
    path = tmp_path / "x.mcap"
    f = one_topic_file(path)
    f.add_schema(2, VECTOR3_STAMPED, "ros2msg", b"x")
    f.add_channel(2, "/b", "cdr", 2, {})
    for i in range(3):
        f.write(1, 100 + i, float64_cdr(i), 50 + i, sequence=7 + i)
        f.write(2, 200 + i, vector3_stamped_cdr(i), 200 + i)
        f.flush()
    f.close({"rosbag2": {"serialized_metadata": "x: 1"}})
    data = path.read_bytes()
    records = placed(path)
    at = {type(r).__name__: [] for _a, _n, r in records}
    for a, n, r in records:
        at[type(r).__name__].append((a, n, r))
    footer = at["Footer"][0][2]
    assert records[-1][2] is footer and isinstance(records[-2][2], SummaryOffset)
    summary_start = next(a for a, _n, r in records if isinstance(r, DataEnd)) + 13
    assert footer.summary_start == summary_start
    assert footer.summary_offset_start == at["SummaryOffset"][0][0]
    end_of_offset_start = records[-1][0] + 1 + 8 + 8 + 8
    assert footer.summary_crc == zlib.crc32(data[summary_start:end_of_offset_start])
    assert at["DataEnd"][0][2].data_section_crc == 0
    groups = {}
    for a, n, r in records:
        if a >= summary_start and not isinstance(r, SummaryOffset | Footer):
            start, length = groups.get(r.__class__.__name__, (a, 0))
            groups[r.__class__.__name__] = (start, length + n)
    offsets = {r.group_opcode: (r.group_start, r.group_length) for _a, _n, r in at["SummaryOffset"]}
    assert offsets == {Opcode.SCHEMA: groups["Schema"], Opcode.CHANNEL: groups["Channel"],
                       Opcode.STATISTICS: groups["Statistics"], Opcode.CHUNK_INDEX: groups["ChunkIndex"],
                       Opcode.METADATA_INDEX: groups["MetadataIndex"]}
    after = {}  # chunk offset -> the message indexes that follow it
    for a, n, r in records:
        if isinstance(r, Chunk):
            chunk = after.setdefault(a, (n, []))
        elif isinstance(r, MessageIndex):
            chunk[1].append((a, n, r))
    chunk_indexes = [r for _a, _n, r in at["ChunkIndex"]]
    assert len(chunk_indexes) == len(after) == 3
    for (a, (n, mine)), ci in zip(after.items(), chunk_indexes, strict=True):
        assert (ci.chunk_start_offset, ci.chunk_length) == (a, n)
        assert ci.message_index_offsets == {r.channel_id: ia for ia, _n, r in mine} and len(mine) == 2
        assert ci.message_index_length == sum(inn for _a, inn, _r in mine)
        assert ci.compression == "" and ci.compressed_size == ci.uncompressed_size
    stats = at["Statistics"][0][2]
    assert (stats.message_count, stats.message_start_time, stats.message_end_time) == (6, 100, 202)
    assert stats.channel_message_counts == {1: 3, 2: 3} and stats.chunk_count == 3
    meta_at, meta_len, _meta = at["Metadata"][0]
    index = at["MetadataIndex"][0][2]
    assert (index.offset, index.length, index.name) == (meta_at, meta_len, "rosbag2")
    got = [(m.channel_id, m.sequence, m.log_time, m.publish_time) for m in messages(path)]
    assert got == [(c, s, t, p) for i in range(3) for c, s, t, p in ((1, 7 + i, 100 + i, 50 + i),
                                                                     (2, 0, 200 + i, 200 + i))]


def test_the_statistics_of_a_file_without_messages_and_one_at_time_zero(tmp_path):
    empty = one_topic_file(tmp_path / "e.mcap")
    empty.close()
    zero = one_topic_file(tmp_path / "z.mcap")
    zero.write(1, 0, float64_cdr(1.0), 0)
    zero.write(1, 0, float64_cdr(2.0), 0)
    zero.close()
    for path, count in ((tmp_path / "e.mcap", 0), (tmp_path / "z.mcap", 2)):
        with open(path, "rb") as f:
            s = make_reader(f).get_summary()
        st = s.statistics
        assert (st.message_count, st.schema_count, st.channel_count, st.attachment_count,
                st.metadata_count, st.chunk_count) == (count, 1, 1, 0, 0, min(count, 1))
        assert (st.message_start_time, st.message_end_time) == (0, 0)
        assert st.channel_message_counts == ({1: 2} if count else {})
        assert [(c.message_start_time, c.message_end_time) for c in s.chunk_indexes] == [(0, 0)] * min(count, 1)
    with open(tmp_path / "e.mcap", "rb") as f:
        groups = {r.group_opcode for r in StreamReader(f).records if isinstance(r, SummaryOffset)}
    assert groups == {Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS}


def test_an_empty_group_before_a_full_one_leaves_only_itself_out(tmp_path):
    f = one_topic_file(tmp_path / "m.mcap")
    f.close({"rosbag2": {"serialized_metadata": ""}})
    with open(tmp_path / "m.mcap", "rb") as fh:
        assert [m.name for m in make_reader(fh).iter_metadata()] == ["rosbag2"]
        fh.seek(0)
        groups = {r.group_opcode for r in StreamReader(fh).records if isinstance(r, SummaryOffset)}
    assert groups == {Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS, Opcode.METADATA_INDEX}


def test_a_chunk_is_closed_by_the_message_that_fills_it(tmp_path):
    record = MESSAGE_RECORD + FLOAT64_DATA
    f = one_topic_file(tmp_path / "c.mcap", chunk_size=2 * record)
    for i in range(5):
        f.write(1, i, float64_cdr(i), i)
        assert f.pending_count == (i + 1) % 2
    assert f.pending_count == 1
    f.flush()
    assert f.pending_count == 0
    for i in range(2):
        f.write(1, 10 + i, b"", 0)  # 31-byte records: two wait in a chunk of 86 bytes
    assert f.pending_count == 2
    f.close()
    with open(tmp_path / "c.mcap", "rb") as fh:
        chunks = make_reader(fh).get_summary().chunk_indexes
    assert [c.uncompressed_size for c in chunks] == [2 * record, 2 * record, record, 2 * MESSAGE_RECORD]
    assert [c.chunk_length for c in chunks] == [CHUNK_RECORD + c.uncompressed_size for c in chunks]


def test_a_log_time_beyond_int64_is_kept(tmp_path):
    f = one_topic_file(tmp_path / "t.mcap")
    t = 2**63 + 5
    f.write(1, t, float64_cdr(1.0), t)
    f.close()
    assert [m.log_time for m in messages(tmp_path / "t.mcap")] == [t]
    with open(tmp_path / "t.mcap", "rb") as fh:
        assert make_reader(fh).get_summary().statistics.message_end_time == t


def test_a_file_is_zstd_at_its_default_level_and_an_unknown_compression_is_named(tmp_path):
    f = McapFile(tmp_path / "z.mcap")
    f.add_schema(1, FLOAT64, "ros2msg", b"float64 data\n")
    f.add_channel(1, "/a", "cdr", 1, {})
    for i in range(2000):
        f.write(1, i * 1_000_003, float64_cdr(i % 7), i)
    f.close()
    with open(tmp_path / "z.mcap", "rb") as fh:
        chunks = [r for r in StreamReader(fh, emit_chunks=True).records if isinstance(r, Chunk)]
    assert [c.compression for c in chunks] == ["zstd"]
    raw = zstandard.ZstdDecompressor().decompress(chunks[0].data, max_output_size=chunks[0].uncompressed_size)
    assert chunks[0].data == zstandard.ZstdCompressor().compress(raw)  # zstd's default level, 3
    with pytest.raises(ValueError) as err:
        compressor("bz2")
    assert str(err.value) == "unknown compression 'bz2'; expected one of zstd, lz4, none"


def test_the_minimal_tail_is_a_data_end_and_an_empty_footer():
    data_end = bytes([Opcode.DATA_END]) + (4).to_bytes(8, "little") + bytes(4)
    footer = bytes([Opcode.FOOTER]) + (20).to_bytes(8, "little") + bytes(20)
    assert minimal_tail() == data_end + footer + MAGIC


def estimate_and_tail(f: McapFile) -> tuple[int, int]:
    """The file's summary estimate, then the bytes close() adds (no metadata records)."""
    estimate, before = f.summary_size, f.written
    f.close()
    return estimate, f.written - before


def test_the_summary_estimate_is_never_short(tmp_path):
    """The reserve is sized from summary_size: it must cover the tail close() writes, for the
    smallest file (one schema, one channel, nothing else) and for one of many channels whose
    chunks each index them all."""
    small = McapFile(tmp_path / "small.mcap", compression="none")
    small.add_schema(1, FLOAT64, "ros2msg", b"float64 data\n")
    small.add_channel(1, "/a", "cdr", 1, {})
    estimate, tail = estimate_and_tail(small)
    assert estimate >= tail
    f = McapFile(tmp_path / "s.mcap", compression="none", chunk_size=10**6)
    for s in range(1, 4):
        f.add_schema(s, f"pkg/msg/T{s}", "ros2msg", b"int8 x\n" * s)
    for c in range(1, 60):
        f.add_channel(c, f"/topic/{c}", "cdr", 1 + c % 3, {"k": "v" * (c % 5)})
    for k in range(2):
        for c in range(1, 60):
            f.write(c, k, b"\x00" * 4, k)
        f.flush()
    estimate, tail = estimate_and_tail(f)
    assert estimate >= tail


def test_default_sequence_and_publish_time_and_a_given_one(tmp_path):
    writer = BagWriter(tmp_path / "p")
    a = writer.add_topic("/a", FLOAT64)
    writer.write(a, 10, float64_cdr(1.0))
    writer.write(a, 20, float64_cdr(2.0), publish_time=5, sequence=9)
    writer.close()
    got = [(m.log_time, m.publish_time, m.sequence) for m in messages(tmp_path / "p" / "p_0.mcap")]
    assert got == [(10, 10, 0), (20, 5, 9)]


def open_paths() -> list[str]:
    """What this process's file descriptors point at."""
    out = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            out.append(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:  # the listing's own descriptor, closed by now
            pass
    return out


def test_files_have_mode_644_and_no_descriptor_stays_open(tmp_path):
    old = os.umask(0)
    try:
        writer = BagWriter(tmp_path / "m", max_bag_duration=1)
        a = writer.add_topic("/a", FLOAT64)
        assert reserve_path(tmp_path / "m").stat().st_mode & 0o777 == 0o644
        for i in range(3):
            writer.write(a, i, float64_cdr(i))
        writer.close()
    finally:
        os.umask(old)
    files = sorted((tmp_path / "m").glob("*.mcap"))
    assert len(files) == 3 and {p.stat().st_mode & 0o777 for p in files} == {0o644}
    assert not [p for p in open_paths() if p.startswith(str(tmp_path))]


def test_a_closed_file_may_be_discarded_twice(tmp_path):
    f = one_topic_file(tmp_path / "d.mcap")
    f.close()
    f.discard()
    f.discard()
    assert not (tmp_path / "d.mcap").exists()


def test_the_reserve_grows_in_64_kib_steps_and_is_given_back(tmp_path, monkeypatch):
    path = tmp_path / ".r.reserve"
    SpaceReserve(tmp_path / ".never.reserve").release()  # never held: nothing to give back
    reserve = SpaceReserve(path)
    reserve.ensure(1)
    assert (reserve.size, path.stat().st_size) == (65536, 65536)
    reserve.ensure(65536)
    assert path.stat().st_size == 65536
    reserve.ensure(65537)
    assert (reserve.size, path.stat().st_size) == (131072, 131072)
    reserve.ensure(10)
    assert reserve.size == 131072
    reserve.release()
    assert reserve.size == 0 and not path.exists()
    reserve.ensure(1)
    assert path.stat().st_size == 65536
    reserve.release()

    def unsupported(fd, offset, length):
        raise OSError(errno.EOPNOTSUPP, "not supported")

    monkeypatch.setattr(os, "posix_fallocate", unsupported)
    reserve.ensure(100)
    reserve.ensure(70000)
    assert (reserve.size, path.stat().st_size) == (131072, 131072)
    assert path.read_bytes() == bytes(131072)

    def full(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "posix_fallocate", full)
    with pytest.raises(OSError, match="No space left"):
        reserve.ensure(200000)
    assert reserve.size == 131072
    reserve.release()


def test_the_reserve_holds_what_closing_writes(tmp_path):
    """Summary, the rosbag2 metadata record and metadata.yaml fit in the reserve whatever the
    bag's size: 40 topics (a long metadata.yaml), then 1500 one-message chunks (a long summary)."""
    bag = tmp_path / "r"
    writer = BagWriter(bag, chunk_size=1, compression="none")
    ids = [writer.add_topic(f"/t{i}", FLOAT64, [qos.make_profile()]) for i in range(40)]
    for k in range(1500):
        writer.write(ids[k % 40], k, float64_cdr(k))
    held = reserve_path(bag).stat().st_size
    before = (bag / "r_0.mcap").stat().st_size
    writer.close()
    closing = (bag / "r_0.mcap").stat().st_size - before + (bag / "metadata.yaml").stat().st_size
    assert held >= closing > 65536


def test_the_bag_folder_may_exist_empty_or_be_deep_but_not_hold_files(tmp_path):
    (tmp_path / "e").mkdir()
    BagWriter(tmp_path / "e").close()
    BagWriter(tmp_path / "x" / "y" / "deep").close()
    assert (tmp_path / "x" / "y" / "deep" / "deep_0.mcap").is_file()
    with pytest.raises(FileExistsError) as err:
        BagWriter(tmp_path / "e")
    assert str(err.value) == f"bag directory {tmp_path / 'e'} exists and is not empty"


def test_a_closed_writer_refuses_more(tmp_path):
    writer = BagWriter(tmp_path / "c")
    writer.add_topic("/a", FLOAT64)
    writer.close()
    for call in (lambda: writer.add_topic("/b", FLOAT64), writer.flush):
        with pytest.raises(RuntimeError) as err:
            call()
        assert str(err.value) == "bag writer is closed"


def test_schema_ids_from_one_and_the_jazzy_hash_and_the_format_of_each_topic(tmp_path):
    bag = tmp_path / "h"
    writer = BagWriter(bag)
    writer.add_topic("/a", FLOAT64)
    writer.add_topic("/b", VECTOR3_STAMPED, type_hash="RIHS01_given")
    writer.add_topic("/c", FLOAT64, serialization_format="json")
    writer.close()
    with open(bag / "h_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert {i: s.name for i, s in summary.schemas.items()} == {1: FLOAT64, 2: VECTOR3_STAMPED}
    channels = {c.topic: (c.id, c.schema_id, c.message_encoding, c.metadata["topic_type_hash"])
                for c in summary.channels.values()}
    jazzy = JAZZY.hash_rihs01(FLOAT64)
    assert channels == {"/a": (1, 1, "cdr", jazzy), "/b": (2, 2, "cdr", "RIHS01_given"),
                        "/c": (3, 1, "json", jazzy)}
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert [(t["topic_metadata"]["serialization_format"], t["topic_metadata"]["type_description_hash"])
            for t in doc["topics_with_message_count"]] == [("cdr", jazzy), ("cdr", "RIHS01_given"),
                                                           ("json", jazzy)]


def yaml_numbers(bag: Path) -> dict:
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {"start": doc["starting_time"]["nanoseconds_since_epoch"], "duration": doc["duration"]["nanoseconds"],
            "count": doc["message_count"],
            "topics": {t["topic_metadata"]["name"]: t["message_count"] for t in doc["topics_with_message_count"]},
            "files": [(f["path"], f["starting_time"]["nanoseconds_since_epoch"], f["duration"]["nanoseconds"],
                       f["message_count"]) for f in doc["files"]]}


def test_metadata_yaml_numbers_by_hand_a_silent_topic_and_an_empty_bag(tmp_path):
    bag = tmp_path / "n"
    writer = BagWriter(bag, max_bag_duration=250)
    a, b = writer.add_topic("/a", FLOAT64), writer.add_topic("/b", FLOAT64)
    writer.add_topic("/silent", FLOAT64)
    for t in range(0, 700, 100):  # files [0, 100, 200], [300, 400, 500], [600]
        writer.write(a if t % 200 else b, 1000 + t, float64_cdr(t))
    writer.close()
    assert yaml_numbers(bag) == {
        "start": 1000, "duration": 600, "count": 7, "topics": {"/a": 3, "/b": 4, "/silent": 0},
        "files": [("n_0.mcap", 1000, 200, 3), ("n_1.mcap", 1300, 200, 3), ("n_2.mcap", 1600, 0, 1)]}
    BagWriter(tmp_path / "e").close()
    assert yaml_numbers(tmp_path / "e") == {"start": 0, "duration": 0, "count": 0, "topics": {},
                                           "files": [("e_0.mcap", 0, 0, 0)]}


def test_a_duration_split_counts_from_a_first_message_at_time_zero(tmp_path):
    bag = tmp_path / "z"
    writer = BagWriter(bag, max_bag_duration=250)
    a = writer.add_topic("/a", FLOAT64)
    for t in range(0, 700, 100):
        writer.write(a, t, float64_cdr(t))
    writer.close()
    assert [f[1:] for f in yaml_numbers(bag)["files"]] == [(0, 200, 3), (300, 200, 3), (600, 0, 1)]


def test_the_open_files_flushed_messages_count_in_the_metadata(tmp_path):
    bag = tmp_path / "o"
    writer = BagWriter(bag, max_bag_duration=250)
    a, b = writer.add_topic("/a", FLOAT64), writer.add_topic("/b", FLOAT64)
    for t in range(0, 500, 100):  # /a at 0, 100, 200 (the first file) and 300, /b at 400 (only the open one)
        writer.write(a if t < 400 else b, t, float64_cdr(t))
    writer.flush()
    meta = writer.metadata()
    assert {t.name: t.message_count for t in meta.topics} == {"/a": 4, "/b": 1}
    assert [(f.path, f.message_count) for f in meta.files] == [("o_0.mcap", 3), ("o_1.mcap", 2)]
    assert writer.message_count == 5 and writer.files == [bag / "o_0.mcap", bag / "o_1.mcap"]
    writer.close()


def test_a_size_split_comes_when_the_estimate_reaches_the_limit(tmp_path):
    """The split rule at its boundary: a limit equal to the estimate after the first message
    splits before the second (the estimate is the file's size plus its metadata record's room)."""
    probe = BagWriter(tmp_path / "probe")
    a = probe.add_topic("/a", FLOAT64)
    probe.write(a, 0, float64_cdr(0.0))
    limit = probe._file.size + probe._metadata_room
    probe.close()
    for max_size, files in ((limit, 2), (limit + 1, 1)):
        bag = tmp_path / f"s{max_size}"
        writer = BagWriter(bag, max_bag_size=max_size)
        a = writer.add_topic("/a", FLOAT64)
        writer.write(a, 0, float64_cdr(0.0))
        writer.write(a, 1, float64_cdr(1.0))
        writer.close()
        assert len(yaml_numbers(bag)["files"]) == files


class FullDisk:
    """A folder of ``capacity`` bytes: os.write writes what fits, then fails with ENOSPC, and
    posix_fallocate fails when the space is not there (as a full file system does)."""

    def __init__(self, monkeypatch, folder: Path, capacity: int) -> None:
        self.folder, self.capacity = folder, capacity
        self._write, self._fallocate = os.write, os.posix_fallocate
        monkeypatch.setattr(os, "write", self.write)
        monkeypatch.setattr(os, "posix_fallocate", self.fallocate)

    def _ours(self, fd: int) -> bool:
        try:
            return Path(os.readlink(f"/proc/self/fd/{fd}")).parent == self.folder
        except OSError:
            return False

    def room(self) -> int:
        return self.capacity - sum(f.stat().st_size for f in self.folder.iterdir() if f.is_file())

    def write(self, fd: int, data) -> int:
        if not self._ours(fd):
            return self._write(fd, data)
        room = self.room()
        if room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return self._write(fd, bytes(data[:room]))

    def fallocate(self, fd: int, offset: int, length: int) -> None:
        if self._ours(fd) and offset + length - os.fstat(fd).st_size > self.room():
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self._fallocate(fd, offset, length)


def test_a_full_disk_ends_the_file_with_its_summary_when_the_torn_group_freed_room(tmp_path, monkeypatch):
    """One flushed chunk of 50 messages, then a second whose group the disk cuts 2500 bytes in:
    the cut is undone and the summary fits in what it freed."""
    path = tmp_path / "f.mcap"
    f = one_topic_file(path, chunk_size=10**6)
    head = f.written
    group = CHUNK_RECORD + 50 * (MESSAGE_RECORD + FLOAT64_DATA) + index_record(50)
    FullDisk(monkeypatch, tmp_path, head + group + 2500)
    for i in range(50):
        f.write(1, i, float64_cdr(i), i)
    f.flush()
    for i in range(50, 100):
        f.write(1, i, float64_cdr(i), i)
    with pytest.raises(OSError, match="No space left"):
        f.flush()
    f.close_after_error()
    assert [m.data for m in messages(path)] == [float64_cdr(i) for i in range(50)]
    with open(path, "rb") as fh:
        summary = make_reader(fh, validate_crcs=True).get_summary()
    assert summary.statistics.message_count == 50 and len(summary.chunk_indexes) == 1
    assert path.stat().st_size <= head + group + 2500


def test_a_full_disk_ends_the_file_with_the_minimal_tail_when_the_summary_does_not_fit(tmp_path, monkeypatch):
    """One-message chunks; the disk cuts the third group 100 bytes in: less than the summary
    (the channel's QoS text alone is longer), enough for the minimal tail."""
    path = tmp_path / "f.mcap"
    f = one_topic_file(path, chunk_size=1)
    head = f.written
    group = CHUNK_RECORD + MESSAGE_RECORD + FLOAT64_DATA + index_record(1)
    FullDisk(monkeypatch, tmp_path, head + 2 * group + 100)
    with pytest.raises(OSError, match="No space left"):
        for i in range(10):
            f.write(1, i, float64_cdr(i), i)
    f.close_after_error()
    data = path.read_bytes()
    assert len(data) == head + 2 * group + len(minimal_tail()) and data.endswith(minimal_tail())
    assert [m.data for m in messages(path)] == [float64_cdr(0), float64_cdr(1)]


def write_until_full(writer: BagWriter, topic: int, step: int = 1) -> int:
    """Messages given to the writer (at 1000 + step·i ns) before its write failed."""
    with pytest.raises(OSError, match="No space left") as err:
        for i in range(10**6):
            writer.write(topic, 1000 + step * i, float64_cdr(i))
    assert err.value.errno == errno.ENOSPC
    return i


def test_a_full_disk_leaves_a_bag_every_reader_reads_and_a_second_close_only_retries_the_yaml(
        tmp_path, monkeypatch):
    bag = tmp_path / "full"
    bag.mkdir()
    FullDisk(monkeypatch, bag, 200_000)
    writer = BagWriter(bag, chunk_size=4096, compression="none")
    topic = writer.add_topic("/a", FLOAT64, [qos.make_profile()])
    given = write_until_full(writer, topic)
    meta = writer.close_after_error()
    assert not reserve_path(bag).exists()
    with open(bag / "full_0.mcap", "rb") as f:
        summary = make_reader(f, validate_crcs=True).get_summary()
    count = summary.statistics.message_count
    per_chunk = -(-4096 // (MESSAGE_RECORD + FLOAT64_DATA))
    assert given - 2 * per_chunk <= count < given and count % per_chunk == 0
    with AnyReader([bag], default_typestore=JAZZY) as reader:
        values = [reader.deserialize(raw, c.msgtype).data for c, _t, raw in reader.messages()]
    assert values == [float(i) for i in range(count)]
    assert yaml_numbers(bag)["count"] == meta.message_count == count
    assert yaml_numbers(bag)["files"] == [("full_0.mcap", 1000, count - 1, count)]
    (bag / "metadata.yaml").unlink()
    assert writer.close_after_error().message_count == count
    assert yaml_numbers(bag)["count"] == count


def test_a_disk_full_as_a_split_opens_the_next_file_keeps_the_closed_ones(tmp_path, monkeypatch):
    bag = tmp_path / "s"
    real = os.write

    def no_second_file(fd: int, data) -> int:
        if os.readlink(f"/proc/self/fd/{fd}").endswith("s_1.mcap"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(os, "write", no_second_file)
    writer = BagWriter(bag, max_bag_duration=250)
    topic = writer.add_topic("/a", FLOAT64)
    assert write_until_full(writer, topic, step=100) == 3  # 1000, 1100, 1200 in s_0; 1300 opens s_1
    assert not (bag / "s_1.mcap").exists()
    meta = writer.close_after_error()
    assert [(f.path, f.message_count) for f in meta.files] == [("s_0.mcap", 3)]
    assert yaml_numbers(bag)["files"] == [("s_0.mcap", 1000, 200, 3)]


def test_an_uncompressed_bag_split_by_size_keeps_every_file_within_the_limit(tmp_path):
    """Uncompressed, the open chunk's estimate is its real size: only the margins keep the file,
    with its summary and rosbag2 metadata record, under max_bag_size."""
    bag = tmp_path / "u"
    writer = BagWriter(bag, compression="none", chunk_size=1024, max_bag_size=20_000)
    a = writer.add_topic("/a", FLOAT64)
    for i in range(3000):
        writer.write(a, i, float64_cdr(i))
    writer.close()
    sizes = [p.stat().st_size for p in sorted(bag.glob("*.mcap"))]
    assert len(sizes) > 5 and max(sizes) <= 20_000
    assert sum(f[3] for f in yaml_numbers(bag)["files"]) == 3000
