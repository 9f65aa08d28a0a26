cmake_minimum_required(VERSION 3.8)
project(friction_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

set(msg_files
  "msg/WheelSamples.msg"
  "msg/FrictionEstimate.msg"
  "msg/FrictionDecision.msg"
  "msg/SurfaceChangeEvent.msg"
  "msg/ApplicationCommand.msg"
  "msg/ApplicatorState.msg"
  "msg/PiezoVoltage.msg"
  "msg/SlipAngleEstimate.msg"
  "msg/SteeringWheelAngle.msg"
  "msg/TreatmentSegment.msg"
  "msg/MaterialTotals.msg"
  "msg/ControllerStatus.msg"
)

set(srv_files
  "srv/SetMode.srv"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)

ament_package()
