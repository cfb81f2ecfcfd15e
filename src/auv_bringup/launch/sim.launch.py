"""The simulated graph for a ROS 2 Jazzy install (colcon build; ros2 launch).

    ros2 launch auv_bringup sim.launch.py scenario:=/path/to/scenario.yaml mode:=realtime
    ros2 launch auv_bringup sim.launch.py scenario:=yaw-random-rnf.yaml mode:=lockstep
    ros2 launch auv_bringup sim.launch.py scenario:=vehicle-lawnmower-rnf sim:=false  # your driver
    ros2 launch auv_bringup sim.launch.py scenario:=… domain_id:=7 network:=true      # on the network

The same processes and parameters as ``auv launch SCENARIO --mode MODE [--no-sim]``, and
private the same way (``auv_bringup.discovery``): localhost discovery unless
``network:=true`` (or ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise), the domain
``domain_id:=N`` or ROS_DOMAIN_ID gives, else a free one, logged. In lockstep ``/clock`` is
remapped to ``<namespace>/clock``. The launch ends when the plant has run the scenario
(exit 0), or without the simulator (``sim:=false``, realtime only) when the controller has
run its duration. A node that exits before that, whatever its code, tears the graph down
and ``ros2 launch`` exits 1: launch's LaunchService returns 1 when an event handler
raises, and 0 for any Shutdown event, however it was caused.
"""

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from auv_bringup.discovery import LAUNCH_FILE_FLAGS, parse_domain, resolve
from auv_graph.startup import BLOCK_SIGINT_PREFIX

MODES = ("lockstep", "realtime")
LEASES = []
"""Sockets that hold picked domains while the launch runs."""


class NodeDiedError(RuntimeError):
    """A node of the graph exited before the run's end."""


def _flag(name: str, context) -> bool:
    return LaunchConfiguration(name).perform(context).lower() in ("true", "1", "yes")


def _discovery(context) -> list:
    domain = LaunchConfiguration("domain_id").perform(context)
    found = resolve(parse_domain(domain, "domain_id") if domain else None, _flag("network", context),
                    flags=LAUNCH_FILE_FLAGS)
    if found.lease is not None:
        LEASES.append(found.lease)
    return [SetEnvironmentVariable(k, v) for k, v in found.env().items()] + [LogInfo(msg=found.describe())]


def _watch(node: Node, name: str, last: bool) -> RegisterEventHandler:
    """The end of the run when ``last`` exits 0; any other exit before the end is a failure."""
    def on_exit(event, context):
        if context.is_shutdown:
            return None
        if last and event.returncode == 0:
            return [EmitEvent(event=Shutdown(reason=f"{name} finished the scenario"))]
        raise NodeDiedError(f"node '{name}' died (exit code {event.returncode}): tearing the graph down")
    return RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit))


def _nodes(context, *args, **kwargs) -> list:
    mode = LaunchConfiguration("mode").perform(context)
    if mode not in MODES:
        raise RuntimeError(f"mode: '{mode}' is not one of {', '.join(MODES)}")
    sim = _flag("sim", context)
    if not sim and mode != "realtime":
        raise RuntimeError("sim:=false needs mode:=realtime (lockstep time comes from the simulator's /clock)")
    config = PathJoinSubstitution([FindPackageShare("auv_bringup"), "config", f"{mode}.yaml"])
    common = {"scenario": LaunchConfiguration("scenario"), "mode": mode}
    ns = LaunchConfiguration("namespace")
    clock = [("/clock", "clock")] if mode == "lockstep" else []  # relative: <namespace>/clock
    sim_time = {"use_sim_time": mode == "lockstep"}  # the reference follows the plant's clock
    # SIGINT waits until the node's main handles it: a node still importing when the graph is
    # torn down stops without a KeyboardInterrupt traceback (auv_graph.startup).
    prefix = [BLOCK_SIGINT_PREFIX, " ", LaunchConfiguration("launch-prefix", default="")]
    shared = {"namespace": ns, "remappings": clock, "prefix": prefix, "output": "screen"}
    nodes = {
        "reference": Node(package="auv_reference", executable="reference", name="reference", exec_name="reference",
                          parameters=[config, common, sim_time], **shared),
        "controller": Node(package="auv_rnf_controller", executable="controller", name="controller",
                           exec_name="controller", **shared,
                           parameters=[config, common] + ([] if sim else [{"reference_datum": "start"}])),
    }
    if sim:
        nodes["plant_sim"] = Node(package="auv_plant_sim", executable="plant_sim", name="plant_sim",
                                  exec_name="plant_sim", **shared,
                                  parameters=[config, common, {"output_dir": LaunchConfiguration("output_dir")}])
    last = "plant_sim" if sim else "controller"
    watches = [_watch(node, name, name == last) for name, node in nodes.items()]
    return _discovery(context) + list(nodes.values()) + watches


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("scenario", description="scenario YAML file (or a shipped scenario's name)"),
        DeclareLaunchArgument("mode", default_value="realtime", description="lockstep or realtime"),
        DeclareLaunchArgument("namespace", default_value="auv"),
        DeclareLaunchArgument("output_dir", default_value="", description="where the plant writes the run"),
        DeclareLaunchArgument("sim", default_value="true",
                              description="false: no simulator, a vehicle's driver serves the topics (realtime)"),
        DeclareLaunchArgument("domain_id", default_value="",
                              description="ROS_DOMAIN_ID of the nodes (default: ROS_DOMAIN_ID, else a free one)"),
        DeclareLaunchArgument("network", default_value="false",
                              description="true: discovery range SUBNET (default LOCALHOST: this host only)"),
        SetEnvironmentVariable("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS"),
        OpaqueFunction(function=_nodes),
    ])
