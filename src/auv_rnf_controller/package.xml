<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_rnf_controller</name>
  <version>0.1.0</version>
  <description>PID, depth cascade, LQI, the robust neural feedback (RNF) controller with NARMA-L2 and RPROP, the control loop core and the controller node</description>
  <maintainer email="maintainers@auv-rnf.org">AUV RNF maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>auv_vehicles</exec_depend>
  <exec_depend>auv_graph</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- no apt rosdep key for osqp (>= 1.0, the MPC oracle's QP solver):
       pip install mcap mcap-ros2-support zstandard lz4 "osqp>=1.0" foxglove-sdk "distributed>=2024.8" nfoursid (README, "On a ROS 2 Jazzy install (colcon)") -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
