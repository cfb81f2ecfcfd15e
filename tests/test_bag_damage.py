"""Damaged bags and bad input, offline: what reindex finds in a corrupt chunk, the one-line
errors of ``auv play`` and ``auv record``, rosbag2's empty schema for an unknown type, and
the recorder's loss counting (:mod:`auv_bag.losses`).

Bags are written with the project's own writer, then damaged byte by byte.
"""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, ChunkIndex, Message
from mcap.stream_reader import breakup_chunk
from rosbags.highlevel import AnyReader
from test_bag_core import FLOAT64, float64_cdr, unclosed_bag, write_bag
from test_bag_crash import cli

from auv_bag import info, losses, metadata, reader, reindex
from auv_bag.writer import BagWriter

pytestmark = pytest.mark.timeout(120)


def chunk_indexes(file: Path) -> list:
    with open(file, "rb") as f:
        return list(make_reader(f).get_summary().chunk_indexes)


def chunk_messages(file: Path, index: ChunkIndex) -> dict[str, list[int]]:
    """Log times by topic of the messages in one chunk (read before it is damaged)."""
    with open(file, "rb") as f:
        channels = make_reader(f).get_summary().channels
        f.seek(index.chunk_start_offset + 9)
        chunk = Chunk.read(ReadDataStream(f))
    out: dict[str, list[int]] = {}
    for record in breakup_chunk(chunk):
        if isinstance(record, Message):
            out.setdefault(channels[record.channel_id].topic, []).append(record.log_time)
    return out


def damage(file: Path, offset: int) -> None:
    """Flip bits of two bytes at ``offset`` (inside a chunk's compressed data)."""
    data = bytearray(file.read_bytes())
    data[offset] ^= 0xFF
    data[offset - 7] ^= 0x5A
    file.write_bytes(bytes(data))


