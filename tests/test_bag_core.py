"""Bag core without ROS processes: QoS text, schemas, metadata, writer, reader, reindex,
playback timing, topic selection and the CLI wiring."""

from __future__ import annotations

import argparse
import shutil
import struct
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from auv_bag import info, metadata, playback, qos, reader, reindex, schema, topics
from auv_bag.cli import add_bag_commands
from auv_bag.writer import BagWriter

pytestmark = pytest.mark.timeout(60)

JAZZY = get_typestore(Stores.ROS2_JAZZY)
FLOAT64 = "std_msgs/msg/Float64"
VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"
ROSBAG2_QOS_TEXT = """\
- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: automatic
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false"""


def float64_cdr(value: float) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<d", value)


def vector3_stamped_cdr(i: int) -> bytes:
    msg = JAZZY.types[VECTOR3_STAMPED](
        header=JAZZY.types["std_msgs/msg/Header"](
            stamp=JAZZY.types["builtin_interfaces/msg/Time"](sec=i, nanosec=7), frame_id="ned"),
        vector=JAZZY.types["geometry_msgs/msg/Vector3"](x=float(i), y=-1.0, z=0.5))
    return bytes(JAZZY.serialize_cdr(msg, VECTOR3_STAMPED))


def write_bag(path: Path, n: int = 500, **kwargs) -> Path:
    """Two topics, ``n`` messages each, 1 ms apart, in one or more files."""
    writer = BagWriter(path, **kwargs)
    a = writer.add_topic("/a", FLOAT64, [qos.make_profile(history="keep_last", depth=10)])
    b = writer.add_topic("/b", VECTOR3_STAMPED, [qos.make_profile()])
    for i in range(n):
        writer.write(a, 1_000_000_000 + 2 * i * 1_000_000, float64_cdr(i))
        writer.write(b, 1_000_000_000 + (2 * i + 1) * 1_000_000, vector3_stamped_cdr(i))
    writer.close()
    return path


