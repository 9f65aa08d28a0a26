<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>daq_driver</name>
  <version>0.1.0</version>
  <description>Friction-wheel data acquisition: load cell and dual-axis accelerometer at 400 Hz from a simulator, CSV, rosbag or a Sensoray 626 through comedi.</description>
  <maintainer email="snowplow-friction@example.com">Snowplow friction team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>friction_msgs</exec_depend>
  <exec_depend>snowplow_runtime</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>roadwatch_driver</exec_depend>  <!-- its serial link and freshness tracker -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- rosbags (bag source, MCAP export), cantools (J1939 DBC) and pynmea2 (GNSS) have no
       rosdep key: pip install rosbags cantools pynmea2 -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