def corrupt_middle_chunk(file: Path) -> dict[str, list[int]]:
    """Damage the middle chunk's data; the log times by topic of the messages it held."""
    index = chunk_indexes(file)
    middle = index[len(index) // 2]
    lost = chunk_messages(file, middle)
    damage(file, middle.chunk_start_offset + middle.chunk_length - 16)
    return lost


def auv(*argv: str) -> subprocess.CompletedProcess:
    """The ``auv`` command as a user runs it (a fresh process: tracebacks would show)."""
    return subprocess.run([sys.executable, "-m", "auv_bringup.cli", *argv], capture_output=True, text=True,
                          timeout=60)


def assert_one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    err = proc.stderr.strip()
    assert proc.returncode != 0, proc
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, err


@pytest.mark.parametrize("compression", ["none", "zstd", "lz4"])
def test_reindex_names_what_a_corrupt_chunk_of_a_closed_file_lost(tmp_path, compression):
    bag = write_bag(tmp_path / compression, n=400, compression=compression, chunk_size=2048)
    file = bag / f"{compression}_0.mcap"
    lost = corrupt_middle_chunk(file)
    code, out = cli("bag", "reindex", str(bag))
    assert code == 1, out
    assert f"{file.name}: corrupt, {800 - sum(map(len, lost.values()))} messages" in out, out
    assert "intact" not in out and "(it said 800)" in out and reindex.LOST_KEY in out, out
    for topic, times in lost.items():
        assert f"{topic} {len(times)} (log time {min(times) * 1e-9:.3f}-{max(times) * 1e-9:.3f} s)" in out, out
    meta = metadata.read(bag)
    assert f"Lost (corrupt):    /a {len(lost['/a'])}, /b {len(lost['/b'])}" in info.format_info(info.bag_info(bag))
    recorded = json.loads(meta.custom_data[reindex.LOST_KEY])
    assert {t: e["count"] for t, e in recorded.items()} == {t: len(v) for t, v in lost.items()}
    kept = [m.log_time for m in reader.iter_messages(bag)]
    assert len(kept) == meta.message_count == 800 - sum(map(len, lost.values()))
    assert not set(kept) & {t for v in lost.values() for t in v}
    with AnyReader([bag]) as other:
        assert other.message_count == meta.message_count
    code, again = cli("bag", "reindex", str(bag))
    assert code == 1 and f"{file.name}: corrupt" in again, again


def test_reindex_of_a_torn_file_with_a_corrupt_chunk_keeps_the_rest(tmp_path):
    torn = unclosed_bag(tmp_path / "t", 900)
    index = reindex.scan(torn).chunk_indexes
    middle = index[len(index) // 2]
    damage(torn, middle.chunk_start_offset + middle.chunk_length - 16)
    meta, (report,) = reindex.reindex_bag(torn.parent)
    assert report.state == "corrupt" and report.repaired
    lost = report.lost["/a"]
    closed = sum(c.message_end_time - c.message_start_time + 1 for c in index)
    assert lost.count == middle.message_end_time - middle.message_start_time + 1
    assert (lost.first, lost.last) == (middle.message_start_time, middle.message_end_time)
    assert meta.message_count == closed - lost.count
    assert [m.data for m in reader.iter_messages(torn.parent)] == [
        float64_cdr(t - 10) for c in index if c is not middle
        for t in range(c.message_start_time, c.message_end_time + 1)]


def test_reindex_of_a_closed_file_whose_records_stop_parsing(tmp_path):
    """A chunk whose length field is smashed: the records after it cannot be found, and the
    old summary says how many messages they held."""
    bag = write_bag(tmp_path / "f", n=400, compression="lz4", chunk_size=2048)
    file = bag / "f_0.mcap"
    index = chunk_indexes(file)
    cut = index[len(index) // 2]
    before = sum(len(t) for c in index[:len(index) // 2] for t in chunk_messages(file, c).values())
    data = bytearray(file.read_bytes())
    data[cut.chunk_start_offset + 1:cut.chunk_start_offset + 9] = (2**40).to_bytes(8, "little")
    file.write_bytes(bytes(data))
    meta, (report,) = reindex.reindex_bag(bag)
    assert report.state == "corrupt" and "do not parse" in report.corrupt[0]
    assert report.message_count == meta.message_count == before
    assert sum(e.count for e in report.lost.values()) == 800 - before
    assert report.lost["/a"].first == cut.message_start_time
    assert reindex.reindex_bag(bag)[1][0].state == "intact"
    assert reindex.LOST_KEY in metadata.read(bag).custom_data


def test_play_refuses_a_truncated_a_missing_and_a_sqlite3_bag_in_one_line(tmp_path):
    truncated = write_bag(tmp_path / "trunc", n=50)
    file = truncated / "trunc_0.mcap"
    file.write_bytes(file.read_bytes()[:-100])
    assert_one_line_error(auv("play", str(truncated)), "truncated", "auv bag reindex")
    missing = write_bag(tmp_path / "gone", n=10)
    (missing / "gone_0.mcap").unlink()
    assert_one_line_error(auv("play", str(missing)), "gone_0.mcap", "missing")
    db3 = tmp_path / "db" / "db_0.db3"
    db3.parent.mkdir()
    sqlite3.connect(db3).execute("CREATE TABLE messages (id INTEGER)").connection.commit()
    assert_one_line_error(auv("play", str(db3)), "sqlite3")
    meta = metadata.read(write_bag(tmp_path / "m", n=1))
    meta.storage_identifier, meta.files = "sqlite3", [metadata.FileInfo("db_0.db3")]
    metadata.write(db3.parent, meta)
    assert_one_line_error(auv("play", str(db3.parent)), "storage 'sqlite3'")
    assert_one_line_error(auv("play", str(tmp_path / "nowhere")), "no bag")


def test_record_refuses_a_bad_regex_in_one_line(tmp_path):
    proc = auv("record", "-o", str(tmp_path / "r"), "--regex", "(")
    assert_one_line_error(proc, "--regex '('", "not a regular expression")
    assert proc.returncode == 2 and not (tmp_path / "r").exists()
    assert_one_line_error(auv("record", "--all", "-o", str(tmp_path / "x"), "--exclude", "[a-"), "--exclude")


def test_reading_a_corrupt_chunk_is_a_bag_error(tmp_path):
    bag = write_bag(tmp_path / "c", n=400, compression="none", chunk_size=2048)
    corrupt_middle_chunk(bag / "c_0.mcap")
    with pytest.raises(reader.BagError, match="c_0.mcap: unreadable .*crc validation failed"):
        list(reader.iter_messages(bag))


def test_an_unknown_type_gets_rosbag2s_empty_schema(tmp_path):
    writer = BagWriter(tmp_path / "u")
    known = writer.add_topic("/known", FLOAT64)
    unknown = writer.add_topic("/unknown", "no_such_pkg/msg/Thing")
    writer.add_topic("/unknown2", "no_such_pkg/msg/Thing")
    for i in range(5):
        writer.write(known, 10 + i, float64_cdr(i))
        writer.write(unknown, 10 + i, b"\x00\x01\x00\x00\x01\x02\x03\x04")
    writer.close()
    with open(tmp_path / "u" / "u_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    schemas = {c.topic: summary.schemas.get(c.schema_id) for c in summary.channels.values()}
    empty = schemas["/unknown"]
    assert empty is not None and empty.id != 0 and schemas["/unknown2"] is empty
    assert (empty.name, empty.encoding, empty.data) == ("no_such_pkg/msg/Thing", "", b"")
    assert schemas["/known"].encoding == "ros2msg"
    assert {t.name: t.type for t in metadata.read(tmp_path / "u").topics}["/unknown"] == "no_such_pkg/msg/Thing"
    assert {m.topic: m.type for m in reader.iter_messages(tmp_path / "u")}["/unknown"] == "no_such_pkg/msg/Thing"


def test_sequence_gaps_count_what_never_arrived():
    gaps = losses.sequence_gaps([("/a", n) for n in (5, 6, 9, 10, 14)] + [("/b", 1), ("/b", 2)]
                                + [("/m", 3), ("/m", 1)] + [("/z", 0)])
    assert (gaps["/a"].lost, gaps["/a"].ranges, gaps["/a"].received) == (5, [(7, 8), (11, 13)], 5)
    assert "5 lost" in gaps["/a"].describe() and "7-8, 11-13" in gaps["/a"].describe()
    assert gaps["/b"].lost == 0 and gaps["/b"].checked
    assert not gaps["/m"].checked and not gaps["/z"].checked
    data = losses.custom_data(gaps)
    assert json.loads(data[losses.LOST_KEY]) == {"/a": 5, "/b": 0}
    assert json.loads(data[losses.UNCHECKED_KEY]) == ["/m", "/z"]


def test_the_recorders_counts_go_into_metadata_yaml(tmp_path):
    writer = BagWriter(tmp_path / "l")
    topic = writer.add_topic("/a", FLOAT64)
    writer.write(topic, 1, float64_cdr(1.0))
    writer.custom_data.update(losses.custom_data({"/a": losses.sequence_gaps([("/a", 1), ("/a", 4)])["/a"]}))
    writer.close()
    meta = metadata.read(tmp_path / "l")
    assert losses.recorded_losses(meta) == {"/a": 2}
    assert "Lost (recorder):   /a 2" in info.format_info(info.bag_info(tmp_path / "l"))
    assert losses.recorded_losses(metadata.read(write_bag(tmp_path / "other", n=1))) is None
    with open(tmp_path / "l" / "l_0.mcap", "rb") as f:
        record = next(m for m in make_reader(f).iter_metadata() if m.name == "rosbag2")
    assert losses.LOST_KEY in record.metadata["serialized_metadata"]
