"""The simulated graph for a ROS 2 Jazzy install (colcon build; ros2 launch).

    ros2 launch auv_bringup sim.launch.py scenario:=/path/to/scenario.yaml mode:=realtime
    ros2 launch auv_bringup sim.launch.py scenario:=yaw-random-rnf.yaml mode:=lockstep
    ros2 launch auv_bringup sim.launch.py scenario:=vehicle-lawnmower-rnf sim:=false  # your driver

The same processes and parameters as ``auv launch SCENARIO --mode MODE [--no-sim]``; the
launch ends when the plant has run the scenario, or without the simulator (``sim:=false``,
realtime only) when the controller has run its duration.
"""

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

MODES = ("lockstep", "realtime")


def _nodes(context, *args, **kwargs) -> list:
    mode = LaunchConfiguration("mode").perform(context)
    if mode not in MODES:
        raise RuntimeError(f"mode: '{mode}' is not one of {', '.join(MODES)}")
    sim = LaunchConfiguration("sim").perform(context).lower() in ("true", "1", "yes")
    if not sim and mode != "realtime":
        raise RuntimeError("sim:=false needs mode:=realtime (lockstep time comes from the simulator's /clock)")
    config = PathJoinSubstitution([FindPackageShare("auv_bringup"), "config", f"{mode}.yaml"])
    common = {"scenario": LaunchConfiguration("scenario"), "mode": mode}
    ns = LaunchConfiguration("namespace")
    sim_time = {"use_sim_time": mode == "lockstep"}  # the reference follows the plant's /clock
    reference = Node(package="auv_reference", executable="reference", name="reference", namespace=ns,
                     parameters=[config, common, sim_time], output="screen")
    controller = Node(package="auv_rnf_controller", executable="controller", name="controller", namespace=ns,
                      parameters=[config, common], output="screen")
    if not sim:
        stop = RegisterEventHandler(OnProcessExit(target_action=controller, on_exit=[EmitEvent(event=Shutdown())]))
        return [reference, controller, stop]
    plant = Node(package="auv_plant_sim", executable="plant_sim", name="plant_sim", namespace=ns,
                 parameters=[config, common, {"output_dir": LaunchConfiguration("output_dir")}], output="screen")
    stop = RegisterEventHandler(OnProcessExit(target_action=plant, on_exit=[EmitEvent(event=Shutdown())]))
    return [reference, controller, plant, stop]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("scenario", description="scenario YAML file (or a shipped scenario's name)"),
        DeclareLaunchArgument("mode", default_value="realtime", description="lockstep or realtime"),
        DeclareLaunchArgument("namespace", default_value="auv"),
        DeclareLaunchArgument("output_dir", default_value="", description="where the plant writes the run"),
        DeclareLaunchArgument("sim", default_value="true",
                              description="false: no simulator, a vehicle's driver serves the topics (realtime)"),
        SetEnvironmentVariable("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS"),
        OpaqueFunction(function=_nodes),
    ])
