<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_experiments</name>
  <version>0.1.0</version>
  <description>The offline closed loop (composed of the plant and control loop cores), suites, tuning, training, studies, bag series, report and figures</description>
  <maintainer email="maintainers@auv-rnf.org">AUV RNF maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>auv_vehicles</exec_depend>
  <exec_depend>auv_graph</exec_depend>
  <exec_depend>auv_plant_sim</exec_depend>
  <exec_depend>auv_reference</exec_depend>
  <exec_depend>auv_rnf_controller</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- no apt rosdep key for distributed (Dask's cluster client, for sweeps on a cluster):
       pip install mcap mcap-ros2-support zstandard lz4 "osqp>=1.0" foxglove-sdk "distributed>=2024.8" nfoursid (README, "On a ROS 2 Jazzy install (colcon)") -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
