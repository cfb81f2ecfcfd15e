"""The bag subcommands of the ``auv`` CLI: ``record``, ``play``, ``bag info``, ``bag reindex``.

``add_bag_commands(subparsers)`` adds them to the CLI's argparse subparsers; each sets
``func`` to a handler that takes the parsed namespace and returns an exit code. The node
modules (and so rclpy) are imported only by ``record`` and ``play``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from . import info as bag_info
from . import metadata as meta_mod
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
    """Repair the bag; 0 when nothing is lost but a torn tail, 1 when chunks are corrupt."""
    before = reindex.previous_metadata(args.bag)
    try:
        meta, reports = reindex.reindex_bag(args.bag)
    except (OSError, ValueError) as err:
        print(f"bag reindex: {err}", file=sys.stderr)
        return 1
    for report in reports:
        print(file_line(report))
    print(f"{meta.message_count} messages in {len(reports)} file(s)")
    if Path(args.bag).is_dir():
        print(metadata_line(meta, before, reports))
    return 1 if any(r.corrupt for r in reports) else 0


def file_line(report: reindex.FileReport) -> str:
    """One line per file: intact; repaired and what was cut; or corrupt and what is lost."""
    line = f"{report.path.name}: {report.state}, {report.message_count} messages"
    if report.dropped_bytes:
        line += f", cut {report.dropped_bytes} B ({report.stop_reason})"
    if report.corrupt:
        lost = ", ".join(f"{topic} {entry.describe()}" for topic, entry in report.lost.items())
        line += (f"; {'; '.join(report.corrupt)}; lost: {lost or 'nothing'}; the new summary indexes "
                 "the readable chunks only")
    return line


def metadata_line(meta: meta_mod.BagMetadata, before: meta_mod.BagMetadata | None,
                  reports: list[reindex.FileReport]) -> str:
    """What became of metadata.yaml: rebuilt from what the files hold, and against what it said."""
    said = f" (it said {before.message_count})" if before is not None and before.message_count != \
        meta.message_count else ""
    where = f"; the lost messages are listed under custom_data {reindex.LOST_KEY}" \
        if any(r.lost for r in reports) else ""
    return f"metadata.yaml rewritten from the files: {meta.message_count} readable messages{said}{where}"
