<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>awd_plant</name>
  <version>0.1.0</version>
  <description>Virtual AWD vehicle and driveline plant (pure physics + a thin ROS 2 node)</description>
  <maintainer email="awd-ecu@example.com">awd-ecu developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Not here, for want of a rosdep key that resolves on Ubuntu 24.04 (ros/rosdistro
       rosdep/python.yaml): numba (python3-numba has rules for Debian and Ubuntu bionic and focal
       only, so rosdep would stop on noble) and rosbags (no key, no -pip key). pip installs them,
       pinned, from the repository's pyproject.toml. -->
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
