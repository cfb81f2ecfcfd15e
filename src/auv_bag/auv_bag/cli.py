"""The bag subcommands of the ``auv`` CLI: ``record``, ``play``, ``bag info``, ``bag reindex``.

``add_bag_commands(subparsers)`` adds them to the CLI's argparse subparsers; each sets
``func`` to a handler that takes the parsed namespace and returns an exit code. The node
modules (and so rclpy) are imported only by ``record`` and ``play``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from . import info as bag_info
from . import options, reindex


def add_bag_commands(subparsers: Any) -> None:
    """Add ``record``, ``play`` and ``bag {info,reindex}`` to an argparse subparsers object."""
    record = subparsers.add_parser("record", help="record topics into a rosbag2 MCAP bag")
    options.add_record_arguments(record)
    _add_ros_args(record)
    record.set_defaults(func=run_record)

    play = subparsers.add_parser("play", help="replay a bag with its timing (and /clock)")
    options.add_play_arguments(play)
    _add_ros_args(play)
    play.set_defaults(func=run_play)

    bag = subparsers.add_parser("bag", help="inspect and repair bags")
    commands = bag.add_subparsers(dest="bag_command", required=True)
    show = commands.add_parser("info", help="files, duration, messages and topics of a bag")
    show.add_argument("bag", help="bag directory or .mcap file")
    show.set_defaults(func=run_info)
    repair = commands.add_parser(
        "reindex", help="repair the files of a bag whose recorder died, rebuild metadata.yaml")
    repair.add_argument("bag", help="bag directory or .mcap file")
    repair.set_defaults(func=run_reindex)


def _add_ros_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--ros-args", dest="ros_args", nargs=argparse.REMAINDER, default=None,
                        help="ROS arguments for the node, e.g. --ros-args -p use_sim_time:=true")


def _ros_argv(args: argparse.Namespace) -> list[str]:
    return ["--ros-args", *args.ros_args] if args.ros_args is not None else []


def run_record(args: argparse.Namespace) -> int:
    from .recorder_node import record

    return record(args, _ros_argv(args))


def run_play(args: argparse.Namespace) -> int:
    from .player_node import play

    return play(args, _ros_argv(args))


def run_info(args: argparse.Namespace) -> int:
    try:
        print(bag_info.format_info(bag_info.bag_info(args.bag)))
    except (OSError, ValueError) as err:
        print(f"bag info: {err}", file=sys.stderr)
        return 1
    return 0


def run_reindex(args: argparse.Namespace) -> int:
    try:
        meta, reports = reindex.reindex_bag(args.bag)
    except (OSError, ValueError) as err:
        print(f"bag reindex: {err}", file=sys.stderr)
        return 1
    for report in reports:
        state = "repaired" if report.repaired else "intact"
        detail = f", cut {report.dropped_bytes} B ({report.stop_reason})" if report.repaired else ""
        print(f"{report.path.name}: {state}, {report.message_count} messages{detail}")
    print(f"{meta.message_count} messages in {len(reports)} file(s)")
    return 0
