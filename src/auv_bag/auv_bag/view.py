"""What the ``viewer`` serves to Foxglove and where: its options and the graph's topics.

No rclpy here, so the ``auv`` CLI can build its parser without ROS. The node is
:mod:`auv_bag.viewer_node`; the Foxglove layout that plots these topics is
:mod:`auv_bag.foxglove_layout`.
"""

from __future__ import annotations

import argparse

from auv_graph import contract

from .options import _positive
from .topics import TopicSelection

DEFAULT_HOST = "127.0.0.1"
"""Private by default: only this host's Foxglove sees the graph."""
NETWORK_HOST = "0.0.0.0"
DEFAULT_PORT = 8765
"""The port foxglove_bridge and the Foxglove app use by default."""
DEFAULT_NAMESPACE = "/auv"


def graph_topics(namespace: str = DEFAULT_NAMESPACE) -> list[str]:
    """Every per-run topic of the contract in ``namespace``: state, command, references, status, truth."""
    relative = (contract.ATTITUDE, contract.DEPTH, contract.FINS, contract.COMMAND, contract.STATUS,
                contract.TRUE_STATE, *(contract.reference_topic(c) for c in contract.CHANNELS))
    return [topic_in(namespace, name) for name in relative]


def topic_in(namespace: str, name: str) -> str:
    """``name`` (relative to the graph's namespace) as an absolute topic name."""
    return f"{namespace.rstrip('/')}/{name}"


def absolute_namespace(namespace: str) -> str:
    """``auv`` means ``/auv``, as for ``auv launch``."""
    return namespace if namespace.startswith("/") else f"/{namespace}"


def add_view_arguments(parser: argparse.ArgumentParser) -> None:
    """``viewer [--host H | --network] [--port P] [--namespace NS] [--topics ... | --all] ...``."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--host", default=DEFAULT_HOST,
                       help=f"address to serve on (default {DEFAULT_HOST}: this host only)")
    where.add_argument("--network", action="store_const", dest="host", const=NETWORK_HOST,
                       help=f"serve on every interface ({NETWORK_HOST}): Foxglove on other hosts may connect")
    parser.add_argument("--port", type=_port, default=DEFAULT_PORT,
                        help=f"TCP port of the WebSocket server (default {DEFAULT_PORT}; 0: any free port)")
    parser.add_argument("--namespace", default=DEFAULT_NAMESPACE,
                        help=f"the graph's namespace (default {DEFAULT_NAMESPACE})")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="serve these topics (absolute, or relative to the namespace) instead of the graph's")
    parser.add_argument("-e", "--regex", help="also serve topics whose name matches this regex")
    parser.add_argument("-a", "--all", action="store_true", help="serve every topic")
    parser.add_argument("-x", "--exclude", help="do not serve topics matching this regex")
    parser.add_argument("-p", "--topic-polling-interval", type=_positive, default=0.1, metavar="S",
                        help="how often to look for new topics (default 0.1 s)")


def selection(args: argparse.Namespace) -> TopicSelection:
    """The topics to serve: those named, else (without ``--regex``/``--all``) the graph's."""
    namespace = absolute_namespace(args.namespace)
    named = [t if t.startswith("/") else topic_in(namespace, t) for t in args.topics]
    if not named and not (args.regex or args.all):
        named = graph_topics(namespace)
    return TopicSelection(topics=named, regex=args.regex, all=args.all, exclude=args.exclude)


def _port(text: str) -> int:
    value = int(text)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a TCP port 0 ... 65535, got {text}")
    return value
