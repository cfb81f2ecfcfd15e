"""The recorder under bad endings: SIGKILL then ``bag reindex``, SIGTERM, a full disk;
and live splitting by size and by duration."""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from test_bag_support import TOPICS, expected_values, finish, log_text, processes, stop, wait_for

from auv_bag import metadata, reindex
from auv_bag.cli import add_bag_commands
from auv_bag.writer import BagWriter, reserve_path

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]

JAZZY = get_typestore(Stores.ROS2_JAZZY)


def values_by_topic(bag: Path) -> dict[str, list]:
    """Decoded test-publisher fields per topic, via rosbags on the directory."""
    out: dict[str, list] = {}
    with AnyReader([bag], default_typestore=JAZZY) as reader:
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            value = msg.data if conn.topic == "/auv/reference/yaw" else msg.header.stamp.sec
            out.setdefault(conn.topic, []).append(value)
    return out


def assert_prefixes(values: dict[str, list]) -> None:
    """Each topic holds messages 0, 1, ..., k-1 of the publisher: nothing lost in between."""
    for topic, seen in values.items():
        key = "data" if topic == "/auv/reference/yaw" else "sec"
        assert seen == [expected_values(topic, i)[key] for i in range(len(seen))], topic


def messages_in_complete_chunks(path: Path) -> int:
    """Count, with the mcap library's own stream reader, the messages of the chunks that
    are complete on disk (the reader stops with an error at the torn end)."""
    count = 0
    with open(path, "rb") as f, contextlib.suppress(McapError, EOFError, ValueError,
                                                    Exception):
        for record in StreamReader(f, skip_magic=False, emit_chunks=True).records:
            if isinstance(record, Chunk):
                count += sum(isinstance(r, Message) for r in breakup_chunk(record))
    return count


def cli(*argv: str) -> tuple[int, str]:
    parser = argparse.ArgumentParser()
    add_bag_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = args.func(args)
    return code, out.getvalue()


def test_sigkill_then_reindex_recovers_every_closed_chunk(tmp_path):
    bag = tmp_path / "killed"
    with processes(46, tmp_path) as procs:
        recorder = procs.recorder(bag, "--topics", *TOPICS, "--chunk-size", "4096",
                                  "--chunk-interval", "0", "--compression", "lz4")
        publisher = procs.publisher("--rate", "400", "--count", "100000")
        file = bag / "killed_0.mcap"
        wait_for(lambda: file.exists() and file.stat().st_size > 40_000, 30, "chunks on disk")
        recorder.send_signal(signal.SIGKILL)
        assert recorder.wait(timeout=10) == -signal.SIGKILL
        publisher.kill()
    assert not (bag / "metadata.yaml").exists()
    assert not reindex.has_footer(file) and reserve_path(bag).exists()
    expected = messages_in_complete_chunks(file)
    assert expected > 100
    code, out = cli("bag", "reindex", str(bag))
    assert code == 0 and "killed_0.mcap: repaired" in out
    assert not reserve_path(bag).exists()
    assert metadata.read(bag).message_count == expected
    values = values_by_topic(bag)
    assert sum(len(v) for v in values.values()) == expected
    assert sorted(values) == sorted(TOPICS)
    assert_prefixes(values)
    with AnyReader([file]) as lone:
        assert lone.message_count == expected


def test_sigterm_finishes_the_bag(tmp_path):
    bag = tmp_path / "term"
    with processes(47, tmp_path) as procs:
        recorder = procs.recorder(bag, "--regex", "^/auv/")
        publisher = procs.publisher("--rate", "200", "--count", "100")
        assert finish(publisher, 40) == 0, log_text(publisher)
        assert stop(recorder, signal.SIGTERM) == 0, log_text(recorder)
    assert reindex.has_footer(bag / "term_0.mcap")
    assert metadata.read(bag).message_count == 300
    assert_prefixes(values_by_topic(bag))


def test_live_split_by_size_and_by_duration(tmp_path):
    by_size, by_time = tmp_path / "by_size", tmp_path / "by_time"
    with processes(48, tmp_path) as procs:
        sized = procs.recorder(by_size, "--topics", *TOPICS, "--max-bag-size", "20000",
                               "--chunk-size", "2048", name="sized")
        timed = procs.recorder(by_time, "--topics", *TOPICS, "--max-bag-duration", "0.5",
                               name="timed")
        publisher = procs.publisher("--rate", "200", "--count", "400", "--subscribers", "2")
        assert finish(publisher, 40) == 0, log_text(publisher)
        assert stop(sized) == 0, log_text(sized)
        assert stop(timed) == 0, log_text(timed)
    for bag in (by_size, by_time):
        meta = metadata.read(bag)
        assert len(meta.files) >= 3, bag
        assert meta.relative_file_paths == [p.name for p in reindex.bag_files(bag)]
        assert meta.message_count == 1200
        values = values_by_topic(bag)
        assert all(len(v) == 400 for v in values.values())
        assert_prefixes(values)
    assert all(p.stat().st_size <= 20000 for p in reindex.bag_files(by_size))
    assert all(f.duration < 0.5e9 for f in metadata.read(by_time).files)


@contextlib.contextmanager
def small_tmpfs(path: Path, size: str) -> Iterator[Path]:
    path.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill up ({mounted.stderr.strip()}); needs root "
                    "and CAP_SYS_ADMIN")
    try:
        yield path
    finally:
        for _ in range(20):
            if subprocess.run(["umount", str(path)], capture_output=True).returncode == 0:
                break
            time.sleep(0.2)


def test_full_disk_writer_leaves_a_valid_bag(tmp_path):
    with small_tmpfs(tmp_path / "disk", "256k") as disk:
        writer = BagWriter(disk / "full", chunk_size=8192, compression="none")
        topic = writer.add_topic("/noise", "std_msgs/msg/String")
        with pytest.raises(OSError) as err:
            for i in range(100_000):
                text = f"{i:08d}" * 50
                writer.write(topic, i, b"\x00\x01\x00\x00" + (len(text) + 1).to_bytes(4, "little")
                             + text.encode() + b"\x00")
        assert "No space left" in str(err.value)
        meta = writer.close_after_error()
        with AnyReader([disk / "full"]) as reader:
            assert reader.message_count == meta.message_count > 100
            data = [JAZZY.deserialize_cdr(raw, c.msgtype).data for c, _t, raw in reader.messages()]
        assert data == [f"{i:08d}" * 50 for i in range(meta.message_count)]


def test_full_disk_stops_the_recorder_with_a_readable_bag(tmp_path):
    with small_tmpfs(tmp_path / "disk", "1m") as disk:
        bag = disk / "full"
        with processes(49, tmp_path) as procs:
            recorder = procs.recorder(bag, "--topics", *TOPICS, "--compression", "none",
                                      "--chunk-size", "16384")
            publisher = procs.publisher("--rate", "300", "--count", "100000",
                                        "--frame-bytes", "1000")
            code = finish(recorder, 40)
            publisher.kill()
            log = log_text(recorder)
        assert code == 1, log
        assert "disk full" in log and "the bag is readable" in log
        meta = metadata.read(bag)
        values = values_by_topic(bag)
        assert sum(len(v) for v in values.values()) == meta.message_count > 50
        assert_prefixes(values)
        with open(bag / "full_0.mcap", "rb") as f:
            summary = make_reader(f).get_summary()
        assert summary.statistics.message_count == meta.message_count
        assert summary.chunk_indexes, "the space reserve left room for the full summary"
        assert not reserve_path(bag).exists()
        shutil.rmtree(bag)
