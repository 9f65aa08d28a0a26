<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>friction_sensing</name>
  <version>0.1.0</version>
  <description>Tire-road friction estimation from the friction wheel: biased quadratic mean and accelerometer-aided filters, steering compensation and likelihood-ratio change detection.</description>
  <maintainer email="snowplow-friction@example.com">Snowplow friction team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>friction_msgs</exec_depend>
  <exec_depend>snowplow_runtime</exec_depend>
  <!-- bag input of the offline command (daq_driver.bag_io; no dependency back) -->
  <exec_depend>daq_driver</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <!-- reference filters in the tests; bench/ also uses it (and daq_driver's simulator) -->
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
