<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>awd_tools</name>
  <version>0.1.0</version>
  <description>The awd command: scenario runs, the differential rig, bag info/analyze/compare/regress/replay</description>
  <maintainer email="awd-ecu@example.com">awd-ecu developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>awd_plant</exec_depend>
  <exec_depend>awd_ecu</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- Not here, for want of a rosdep key (ros/rosdistro rosdep/python.yaml has neither a
       python3- nor a -pip key for them): rosbags, mcap, mcap-ros2-support, foxglove-sdk (awd
       run's live view), dask, distributed and pyarrow (awd sweep), optuna (awd calibrate).
       pip installs them, pinned, from the repository's pyproject.toml. -->
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
