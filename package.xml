<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rot_convert</name>
  <version>0.1.0</version>
  <description>
    Orientation conversions for ROS 2: a node that republishes any orientation as quaternion,
    Euler angles and axis-angle with singularity diagnostics, a pure-Python core and the
    rot-convert command line.
  </description>
  <maintainer email="maintainers@rot-convert.dev">rot_convert maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags (rot-convert bag) has no rosdep key in Jazzy; this is its pip key. -->
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-mpmath</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
