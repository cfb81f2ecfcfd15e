"""The ``viewer`` node: serves the graph's topics live to Foxglove over its WebSocket protocol.

It is the recorder (:class:`auv_bag.recorder_node.Recorder`: topic discovery, raw
subscriptions with the QoS that connects to every publisher, queues drained in one go)
with Foxglove channels in place of a bag file. Each topic becomes a channel with message
encoding ``cdr`` and the schema a bag gets (``ros2msg``, the full definition text of
:func:`auv_bag.schema.message_definition`), and the CDR bytes the publisher sent go out
unchanged, with the receive time as log time; so Foxglove decodes them as it decodes a
bag, and one layout serves both (:mod:`auv_bag.foxglove_layout`).

The server is the Foxglove SDK's (``foxglove-sdk``), on 127.0.0.1 at a free port, behind
:class:`auv_bag.foxglove_front.Front`, which listens where asked (127.0.0.1 unless
``--host``/``--network`` say otherwise) and accepts the protocol under both its names,
``foxglove.sdk.v1`` (and ``v1.1``) as the Foxglove app offers it and ``foxglove.websocket.v1`` as
``@foxglove/ws-protocol`` does. Ctrl-C and SIGTERM stop it.
"""

from __future__ import annotations

import argparse
import errno
import sys
from collections.abc import Sequence

import foxglove
import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from auv_graph.startup import namespace_error
from auv_graph.step_executor import freeze_heap

from . import options, view
from . import schema as schema_mod
from .foxglove_front import SUBPROTOCOLS, BindError, Front
from .recorder_node import Recorder, _spin, install_stop_handlers

SDK_HOST = "127.0.0.1"
"""Where the SDK's own server listens: only the front, on this host, connects to it."""
QOS_DEPTH = 1000
"""Keep-last depth of the viewer's subscriptions: a live view needs no deep queue."""


class Viewer(Recorder):
    """The recorder's discovery and subscriptions, logging what it serves."""

    ACTION = "serving"


class FoxgloveChannels:
    """What a :class:`Recorder` asks of its writer, done with Foxglove channels."""

    def __init__(self, context: foxglove.Context, url: str) -> None:
        self.context = context
        self.dir = url
        self.custom_data: dict[str, str] = {}
        self.channels: list[foxglove.Channel] = []

    def add_topic(self, name: str, type_name: str, offered_qos_profiles: Sequence[dict] = (),
                  type_hash: str = "") -> int:
        """A channel for the topic, with its ROS 2 schema; returns its id (from 1, as a bag's)."""
        full = schema_mod.full_type_name(type_name)
        try:
            encoding, text = schema_mod.message_definition(full)
        except schema_mod.DefinitionNotFoundError:
            encoding, text = "", ""
        schema = foxglove.Schema(name=full, encoding=encoding, data=text.encode())
        self.channels.append(foxglove.Channel(name, message_encoding="cdr", schema=schema, context=self.context))
        return len(self.channels)

    def write(self, topic_id: int, log_time: int, data: bytes, publish_time: int | None = None,
              sequence: int = 0) -> None:
        self.channels[topic_id - 1].log(data, log_time=log_time)

    def flush(self) -> None:
        """Nothing is buffered: each message goes out when it is logged."""

    def close(self) -> None:
        for channel in self.channels:
            channel.close()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="viewer", description=__doc__.split("\n")[0])
    view.add_view_arguments(parser)
    return parser


def start_server(host: str, port: int, context: foxglove.Context) -> tuple[foxglove.WebSocketServer, Front]:
    """The SDK's server on 127.0.0.1 and the front on ``host:port`` before it; a port that cannot be
    bound is a ValueError saying why, in one line."""
    try:
        sdk = foxglove.start_server(name="auv viewer", host=SDK_HOST, port=0, context=context)
    except RuntimeError as err:
        reason = str(err).removeprefix("FoxgloveError: ")
        raise ValueError(f"cannot start the Foxglove SDK's server on {SDK_HOST}: {reason}") from None
    front = Front(host, port, f"ws://{SDK_HOST}:{sdk.port}")
    try:
        front.start()
    except BindError as err:
        sdk.stop()
        taken = err.errno in (errno.EADDRINUSE, errno.EACCES)
        hint = "--port to choose another" if taken else "--host: an address of this machine"
        raise ValueError(f"{err} ({hint})") from None
    return sdk, front


def serve(args: argparse.Namespace, ros_args: Sequence[str] = ()) -> int:
    """Serve until Ctrl-C / SIGTERM; returns the exit code (2: it cannot start)."""
    context = foxglove.Context()
    try:
        error = namespace_error(view.absolute_namespace(args.namespace))
        if error:
            raise ValueError(error)
        selection = view.selection(args)
        sdk, front = start_server(args.host, args.port, context)
    except ValueError as err:
        print(f"viewer: {err}", file=sys.stderr)
        return 2
    stop = install_stop_handlers()
    channels = FoxgloveChannels(context, f"ws://{args.host}:{front.port}")
    rclpy.init(args=["viewer", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    node = Node("viewer")
    try:
        viewer = Viewer(node, channels, selection, qos_depth=QOS_DEPTH,
                        polling_interval=args.topic_polling_interval, chunk_interval=0)
        node.get_logger().info(f"Foxglove: open connection {channels.dir} (Foxglove WebSocket, "
                               f"subprotocol {' or '.join(SUBPROTOCOLS)})")
        freeze_heap()
        _spin(node, viewer, stop)
    finally:
        channels.close()
        front.stop()
        sdk.stop()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``viewer [--host H | --network] [--port P] [--namespace NS] [--topics ...] [--ros-args ...]``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    own, ros_args = options.split_ros_args(argv)
    return serve(build_parser().parse_args(own), ros_args)


if __name__ == "__main__":
    sys.exit(main())
