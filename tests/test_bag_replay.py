"""record -> play -> record: the player republishes a live-recorded bag with its timing,
its QoS and its bytes, and a second recorder gets the same topics, counts and payloads."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from test_bag_support import TOPICS, finish, log_text, processes, stop, wait_for

from auv_bag import metadata, reader

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]

COUNT = 200
RATE = 100.0


@pytest.fixture(scope="module")
def original(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("replay")
    path = tmp / "original"
    with processes(42, tmp) as procs:
        recorder = procs.recorder(path, "--topics", *TOPICS)
        publisher = procs.publisher("--rate", str(RATE), "--count", str(COUNT))
        assert finish(publisher, 40) == 0, log_text(publisher)
        assert stop(recorder) == 0, log_text(recorder)
    return path


def by_topic(bag: Path) -> dict[str, list[reader.BagMessage]]:
    out: dict[str, list[reader.BagMessage]] = {}
    for message in reader.iter_messages(bag):
        out.setdefault(message.topic, []).append(message)
    return out


def replay(original: Path, tmp: Path, domain: int, record_args: list[str],
           play_args: list[str], sim_time_topics: list[str] = ()) -> Path:
    """Play ``original`` to a recorder (and, for ``sim_time_topics``, to two more recorders
    that stamp with /clock: their bags are ``tmp/sim`` and ``tmp/sim_param``); returns the
    re-recorded bag. The player waits for every recorder: with one subscriber enough, the
    first recorder to subscribe started the 1.5 s playback while a slower one was still
    discovering the topic, and a sim-time bag once held no message at all."""
    again = tmp / "again"
    with processes(domain, tmp) as procs:
        recorders = [procs.recorder(again, *record_args)]
        if sim_time_topics:
            recorders.append(procs.recorder(tmp / "sim", "--topics", *sim_time_topics,
                                            "--use-sim-time", name="sim"))
            recorders.append(procs.recorder(tmp / "sim_param", "--topics", *sim_time_topics,
                                            "--ros-args", "-p", "use_sim_time:=true", "-r",
                                            "__node:=sim_param_recorder", name="sim_param"))
        player = procs.player(original, "--wait-for-subscribers", "15", "--delay", "0.5",
                              "--subscribers", str(len(recorders)), *play_args)
        assert finish(player, 45) == 0, log_text(player)
        assert "playing anyway" not in log_text(player), log_text(player)
        for recorder in recorders:
            assert stop(recorder) == 0, log_text(recorder)
    return again


def test_record_play_record_gives_the_same_bag(original, tmp_path):
    again = replay(original, tmp_path, 43, ["--all", "--exclude", "^/(rosout|parameter_events)$"],
                   ["--rate", "2", "--clock", "50"])
    first, second = by_topic(original), by_topic(again)
    assert sorted(second) == sorted([*TOPICS, "/clock"])
    for topic in TOPICS:
        assert len(first[topic]) == len(second[topic]) == COUNT, topic
        assert [m.data for m in second[topic]] == [m.data for m in first[topic]], topic
        assert {m.type for m in second[topic]} == {TOPICS[topic]}
    yaw = "/auv/reference/yaw"
    t1 = [m.log_time - first[yaw][0].log_time for m in first[yaw]]
    t2 = [m.log_time - second[yaw][0].log_time for m in second[yaw]]
    lateness = sorted(b - a / 2 for a, b in zip(t1, t2, strict=True))
    jitter = sorted(abs(x - lateness[len(lateness) // 2]) for x in lateness)
    # Loose enough for a loaded 2-core CI machine (30 ms p90 seen under load), tight enough
    # that a player ignoring the timing (everything at once, or at rate 1) fails.
    assert jitter[int(0.9 * len(jitter))] < 0.1e9, "replay at rate 2 keeps the timing"
    assert t2[-1] == pytest.approx(t1[-1] / 2, rel=0.1)
    assert len(second["/clock"]) >= 0.5 * 50 * t2[-1] / 1e9
    meta_first = {t.name: t for t in metadata.read(original).topics}
    for topic in metadata.read(again).topics:
        if topic.name in TOPICS:
            (offer,) = topic.offered_qos_profiles
            (recorded,) = meta_first[topic.name].offered_qos_profiles
            assert (offer["reliability"], offer["durability"]) == (
                recorded["reliability"], recorded["durability"])


def test_play_selected_topic_remapped_from_an_offset(original, tmp_path):
    meta = metadata.read(original)
    offset = 1.0
    yaw = [m for m in reader.iter_messages(original, ["/auv/reference/yaw"])
           if m.log_time >= meta.starting_time + int(offset * 1e9)]
    again = replay(original, tmp_path, 44, ["--topics", "/replayed/yaw"],
                   ["--topics", "/auv/reference/yaw", "--remap", "/auv/reference/yaw:=/replayed/yaw",
                    "--start-offset", str(offset), "--rate", "4"])
    got = by_topic(again)
    assert list(got) == ["/replayed/yaw"]
    assert [m.data for m in got["/replayed/yaw"]] == [m.data for m in yaw]
    assert 0 < len(yaw) < COUNT


@pytest.mark.solo  # the stamps' median lag is wall-clock timing: 53 ms against 40 beside two other graphs
def test_use_sim_time_stamps_with_the_played_clock(original, tmp_path):
    """Recorders on sim time (``--use-sim-time``, or the parameter through ``--ros-args``),
    fed by a player publishing /clock, stamp messages with bag time: the median within two
    clock periods (20 ms of bag time each here) of the original stamps, and 95 % within
    0.5 s. The tail is loose on purpose: this VM stops a process for up to ~150 ms a few
    times a second (benchmarks/bench_graph.py prints it), and a message taken after such
    a stall is stamped up to that late. A wall-clock stamp would be off by at least the
    seconds between the recording and the replay, and growing at the rate of 2."""
    replay(original, tmp_path, 45, ["--topics", "/auv/reference/yaw"],
           ["--topics", "/auv/reference/yaw", "--clock", "100", "--rate", "2"],
           sim_time_topics=["/auv/reference/yaw"])
    first = {m.data: m.log_time for m in reader.iter_messages(original, ["/auv/reference/yaw"])}
    for bag in (tmp_path / "sim", tmp_path / "sim_param"):
        sim = list(reader.iter_messages(bag))
        assert len(sim) > COUNT * 0.9, (bag, (tmp_path / f"{bag.name}.log").read_text())
        errors = sorted(abs(m.log_time - first[m.data]) for m in sim)
        assert errors[len(errors) // 2] < 0.04e9, bag
        assert errors[int(0.95 * len(errors))] < 0.5e9, bag


def test_the_player_waits_for_as_many_subscribers_as_it_is_told(original, tmp_path):
    """``--subscribers 2``: a second recorder that starts only once the player is waiting
    for it still gets every message (with one subscriber enough, it got none: the 1.5 s
    playback was over before it had started)."""
    late = tmp_path / "late"
    with processes(51, tmp_path) as procs:
        first = procs.recorder(tmp_path / "first", "--topics", "/auv/reference/yaw")
        player = procs.player(original, "--topics", "/auv/reference/yaw", "--rate", "2",
                              "--wait-for-subscribers", "30", "--subscribers", "2")
        wait_for(lambda: "recording /auv/reference/yaw" in log_text(first), 20, "the first recorder")
        time.sleep(1.0)
        assert player.poll() is None and "playing" not in log_text(player), log_text(player)
        second = procs.recorder(late, "--topics", "/auv/reference/yaw", name="late")
        assert finish(player, 45) == 0, log_text(player)
        assert "playing anyway" not in log_text(player), log_text(player)
        for recorder in (first, second):
            assert stop(recorder) == 0, log_text(recorder)
    once = [m.data for m in reader.iter_messages(original, ["/auv/reference/yaw"])]
    for bag in (tmp_path / "first", late):
        assert [m.data for m in reader.iter_messages(bag)] == once, bag


def test_loop_plays_again_until_stopped(original, tmp_path):
    looped = tmp_path / "looped"
    with processes(50, tmp_path) as procs:
        recorder = procs.recorder(looped, "--topics", "/auv/reference/yaw")
        player = procs.player(original, "--topics", "/auv/reference/yaw", "--loop", "--rate", "5",
                              "--wait-for-subscribers", "15")
        wait_for(lambda: "playing" in log_text(player), 20, "the player to start")
        time.sleep(2.5)
        assert stop(player) == 0, log_text(player)
        assert stop(recorder) == 0, log_text(recorder)
    data = [m.data for m in reader.iter_messages(looped)]
    once = [m.data for m in reader.iter_messages(original, ["/auv/reference/yaw"])]
    assert len(data) > len(once) + 10
    assert data[len(once):2 * len(once)] == once[:len(data) - len(once)]
