"""Command-line options of ``record`` and ``play``, shared by the node entry points and
the ``auv`` CLI (so ``auv bag ...`` can build its parser without importing rclpy)."""

from __future__ import annotations

import argparse

from .writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE

DEFAULT_CLOCK_HZ = 40.0
"""rosbag2's ``--clock`` frequency when given without a value."""


def add_record_arguments(parser: argparse.ArgumentParser) -> None:
    """``record -o DIR [--topics ...] [--regex R] [--all] ...``."""
    parser.add_argument("-o", "--output", help="bag directory to create (default: "
                        "rosbag2_YYYY_MM_DD-HH_MM_SS)")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="topics to record")
    parser.add_argument("-e", "--regex", help="also record topics whose name matches this regex")
    parser.add_argument("-a", "--all", action="store_true", help="record every topic")
    parser.add_argument("-x", "--exclude", help="do not record topics matching this regex")
    parser.add_argument("--include-hidden-topics", action="store_true",
                        help="with --all/--regex, also record hidden topics (a '_' component)")
    parser.add_argument("--compression", choices=COMPRESSIONS, default="zstd",
                        help="MCAP chunk compression (default zstd)")
    parser.add_argument("--chunk-size", type=_positive_int, default=DEFAULT_CHUNK_SIZE,
                        help=f"uncompressed bytes per chunk (default {DEFAULT_CHUNK_SIZE})")
    parser.add_argument("--chunk-interval", type=_non_negative, default=1.0, metavar="S",
                        help="write the open chunk at least every S s of wall time, so a killed "
                        "recorder loses at most that much (0: by size only; default 1)")
    parser.add_argument("-b", "--max-bag-size", type=_non_negative_int, default=0, metavar="BYTES",
                        help="split files at this size (0: no splitting)")
    parser.add_argument("-d", "--max-bag-duration", type=_non_negative, default=0.0, metavar="S",
                        help="split files after this many seconds of log time (0: no splitting)")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="stamp messages with /clock time instead of the system clock")
    parser.add_argument("-p", "--topic-polling-interval", type=_positive, default=0.1, metavar="S",
                        help="how often to look for new topics (default 0.1 s)")
    parser.add_argument("--qos-depth", type=_positive_int, default=10000,
                        help="keep-last depth of the recording subscriptions (default 10000): "
                        "room for bursts while the recorder is busy; memory is only used then")


def add_play_arguments(parser: argparse.ArgumentParser) -> None:
    """``play BAG [--rate R] [--start-offset S] [--loop] [--topics ...] [--remap a:=b ...]
    [--clock [HZ]]``."""
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("-r", "--rate", type=_positive, default=1.0,
                        help="playback speed factor (default 1)")
    parser.add_argument("--start-offset", type=_non_negative, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    parser.add_argument("-l", "--loop", action="store_true", help="play the bag again and again")
    parser.add_argument("--topics", nargs="+", default=None, metavar="TOPIC",
                        help="play only these topics")
    parser.add_argument("-m", "--remap", nargs="+", default=[], metavar="FROM:=TO",
                        help="publish topic FROM as TO")
    parser.add_argument("--clock", type=_positive, nargs="?", const=DEFAULT_CLOCK_HZ,
                        default=None, metavar="HZ",
                        help=f"publish /clock at HZ (default {DEFAULT_CLOCK_HZ:g}) with bag time")
    parser.add_argument("--delay", type=_non_negative, default=0.0, metavar="S",
                        help="wait S seconds after creating the publishers")
    parser.add_argument("--wait-for-subscribers", type=_non_negative, default=0.0, metavar="S",
                        help="wait up to S seconds until every topic has a subscriber")
    parser.add_argument("--subscribers", type=_positive_int, default=1, metavar="N",
                        help="with --wait-for-subscribers: wait for N subscribers on every played "
                        "topic (several recorders or nodes; /clock needs one; default 1)")
    parser.add_argument("--qos-depth", type=_positive_int, default=1000,
                        help="keep-last depth of the playback publishers (default 1000)")


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def _non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """``(own, ros)``: the ``--ros-args ... [--]`` sections go to rclpy, the rest is ours.

    Only explicit ``--ros-args`` sections count, so a ``--remap a:=b`` of the player is
    not taken for rcl's deprecated bare ``a:=b`` remapping.
    """
    own: list[str] = []
    ros: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] != "--ros-args":
            own.append(argv[i])
            i += 1
            continue
        end = argv.index("--", i) if "--" in argv[i:] else len(argv)
        ros += argv[i:end]
        i = end + 1
    return own, ros
