# Defaults of vehicle_bus_node (J1939: CCVS1 PGN 65265 speed; VDC2 PGN 61449 steering wheel
# angle, yaw rate, lateral acceleration). Package default: a simulated truck on python-can's
# virtual bus; on the truck: interface socketcan, channel can0, simulate false.
#   ros2 run daq_driver vehicle_bus_node --ros-args --params-file vehicle_bus.yaml
vehicle_bus_node:
  ros__parameters:
    interface: virtual          # python-can interface: socketcan | virtual | ...
    channel: vehicle_sim        # can0 on the truck
    simulate: true              # drive a simulated truck on the virtual channel
    sim:
      scenario: skid_pad_30mph  # a shipped scenario name or a path (speed, lane changes, curves)
      wheelbase_m: 5.0          # m, kinematic steering model of the simulated truck
      steering_ratio: 20.0
    ccvs1:
      source_address: 0         # 0x00 engine #1; the only sender of CCVS1 accepted
    vdc2:
      source_address: 11        # 0x0B brakes system controller (stability control)
    speed: {timeout_s: 0.3}     # s; CCVS1 comes every 100 ms
    yaw_rate: {timeout_s: 0.1}  # s; VDC2 comes every 10 ms
    steering_wheel_angle: {timeout_s: 0.1}
    lateral_acceleration: {timeout_s: 0.1}
    yaw_rate_variance: 0.0      # (rad/s)^2 in vehicle/imu; 0 = unknown
    lateral_acceleration_variance: 0.0
    rejected_window_s: 5.0      # s; /diagnostics warns while a frame was refused this recently
    frame_id: base_link
    diagnostics_period_s: 1.0
