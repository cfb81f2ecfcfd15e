"""The simulated graph in realtime (100 Hz), for a ROS 2 Jazzy install (colcon build; ros2 launch).

    ros2 launch auv_bringup sim_realtime.launch.py scenario:=/path/to/scenario.yaml

The same processes and parameters as ``auv launch SCENARIO --mode realtime``; the launch
ends when the plant has run the scenario.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler, SetEnvironmentVariable
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

MODE = "realtime"


def generate_launch_description() -> LaunchDescription:
    config = PathJoinSubstitution([FindPackageShare("auv_bringup"), "config", f"{MODE}.yaml"])
    common = {"scenario": LaunchConfiguration("scenario"), "mode": MODE}
    ns = LaunchConfiguration("namespace")
    reference = Node(package="auv_reference", executable="reference", name="reference", namespace=ns,
                     parameters=[config, common], output="screen")
    controller = Node(package="auv_rnf_controller", executable="controller", name="controller", namespace=ns,
                      parameters=[config, common], output="screen")
    out = {"output_dir": LaunchConfiguration("output_dir")}
    plant = Node(package="auv_plant_sim", executable="plant_sim", name="plant_sim", namespace=ns,
                 parameters=[config, common, out], output="screen")
    return LaunchDescription([
        DeclareLaunchArgument("scenario", description="scenario YAML file (or a shipped scenario's name)"),
        DeclareLaunchArgument("namespace", default_value="auv"),
        DeclareLaunchArgument("output_dir", default_value="", description="where the plant writes the run"),
        SetEnvironmentVariable("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS"),
        reference, controller, plant,
        RegisterEventHandler(OnProcessExit(target_action=plant, on_exit=[EmitEvent(event=Shutdown())])),
    ])
