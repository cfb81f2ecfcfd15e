<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_vehicles</name>
  <version>0.1.0</version>
  <description>Vehicle parameter sets (units and sources), their linearised steering and dive-plane models; one folder per vehicle (pure, no rclpy)</description>
  <maintainer email="maintainers@auv-rnf.org">AUV RNF maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <!-- no apt rosdep key for nfoursid (N4SID, the identification's cross-check):
       pip install mcap mcap-ros2-support zstandard lz4 "osqp>=1.0" foxglove-sdk "distributed>=2024.8" nfoursid (README, "On a ROS 2 Jazzy install (colcon)") -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
