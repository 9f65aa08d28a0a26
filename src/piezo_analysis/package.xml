<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>piezo_analysis</name>
  <version>0.1.0</version>
  <description>Offline in-tire piezo sensor analysis: contact patch, slip angle and friction (report chapters 5-8).</description>
  <maintainer email="snowplow-friction@example.com">Snowplow friction team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>friction_msgs</exec_depend>
  <exec_depend>snowplow_runtime</exec_depend>
  <!-- rosbags (bag input) has no rosdep key: pip install rosbags (requirements.txt) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
