"""A bag recorded by the recorder node from a live publisher process, read back by other
tools: rosbags (Jazzy typestore) and mcap_ros2, the directory and a lone ``_0.mcap``."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from test_bag_support import TOPICS, expected_values, finish, log_text, processes, stop

from auv_bag import metadata, qos

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]

COUNT = 300
JAZZY = get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    """300 rounds at 200 Hz of the three AUV topics, recorded by the recorder node."""
    tmp = tmp_path_factory.mktemp("interop")
    path = tmp / "interop_bag"
    with processes(41, tmp) as procs:
        recorder = procs.recorder(path, "--topics", *TOPICS, "--chunk-size", "8192")
        publisher = procs.publisher("--rate", "200", "--count", str(COUNT))
        assert finish(publisher, 40) == 0, log_text(publisher)
        assert stop(recorder) == 0, log_text(recorder)
    return path


def fields(topic: str, msg) -> dict:
    """The fields the test publisher sets, from a decoded message of either library."""
    if topic == "/auv/reference/yaw":
        return {"data": msg.data}
    vec = msg.vector if topic == "/auv/state/attitude" else msg.point
    return {"sec": msg.header.stamp.sec, "nanosec": msg.header.stamp.nanosec,
            "frame_id": msg.header.frame_id, "x": vec.x, "y": vec.y, "z": vec.z}


def check_sequences(decoded: dict[str, list[dict]]) -> None:
    assert sorted(decoded) == sorted(TOPICS)
    for topic, values in decoded.items():
        assert values == [expected_values(topic, i) for i in range(COUNT)], topic


def test_rosbags_reads_every_message_with_the_jazzy_typestore(bag):
    decoded: dict[str, list[dict]] = {}
    with AnyReader([bag], default_typestore=JAZZY) as reader:
        assert reader.message_count == 3 * COUNT
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        for conn, _t, raw in reader.messages():
            assert fields(conn.topic, reader.deserialize(raw, conn.msgtype)) == fields(
                conn.topic, JAZZY.deserialize_cdr(raw, conn.msgtype))
            decoded.setdefault(conn.topic, []).append(
                fields(conn.topic, JAZZY.deserialize_cdr(raw, conn.msgtype)))
    check_sequences(decoded)


def test_mcap_ros2_decodes_every_message(bag):
    decoded: dict[str, list[dict]] = {}
    with open(bag / "interop_bag_0.mcap", "rb") as f:
        mcap = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _m, msg in mcap.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            decoded.setdefault(channel.topic, []).append(fields(channel.topic, msg))
    check_sequences(decoded)


def test_recorded_bytes_are_what_the_publisher_serialised(bag):
    from rclpy.serialization import serialize_message
    from test_bag_support import build_messages

    with AnyReader([bag]) as reader:
        raws: dict[str, list[bytes]] = {}
        for conn, _t, raw in reader.messages():
            raws.setdefault(conn.topic, []).append(bytes(raw))
    for i in (0, 1, COUNT // 2, COUNT - 1):
        for topic, msg in build_messages(i, "").items():
            assert raws[topic][i] == serialize_message(msg), (topic, i)


def test_lone_first_file_opens_without_metadata(bag, tmp_path):
    lone = tmp_path / "lone.mcap"
    shutil.copy(bag / "interop_bag_0.mcap", lone)
    with AnyReader([lone]) as reader:
        assert reader.message_count == 3 * COUNT
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        qos_by_topic = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    assert all(len(p) == 1 and p[0].reliability.name == "RELIABLE" for p in qos_by_topic.values())
    with open(lone, "rb") as f:
        stats = make_reader(f).get_summary().statistics
    assert stats.message_count == 3 * COUNT


def test_metadata_and_channels_carry_the_publisher_qos(bag):
    meta = metadata.read(bag)
    assert meta.version == 9 and meta.message_count == 3 * COUNT
    assert {t.name: t.message_count for t in meta.topics} == dict.fromkeys(TOPICS, COUNT)
    with open(bag / "interop_bag_0.mcap", "rb") as f:
        channels = {c.topic: c for c in make_reader(f).get_summary().channels.values()}
    for topic in meta.topics:
        (offer,) = topic.offered_qos_profiles
        assert (offer["reliability"], offer["durability"]) == ("reliable", "volatile")
        assert offer["deadline"] == qos.INFINITE
        assert topic.type_description_hash == JAZZY.hash_rihs01(topic.type)
        channel = channels[topic.name]
        assert channel.metadata["offered_qos_profiles"] == qos.profiles_yaml([offer])
        assert channel.metadata["topic_type_hash"] == topic.type_description_hash
