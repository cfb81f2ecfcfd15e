"""The ``recorder`` node: records topics into a rosbag2-layout MCAP bag.

Subscriptions are raw (``raw=True``), so the CDR bytes the publisher sent are written as
they arrive, never re-serialised. Each subscription takes the QoS that connects to all
current publishers of its topic, and the publishers' offered profiles go into the bag
(``offered_qos_profiles``). A callback drains its subscription's queue in one go: going
back through the executor for every message caps a Python node at a few thousand
messages per second, draining reaches tens of thousands.

Log time is when the recorder takes a message (system clock, or /clock with
``use_sim_time``), as in rosbag2, so files are in log-time order; the publish time is
the DDS source timestamp.

Every message's ``publication_sequence_number`` is checked per topic
(:class:`auv_bag.losses.SequenceGaps`): whatever never arrived (a best-effort sample
dropped, a reliable one its writer's keep-last history overwrote before the recorder had
it) is counted, logged at the end per topic, and written into metadata.yaml's
``custom_data`` (``recorder_lost_messages``), so a bag says what it lacks.

Ctrl-C and SIGTERM finish the files and metadata.yaml. A write error (a full disk) stops
recording with a clear message and leaves the bag valid up to its last complete chunk.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import signal
import sys
import time
from collections.abc import Callable, Sequence
from datetime import datetime
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.signals import SignalHandlerOptions

from auv_graph.step_executor import StepExecutor, freeze_heap

from . import losses, options
from . import qos as bag_qos
from .topics import TopicSelection
from .writer import BagWriter

_DRAIN_LIMIT = 2000
"""Messages one callback takes from its queue before letting other topics have a turn."""

_POLICY_ENUMS = {
    "history": HistoryPolicy,
    "reliability": ReliabilityPolicy,
    "durability": DurabilityPolicy,
    "liveliness": LivelinessPolicy,
}


def qos_to_dict(profile: QoSProfile) -> dict:
    """An rclpy profile as a bag QoS profile (rosbag2's names and layout)."""
    values: dict[str, Any] = {key: getattr(profile, key).name.lower() for key in _POLICY_ENUMS}
    for key in bag_qos.DURATIONS:
        values[key] = bag_qos.duration_from_ns(getattr(profile, key).nanoseconds)
    return bag_qos.make_profile(depth=profile.depth,
                                avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
                                **values)


def qos_from_dict(profile: dict) -> QoSProfile:
    """A bag QoS profile as an rclpy profile (``unknown`` policies become system defaults)."""
    kwargs: dict[str, Any] = {}
    for key, enum in _POLICY_ENUMS.items():
        name = str(profile[key]).upper()
        kwargs[key] = enum[name] if name in enum.__members__ and name != "UNKNOWN" \
            else enum.SYSTEM_DEFAULT
    for key in bag_qos.DURATIONS:
        kwargs[key] = Duration(nanoseconds=bag_qos.duration_to_ns(profile[key]))
    depth = int(profile["depth"])
    if kwargs["history"] == HistoryPolicy.KEEP_LAST and depth <= 0:
        depth = 10
    return QoSProfile(depth=depth, avoid_ros_namespace_conventions=bool(
        profile["avoid_ros_namespace_conventions"]), **kwargs)


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Type`` (or ``pkg/Type``)."""
    parts = type_name.split("/")
    package, name = parts[0], parts[-1]
    namespace = parts[1] if len(parts) == 3 else "msg"
    return getattr(importlib.import_module(f"{package}.{namespace}"), name)


def default_bag_name() -> str:
    return datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


class Recorder:
    """Discovers the selected topics, subscribes raw, and writes what arrives.

    ``writer`` is a :class:`BagWriter`, or anything with its ``add_topic``, ``write`` and
    ``flush`` (the viewer's Foxglove channels).
    """

    ACTION = "recording"
    """What the log says the node does with a topic it subscribes."""

    def __init__(self, node: Node, writer: BagWriter, selection: TopicSelection, *,
                 qos_depth: int = 10000, polling_interval: float = 0.1,
                 chunk_interval: float = 1.0, use_sim_time: bool = False) -> None:
        self.node = node
        self.writer = writer
        self.selection = selection
        self.qos_depth = qos_depth
        self.error: OSError | None = None
        self._subscriptions: dict[str, tuple[Any, int]] = {}
        self.gaps: dict[str, losses.SequenceGaps] = {}
        self._gaps_by_channel: dict[int, losses.SequenceGaps] = {}
        self._skipped: set[str] = set()
        self._clock = node.get_clock()
        self._use_sim_time = use_sim_time
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        node.create_timer(polling_interval, self.discover, clock=steady)
        if chunk_interval > 0:
            node.create_timer(chunk_interval, self.flush, clock=steady)
        self.discover()

    def discover(self) -> None:
        """Subscribe to selected topics that have publishers and no subscription yet."""
        if self.error is not None:
            return
        for name, types in self.node.get_topic_names_and_types():
            if name not in self._subscriptions and name not in self._skipped \
                    and self.selection.wants(name):
                self._try_subscribe(name, types)
            elif name in self.gaps and self.node.count_publishers(name) > 1:
                self.gaps[name].checked = False

    def _try_subscribe(self, name: str, types: Sequence[str]) -> None:
        infos = self.node.get_publishers_info_by_topic(name)
        if not infos:
            return
        type_name = types[0]
        if len(types) > 1:
            self.node.get_logger().warning(f"{name} has several types {list(types)}; "
                                           f"{self.ACTION} {type_name}")
        try:
            msg_type = message_class(type_name)
        except (ImportError, AttributeError) as err:
            self._skipped.add(name)
            self.node.get_logger().error(f"cannot record {name}: no Python type for "
                                         f"{type_name} ({err})")
            return
        offers = [qos_to_dict(info.qos_profile) for info in infos]
        type_hash = str(infos[0].topic_type_hash) if infos[0].topic_type_hash.version > 0 else ""
        try:
            channel_id = self.writer.add_topic(name, type_name, offers, type_hash)
        except OSError as err:
            self._fail(err)
            return
        request = qos_from_dict(bag_qos.adapt_request_to_offers(offers, self.qos_depth))
        holder: list[Any] = []
        subscription = self.node.create_subscription(
            msg_type, name, self._callback(channel_id, holder), request, raw=True)
        holder.append(subscription)
        self._subscriptions[name] = (subscription, channel_id)
        self.gaps[name] = self._gaps_by_channel[channel_id] = losses.SequenceGaps(checked=len(infos) == 1)
        self.node.get_logger().info(f"{self.ACTION} {name} [{type_name}]")

    def _callback(self, channel_id: int, holder: list[Any]) -> Callable[[bytes, dict], None]:
        write = self._write

        def callback(data: bytes, info: dict) -> None:
            write(channel_id, data, info)
            self._drain(holder[0], channel_id, _DRAIN_LIMIT)

        return callback

    def _drain(self, subscription: Any, channel_id: int, limit: int) -> int:
        """Take up to ``limit`` queued messages straight from the subscription."""
        handle, msg_type, write = subscription.handle, subscription.msg_type, self._write
        taken = 0
        while taken < limit and self.error is None:
            with handle:
                item = handle.take_message(msg_type, True)
            if item is None:
                break
            write(channel_id, item[0], item[1])
            taken += 1
        return taken

    def drain_all(self) -> None:
        """Write whatever is still queued (called when stopping)."""
        for subscription, channel_id in self._subscriptions.values():
            while self._drain(subscription, channel_id, _DRAIN_LIMIT) == _DRAIN_LIMIT:
                pass

    def _write(self, channel_id: int, data: bytes, info: dict) -> None:
        if self.error is not None:
            return
        log_time = self._clock.now().nanoseconds if self._use_sim_time else time.time_ns()
        sequence = info.get("publication_sequence_number") or 0
        self._gaps_by_channel[channel_id].note(sequence)
        try:
            self.writer.write(channel_id, log_time, data, info.get("source_timestamp") or log_time,
                              sequence & 0xFFFFFFFF)
        except OSError as err:
            self._fail(err)

    def report_losses(self) -> None:
        """Log what each topic lost and put the counts into the bag's metadata."""
        logger = self.node.get_logger()
        for topic, gaps in sorted(self.gaps.items()):
            if gaps.lost:
                logger.warning(f"{topic}: {gaps.describe()}: the bag lacks them")
        lost = sum(g.lost for g in self.gaps.values())
        if not lost:
            logger.info(f"no message lost on the {sum(g.checked for g in self.gaps.values())} topics with "
                        "one publisher")
        self.writer.custom_data.update(losses.custom_data(self.gaps))

    def flush(self) -> None:
        """Put the open chunk on disk (runs on a wall-clock timer)."""
        if self.error is None:
            try:
                self.writer.flush()
            except OSError as err:
                self._fail(err)

    def _fail(self, err: OSError) -> None:
        self.error = err
        what = "disk full" if err.errno == errno.ENOSPC else "write error"
        self.node.get_logger().error(
            f"{what} ({err.strerror or err}) writing {self.writer.dir}: recording stopped")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="recorder", description=__doc__.split("\n")[0])
    options.add_record_arguments(parser)
    return parser


def make_writer(args: argparse.Namespace) -> BagWriter:
    return BagWriter(args.output or default_bag_name(), compression=args.compression,
                     chunk_size=args.chunk_size, max_bag_size=args.max_bag_size,
                     max_bag_duration=int(args.max_bag_duration * 1e9))


def record(args: argparse.Namespace, ros_args: Sequence[str] = ()) -> int:
    """Record until Ctrl-C / SIGTERM or a write error; returns the exit code."""
    try:
        selection = TopicSelection(topics=args.topics, regex=args.regex, all=args.all,
                                   exclude=args.exclude, include_hidden=args.include_hidden_topics)
        writer = make_writer(args)
    except (ValueError, OSError) as err:
        print(f"recorder: {err}", file=sys.stderr)
        return 2
    stop = install_stop_handlers()
    rclpy.init(args=["recorder", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    overrides = [Parameter("use_sim_time", Parameter.Type.BOOL, True)] if args.use_sim_time else []
    node = Node("recorder", parameter_overrides=overrides)
    use_sim_time = bool(node.get_parameter("use_sim_time").value)
    recorder = None
    try:
        recorder = Recorder(node, writer, selection, qos_depth=args.qos_depth,
                            polling_interval=args.topic_polling_interval,
                            chunk_interval=args.chunk_interval, use_sim_time=use_sim_time)
        node.get_logger().info(f"recording to {writer.dir}")
        freeze_heap()
        _spin(node, recorder, stop)
        recorder.drain_all()
    finally:
        code = _finish(node, writer, recorder)
        node.destroy_node()
        rclpy.try_shutdown()
    return code


def install_stop_handlers() -> list[bool]:
    """SIGINT and SIGTERM set ``stop[0]``; the node loop then closes things in order."""
    stop = [False]

    def handler(_signum: int, _frame: Any) -> None:
        stop[0] = True

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop


def _spin(node: Node, recorder: Recorder, stop: list[bool]) -> None:
    executor = StepExecutor()
    executor.add_node(node)
    while not stop[0] and recorder.error is None:
        executor.spin_once(timeout_sec=0.1)
    executor.remove_node(node)


def _finish(node: Node, writer: BagWriter, recorder: Recorder | None) -> int:
    """Close the bag: normally, or after a write error at its last complete chunk."""
    logger = node.get_logger()
    error = recorder.error if recorder else None
    if recorder is not None:
        recorder.report_losses()
    if error is None:
        try:
            meta = writer.close()
        except OSError as err:
            error = err
            logger.error(f"write error while closing ({err.strerror or err})")
    if error is None:
        logger.info(f"recorded {meta.message_count} messages in {len(meta.files)} file(s) "
                    f"in {writer.dir}")
        return 0
    try:
        meta = writer.close_after_error()
    except OSError as err:
        logger.error(f"could not finish {writer.dir} ({err.strerror or err}); "
                     f"`auv bag reindex {writer.dir}` repairs it")
        return 1
    logger.error(f"recording stopped early: {meta.message_count} messages in "
                 f"{len(meta.files)} file(s) in {writer.dir}; the bag is readable")
    return 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``recorder -o DIR [--topics ...] [--regex R] [--all] ... [--ros-args ...]``.

    ``--ros-args`` sections go to rclpy.init; the rest is parsed here.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    own, ros_args = options.split_ros_args(argv)
    return record(build_parser().parse_args(own), ros_args)


if __name__ == "__main__":
    sys.exit(main())