def rosbags_values(path: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    with AnyReader([path], default_typestore=JAZZY) as bag:
        for conn, _t, raw in bag.messages():
            msg = bag.deserialize(raw, conn.msgtype)
            out.setdefault(conn.topic, []).append(
                msg.data if conn.msgtype == FLOAT64 else msg.vector.x)
    return out


def test_qos_text_is_rosbag2_jazzy():
    profile = qos.make_profile(history="keep_last", depth=10)
    assert qos.profiles_yaml([profile]) == ROSBAG2_QOS_TEXT
    assert qos.profiles_yaml([]) == "[]"
    assert qos.parse_profiles(ROSBAG2_QOS_TEXT) == [profile]


def test_qos_reads_version_8_integers_and_foxy_infinity():
    old = ("- history: 3\n  depth: 0\n  reliability: 2\n  durability: 1\n"
           "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
           "  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n"
           "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
           "  avoid_ros_namespace_conventions: false")
    (p,) = qos.parse_profiles(old)
    assert (p["history"], p["reliability"], p["durability"]) == ("unknown", "best_effort",
                                                                 "transient_local")
    assert p["deadline"] == qos.INFINITE and p["lifespan"] == qos.ZERO


def test_qos_adaptation_follows_rosbag2():
    reliable = qos.make_profile(durability="transient_local")
    best_effort = qos.make_profile(reliability="best_effort")
    request = qos.adapt_request_to_offers([reliable, best_effort])
    assert (request["reliability"], request["durability"]) == ("best_effort", "volatile")
    assert qos.adapt_request_to_offers([reliable])["durability"] == "transient_local"
    offer = qos.adapt_offer_to_recorded([reliable, reliable], depth=7)
    assert (offer["history"], offer["depth"], offer["durability"]) == ("keep_last", 7,
                                                                       "transient_local")
    assert qos.adapt_offer_to_recorded([reliable, best_effort])["reliability"] == "reliable"


def test_schema_text_is_root_then_sorted_dependencies():
    encoding, text = schema.message_definition(VECTOR3_STAMPED)
    share = Path(schema.interface_file(VECTOR3_STAMPED, ".msg")).parents[2]
    parts = text.split("\n" + "=" * 80 + "\n")
    assert encoding == "ros2msg"
    assert parts[0] == (share / "geometry_msgs/msg/Vector3Stamped.msg").read_text()
    assert [p.split("\n", 1)[0] for p in parts[1:]] == [
        "MSG: geometry_msgs/Vector3", "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]
    assert parts[2].split("\n", 1)[1] == (share / "std_msgs/msg/Header.msg").read_text()


@pytest.mark.parametrize("type_name", [VECTOR3_STAMPED, "geometry_msgs/msg/PointStamped",
                                       FLOAT64, "rosgraph_msgs/msg/Clock",
                                       "rcl_interfaces/msg/Log"])
def test_schema_parses_in_rosbags_with_the_jazzy_hash(type_name):
    _, text = schema.message_definition(type_name)
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(text, type_name))
    assert store.hash_rihs01(type_name) == schema.type_hash(type_name)
    assert schema.type_hash(type_name) == JAZZY.hash_rihs01(type_name)


def test_msg_dependencies_match_rosbag2_regex():
    text = "# comment Foo bar\nstd_msgs/Header header\nPoint[] points\nfloat64[3] v\nstring<=5 s\n"
    assert schema.msg_dependencies(text, "geometry_msgs") == ["geometry_msgs/Point",
                                                              "std_msgs/Header"]


def test_metadata_round_trip_and_layout(tmp_path):
    bag = write_bag(tmp_path / "m", n=10)
    text = (bag / "metadata.yaml").read_text()
    doc = yaml.safe_load(text)["rosbag2_bagfile_information"]
    assert list(doc) == ["version", "storage_identifier", "duration", "starting_time",
                         "message_count", "topics_with_message_count", "compression_format",
                         "compression_mode", "relative_file_paths", "files", "custom_data",
                         "ros_distro"]
    assert doc["version"] == 9 and doc["storage_identifier"] == "mcap"
    assert doc["relative_file_paths"] == ["m_0.mcap"] and doc["message_count"] == 20
    assert "    - topic_metadata:\n        name: /a\n" in text
    assert metadata.dumps(metadata.loads(text)) == text


def test_metadata_reads_version_8_string_qos():
    text = ("rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: sqlite3\n"
            "  duration: {nanoseconds: 5}\n  starting_time: {nanoseconds_since_epoch: 7}\n"
            "  message_count: 1\n  topics_with_message_count:\n    - topic_metadata:\n"
            "        name: /x\n        type: std_msgs/msg/Float64\n"
            "        serialization_format: cdr\n"
            f"        offered_qos_profiles: {yaml.safe_dump(ROSBAG2_QOS_TEXT).strip()}\n"
            "        type_description_hash: ''\n      message_count: 1\n"
            "  relative_file_paths: [x_0.db3]\n  compression_format: ''\n"
            "  compression_mode: ''\n  files: []\n  custom_data: ~\n  ros_distro: iron\n")
    meta = metadata.loads(text)
    assert meta.topics[0].offered_qos_profiles == qos.parse_profiles(ROSBAG2_QOS_TEXT)
    assert meta.relative_file_paths == ["x_0.db3"]


def test_channel_metadata_identical_to_metadata_yaml(tmp_path):
    bag = write_bag(tmp_path / "c", n=5)
    meta = metadata.read(bag)
    with open(bag / "c_0.mcap", "rb") as f:
        mcap = make_reader(f)
        assert mcap.get_header().profile == "ros2"
        summary = mcap.get_summary()
    by_topic = {t.name: t for t in meta.topics}
    for channel in summary.channels.values():
        topic = by_topic[channel.topic]
        assert channel.message_encoding == "cdr"
        assert channel.metadata["offered_qos_profiles"] == qos.profiles_yaml(
            topic.offered_qos_profiles)
        assert channel.metadata["topic_type_hash"] == topic.type_description_hash
        assert summary.schemas[channel.schema_id].encoding == "ros2msg"
        assert summary.schemas[channel.schema_id].name == topic.type


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_written_bag_reads_in_rosbags_and_mcap_ros2(tmp_path, compression):
    bag = write_bag(tmp_path / compression, n=300, compression=compression, chunk_size=2048)
    values = rosbags_values(bag)
    assert values == {"/a": [float(i) for i in range(300)], "/b": [float(i) for i in range(300)]}
    with open(bag / f"{compression}_0.mcap", "rb") as f:
        mcap = make_reader(f, decoder_factories=[DecoderFactory()])
        chunks = mcap.get_summary().chunk_indexes
        assert len(chunks) > 5
        assert {c.compression for c in chunks} == {"" if compression == "none" else compression}
        decoded = [m.data for _s, c, _m, m in mcap.iter_decoded_messages() if c.topic == "/a"]
    assert decoded == [float(i) for i in range(300)]


def test_split_by_size_keeps_files_under_the_limit(tmp_path):
    bag = write_bag(tmp_path / "s", n=2000, chunk_size=4096, max_bag_size=40_000)
    files = reindex.bag_files(bag)
    assert len(files) >= 3
    assert all(f.stat().st_size <= 40_000 for f in files)
    assert metadata.read(bag).relative_file_paths == [f.name for f in files]
    assert rosbags_values(bag)["/a"] == [float(i) for i in range(2000)]
    with AnyReader([files[1]]) as one:
        assert one.message_count == metadata.read(bag).files[1].message_count


def test_split_by_duration(tmp_path):
    bag = write_bag(tmp_path / "d", n=1000, max_bag_duration=300_000_000)
    meta = metadata.read(bag)
    assert len(meta.files) == 7
    assert all(f.duration < 300_000_000 for f in meta.files)
    assert sum(f.message_count for f in meta.files) == meta.message_count == 2000
    assert [m.data for m in reader.iter_messages(bag, ["/a"])] == [
        float64_cdr(i) for i in range(1000)]


def test_reader_matches_metadata_without_yaml(tmp_path):
    bag = write_bag(tmp_path / "r", n=50, max_bag_size=8000, chunk_size=1024)
    meta = metadata.read(bag)
    (bag / "metadata.yaml").unlink()
    rebuilt = reader.bag_metadata(bag)
    assert rebuilt.message_count == meta.message_count == 100
    assert [(t.name, t.type, t.message_count, t.offered_qos_profiles) for t in rebuilt.topics] \
        == [(t.name, t.type, t.message_count, t.offered_qos_profiles) for t in meta.topics]
    assert [f.path for f in rebuilt.files] == [f.path for f in meta.files]


def unclosed_bag(path: Path, n: int) -> Path:
    """A bag whose writer was never closed: what a killed recorder leaves."""
    writer = BagWriter(path, chunk_size=1500, compression="lz4")
    a = writer.add_topic("/a", FLOAT64, [qos.make_profile()])
    for i in range(n):
        writer.write(a, 10 + i, float64_cdr(i))
    return path / f"{path.name}_0.mcap"


def test_reindex_recovers_every_closed_chunk_at_any_cut(tmp_path):
    torn = unclosed_bag(tmp_path / "k", 600)
    data = torn.read_bytes()
    complete = tmp_path / "complete.mcap"
    shutil.copy(torn, complete)
    reindex.repair_file(complete)
    with open(complete, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    for cut in sorted({len(data), len(data) - 1, 40, 0, *range(100, len(data), 997)}):
        bag = tmp_path / f"cut{cut}"
        bag.mkdir()
        (bag / "cut_0.mcap").write_bytes(data[:cut])
        meta, _reports = reindex.reindex_bag(bag)
        closed = [c for c in chunks if c.chunk_start_offset + c.chunk_length <= cut]
        expected = sum((c.message_end_time - c.message_start_time + 1) for c in closed)
        assert meta.message_count == expected, cut
        if expected:
            assert rosbags_values(bag)["/a"] == [float(i) for i in range(expected)], cut
        assert reindex.reindex_bag(bag)[1][0].repaired is False


def test_reindex_leaves_closed_files_alone(tmp_path):
    bag = write_bag(tmp_path / "ok", n=20)
    before = (bag / "ok_0.mcap").read_bytes()
    meta, reports = reindex.reindex_bag(bag)
    assert not reports[0].repaired and meta.message_count == 40
    assert (bag / "ok_0.mcap").read_bytes() == before


def test_reindex_refuses_a_file_that_is_not_mcap(tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "bad_0.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError):
        reindex.reindex_bag(bad)


def msg(topic: str, t: int) -> reader.BagMessage:
    return reader.BagMessage(topic, FLOAT64, t, b"", t, 0)


def test_playback_timing_rate_offset_and_clock():
    messages = [msg("/a", 1_000_000_000 + k * 100_000_000) for k in range(10)]
    events = list(playback.playback_events(messages, start=1_200_000_000, rate=2.0, clock_hz=10))
    played = [e for e in events if e.kind == "message"]
    ticks = [e for e in events if e.kind == "clock"]
    assert [e.bag_time for e in played] == [m.log_time for m in messages[2:]]
    assert played[0].wall == 0.0 and played[-1].wall == pytest.approx(0.35)
    assert [t.bag_time for t in ticks] == [1_200_000_000 + k * 200_000_000 for k in range(4)]
    assert [e.wall for e in events] == sorted(e.wall for e in events)


def test_remap_rules():
    assert playback.parse_remaps(["/a:=/b", "c:=/d"]) == {"/a": "/b", "c": "/d"}
    with pytest.raises(ValueError):
        playback.parse_remaps(["/a=/b"])


def test_topic_selection():
    sel = topics.TopicSelection(topics=["auv/cmd/fins"], regex="^/auv/state/", exclude="depth")
    assert sel.wants("/auv/cmd/fins") and sel.wants("/auv/state/attitude")
    assert not sel.wants("/auv/state/depth") and not sel.wants("/rosout")
    everything = topics.TopicSelection(all=True)
    assert everything.wants("/rosout") and not everything.wants("/_hidden/x")
    with pytest.raises(ValueError):
        topics.TopicSelection()


def test_info_and_cli_commands(tmp_path, capsys):
    bag = write_bag(tmp_path / "i", n=30)
    text = info.format_info(info.bag_info(bag))
    assert "Messages:          60" in text and "Files:             i_0.mcap" in text
    assert "Topic: /b | Type: geometry_msgs/msg/Vector3Stamped | Count: 30" in text
    parser = argparse.ArgumentParser()
    add_bag_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["bag", "info", str(bag / "i_0.mcap")])
    assert args.func(args) == 0 and "Messages:          60" in capsys.readouterr().out
    args = parser.parse_args(["bag", "reindex", str(bag)])
    assert args.func(args) == 0 and "i_0.mcap: intact, 60 messages" in capsys.readouterr().out
    args = parser.parse_args(["record", "--all", "--ros-args", "-p", "use_sim_time:=true"])
    assert args.ros_args == ["-p", "use_sim_time:=true"] and args.all
    args = parser.parse_args(["play", str(bag), "--clock", "--remap", "/a:=/z"])
    assert args.clock == 40.0 and args.remap == ["/a:=/z"]
