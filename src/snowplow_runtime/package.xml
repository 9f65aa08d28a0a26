<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>snowplow_runtime</name>
  <version>0.1.0</version>
  <description>What every node of the snowplow graph shares: its main() (signals, one FATAL line for a bad setting), its /diagnostics reporter, and the unit conversions at the graph's edges.</description>
  <maintainer email="snowplow-friction@example.com">Snowplow friction team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
