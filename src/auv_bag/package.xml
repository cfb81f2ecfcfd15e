<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_bag</name>
  <version>0.1.0</version>
  <description>rosbag2-layout MCAP bags: writer, reader, reindex, info, and the recorder and player nodes (any ROS 2 topics); the viewer node, which serves topics live to Foxglove, and its layout</description>
  <maintainer email="maintainers@auv-rnf.org">AUV RNF maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>auv_graph</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <!-- no apt rosdep key for mcap, mcap_ros2 (mcap-ros2-support), zstandard, lz4, foxglove (foxglove-sdk, the viewer's server):
       pip install mcap mcap-ros2-support zstandard lz4 "osqp>=1.0" foxglove-sdk "distributed>=2024.8" nfoursid (README, "On a ROS 2 Jazzy install (colcon)") -->
  <!-- rosdistro's mcap-ros2-support key is a pip one, which rosdep install cannot run on Ubuntu 24.04
       (its Python is externally managed): not declared, the pip line above installs it -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
