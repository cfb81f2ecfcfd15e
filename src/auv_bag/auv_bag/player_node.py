"""The ``player`` node: replays a bag with its original timing.

Publishers are created with the QoS the recorded publishers offered (rosbag2's rule,
see :func:`auv_bag.qos.adapt_offer_to_recorded`) and publish the recorded CDR
bytes as they are (``Publisher.publish`` takes ``bytes`` for serialised messages). With
``--clock`` it publishes ``/clock`` (bag time) so nodes with ``use_sim_time`` follow the bag.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from . import metadata as meta_mod
from . import options, reader
from . import qos as bag_qos
from .playback import Event, parse_remaps, playback_events
from .recorder_node import install_stop_handlers, message_class, qos_from_dict
from .topics import absolute

_ACK_TIMEOUT = Duration(seconds=5)
_POLL = 0.05


class Player:
    """Publishers for a bag's topics and the loop that replays it."""

    def __init__(self, node: Node, bag: str, meta: meta_mod.BagMetadata, *,
                 topics: Sequence[str] | None = None, remaps: dict[str, str] | None = None,
                 qos_depth: int = 1000, clock_hz: float | None = None) -> None:
        self.node = node
        self.bag = bag
        self.meta = meta
        remaps = {absolute(k): absolute(v) for k, v in (remaps or {}).items()}
        wanted = {absolute(t) for t in topics} if topics is not None else None
        self.topics = [t for t in meta.topics if wanted is None or t.name in wanted]
        self.publishers = {t.name: self._publisher(t, remaps.get(t.name, t.name), qos_depth)
                           for t in self.topics}
        self.clock_hz = clock_hz
        self.clock = node.create_publisher(
            Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        ) if clock_hz else None
        self.published = 0

    def _publisher(self, topic: meta_mod.TopicInfo, name: str, depth: int) -> Any:
        offer = bag_qos.adapt_offer_to_recorded(topic.offered_qos_profiles, depth)
        return self.node.create_publisher(message_class(topic.type), name, qos_from_dict(offer))

    def wait_for_subscribers(self, timeout: float, stop: list[bool], count: int = 1) -> bool:
        """Wait until every topic's publisher has ``count`` subscribers (and /clock one); False
        on timeout. One is not enough for several recorders: the first to subscribe would
        start the playback while the others still discover the topics, and they miss it."""
        deadline = time.monotonic() + timeout
        wanted = [(p, count) for p in self.publishers.values()] + ([(self.clock, 1)] if self.clock else [])
        while not stop[0] and time.monotonic() < deadline:
            if all(p.get_subscription_count() >= n for p, n in wanted):
                return True
            time.sleep(_POLL)
        return False

    def play_once(self, start_offset: float, rate: float, stop: list[bool]) -> None:
        """Play the bag from ``start_offset`` seconds after its start."""
        start = self.meta.starting_time + int(start_offset * 1e9)
        messages = reader.iter_messages(self.bag, [t.name for t in self.topics], start_time=start)
        t0 = time.monotonic()
        for event in playback_events(messages, start=start, rate=rate, clock_hz=self.clock_hz):
            if not _sleep_until(t0 + event.wall, stop):
                return
            self._emit(event)

    def _emit(self, event: Event) -> None:
        if event.kind == "clock":
            sec, nsec = divmod(event.bag_time, 1_000_000_000)
            self.clock.publish(Clock(clock=Time(sec=sec, nanosec=nsec)))
            return
        message = event.message
        self.publishers[message.topic].publish(message.data)
        self.published += 1

    def wait_for_acks(self) -> None:
        """Let reliable subscribers receive the tail before the publishers go away."""
        for publisher in self.publishers.values():
            publisher.wait_for_all_acked(_ACK_TIMEOUT)


def _sleep_until(deadline: float, stop: list[bool]) -> bool:
    while not stop[0]:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return True
        time.sleep(min(remaining, _POLL))
    return False


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="player", description=__doc__.split("\n")[0])
    options.add_play_arguments(parser)
    return parser


def play(args: argparse.Namespace, ros_args: Sequence[str] = ()) -> int:
    """Replay a bag until it ends (or forever with ``--loop``); returns the exit code."""
    try:
        meta = reader.readable_metadata(args.bag)
        remaps = parse_remaps(args.remap)
    except (OSError, ValueError) as err:
        print(f"player: {err}", file=sys.stderr)
        return 2
    stop = install_stop_handlers()
    rclpy.init(args=["player", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    node = Node("player")
    try:
        return _run(node, args, meta, remaps, stop)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _run(node: Node, args: argparse.Namespace, meta: meta_mod.BagMetadata,
         remaps: dict[str, str], stop: list[bool]) -> int:
    logger = node.get_logger()
    try:
        player = Player(node, args.bag, meta, topics=args.topics, remaps=remaps,
                        qos_depth=args.qos_depth, clock_hz=args.clock)
    except (ImportError, AttributeError) as err:
        logger.error(f"cannot play {args.bag}: {err}")
        return 2
    if args.wait_for_subscribers and not player.wait_for_subscribers(args.wait_for_subscribers,
                                                                     stop, args.subscribers):
        logger.warning(f"not every topic has {args.subscribers} subscriber(s) after "
                       f"{args.wait_for_subscribers:g} s; playing anyway")
    _sleep_until(time.monotonic() + args.delay, stop)
    if not player.topics or not meta.message_count:
        logger.warning(f"nothing to play in {args.bag}")
        return 0
    logger.info(f"playing {args.bag}: {len(player.topics)} topics, rate {args.rate:g}")
    try:
        while not stop[0]:
            player.play_once(args.start_offset, args.rate, stop)
            if not args.loop:
                break
    except reader.BagError as err:
        print(f"player: {err} (after {player.published} messages)", file=sys.stderr)
        return 1
    player.wait_for_acks()
    logger.info(f"published {player.published} messages")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``player BAG [--rate R] [--start-offset S] [--loop] [--topics ...]
    [--remap from:=to ...] [--clock [HZ]] [--ros-args ...]``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    own, ros_args = options.split_ros_args(argv)
    return play(build_parser().parse_args(own), ros_args)


if __name__ == "__main__":
    sys.exit(main())
