"""The ``auv launch`` subcommand (wired into :mod:`auv_bringup.cli`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from auv_graph.contract import MODES


def add_launch_commands(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("launch", help="run the node graph (reference, controller, plant) as processes",
                              description="Start reference, controller and plant_sim, each its own process, "
                              "and stop them when the plant has finished the scenario.")
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("--mode", choices=MODES, default="lockstep", help="time mode (default lockstep)")
    p.add_argument("--duration", type=float, help="override the scenario's duration [s]")
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--out", help="the plant writes metrics.json, series and graph.json here (--no-sim: the "
                   "controller writes the run's record, scored on the measured output)")
    p.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID for the nodes (default: ROS_DOMAIN_ID, else a "
                   "domain free on this host, printed)")
    p.add_argument("--network", action="store_true",
                   help="discovery range SUBNET: the nodes are seen, and can be published to, from the network "
                   "(default: localhost only, unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise)")
    p.add_argument("--namespace", default="/auv", help="namespace of the nodes and topics (default /auv)")
    p.add_argument("--params-file", action="append", default=[], metavar="FILE",
                   help="extra ROS params file for every node, after the mode's defaults (repeatable)")
    p.add_argument("--record", metavar="DIR", help="also run `recorder -o DIR --all` (if installed)")
    p.add_argument("--no-sim", action="store_true",
                   help="leave the simulator out: a vehicle's driver serves state/* and takes cmd/fins "
                   "(realtime only; the run ends after the scenario's duration)")
    p.add_argument("--shutdown-timeout", type=float, default=5.0, metavar="S",
                   help="seconds a node gets to exit after SIGINT (default 5)")
    p.set_defaults(func=_launch)


def graph_options(args: argparse.Namespace):
    """The launcher's options from the command line; a shipped scenario's name becomes its path
    (the nodes get an absolute path, whatever their working directory)."""
    from auv_bringup.launcher import GraphOptions
    from auv_graph.scenario import resolve_scenario

    return GraphOptions(
        scenario=resolve_scenario(args.scenario), mode=args.mode, duration=args.duration, seed=args.seed,
        out=Path(args.out) if args.out else None, namespace=_absolute(args.namespace),
        params_files=[Path(f) for f in args.params_file], record=Path(args.record) if args.record else None,
        sim=not args.no_sim, network=args.network)


def _absolute(namespace: str) -> str:
    """``auv`` means ``/auv``, as in a launch file."""
    return namespace if namespace.startswith("/") or not namespace else f"/{namespace}"


def _launch(args: argparse.Namespace) -> int:
    from auv_bringup.launcher import launch_graph
    from auv_experiments.scenario import ScenarioError, load_scenario

    try:
        load_scenario(args.scenario)
    except ScenarioError as exc:
        print(f"auv launch: scenario error: {exc}", file=sys.stderr)
        return 2
    return launch_graph(graph_options(args), domain_id=args.domain_id, shutdown_timeout=args.shutdown_timeout)
