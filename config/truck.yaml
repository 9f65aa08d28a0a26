# Parameters of the whole graph on the truck (report §2.1, §3.1): Sensoray 626 DAQ,
# RoadWatch on the first USB serial port, the applicator relay on the Sensoray's digital
# output. Every node reads its own section; anything not set here keeps the package
# default in src/<package>/config/. Use it with each node:
#   ros2 run daq_driver daq_node --ros-args --params-file config/truck.yaml
# or with all of them at once (full Jazzy install):
#   ros2 launch launch/snowplow.launch.py
# The offline tool reads the same file: friction_sensing offline --params-file config/truck.yaml
#
# What the truck's J1939 bus (SocketCAN can0, brought up at 250 or 500 kbit/s by the
# system, e.g. `ip link set can0 up type can bitrate 250000`) must carry:
#   * CCVS1, PGN 65265 (0xFEF1), every 100 ms, from ccvs1.source_address (0x00 engine #1
#     here; the brakes 0x0B or the cluster 0x17 on some trucks): SPN 84 wheel-based
#     vehicle speed. Required: it is daq_node's speed (speed.source: bus).
#   * VDC2, PGN 61449 (0xF009), every 10 ms, from vdc2.source_address (0x0B brakes, on
#     trucks with stability control): SPN 1807 steering wheel angle, SPN 1808 yaw rate,
#     SPN 1809 lateral acceleration. Optional: with it the steering compensation can take
#     the yaw rate instead of the lateral accelerometer (steering_compensation_node below).
# Check with `candump can0,18FEF100:03FFFF00 can0,18F00900:03FFFF00` (can-utils) which
# source addresses send them. The GNSS receiver (NMEA 0183 GGA, RMC, VTG) is on ttyUSB1.

vehicle_bus_node:
  ros__parameters:
    interface: socketcan
    channel: can0
    simulate: false
    ccvs1:
      source_address: 0           # the sender of CCVS1 on this truck: check with candump
    vdc2:
      source_address: 11          # 0x0B brakes system controller
    speed: {timeout_s: 0.3}       # s, three CCVS1 periods
    yaw_rate: {timeout_s: 0.1}    # s, ten VDC2 periods

gnss_node:
  ros__parameters:
    port: /dev/ttyUSB1
    baudrate: 4800                # set to the receiver's NMEA output rate
    simulate: false
    fix_timeout_s: 2.0

daq_node:
  ros__parameters:
    source: comedi
    speed:
      source: bus                 # CCVS1 wheel-based speed; gnss as the fallback; pulse for
                                  # a VSS wire on the 626's counter (set pulses_per_m)
      bus_max_age_s: 0.3
      gnss_max_age_s: 1.5
    sample_rate_hz: 400.0
    batch_size: 10                # 25 ms batches
    comedi:
      device: /dev/comedi0
      subdevice: 0
      channels: [0, 1, 2, 3]      # load cell, lateral accel, vertical accel, speed (unused)
      range_index: 0              # +-10 V
    calibration:                  # set from the sensors' data sheets; offsets by ~/zero_offset
      lateral_force: {gain: 500.0, offset_v: 0.0}
      lateral_accel: {gain: 49.033, offset_v: 0.0}
      vertical_accel: {gain: 49.033, offset_v: 0.0}
      speed: {gain: 4.0, offset_v: 0.0}

steering_compensation_node:
  ros__parameters:
    enabled: true
    # With VDC2 (vehicle_bus_node's vehicle/imu) or an IMU driver remapped to vehicle/imu:
    # the lateral demand from the yaw rate, F / (1 + k r / v) with this truck's k
    # (docs/design/curvature_compensation.md):
    # curvature_source: yaw_rate
    # model: relative
    # initial_gain_m: 22.9        # m, k of this truck (the simulator's truck: 22.9)
    # scale_time_constant_s: 600.0
    # Or, with VDC2's steering wheel angle (vehicle/steering_wheel_angle) and no yaw rate:
    # curvature_source: steering_angle
    # steering_ratio: 20.0        # this truck's steering wheel to road wheel ratio
    # wheelbase_m: 5.0            # m, this truck's wheelbase

filter_node:
  ros__parameters:
    friction:
      normal_force_n: 1500.0      # N, set from the dashpot pressure

change_detector_node:
  ros__parameters:
    mu_on_below: 0.6              # report §3.2; = controller_node's (it warns otherwise)
    mu_off_at: 0.65

roadwatch_node:
  ros__parameters:
    port: /dev/ttyUSB0
    baudrate: 9600
    stale_timeout_s: 3.0
    pavement_on_below_f: 15.0     # = controller_node's: frames must agree to cross it

controller_node:
  ros__parameters:
    pavement_on_below_f: 15.0     # report §3.2
    mu_on_below: 0.6
    mu_off_at: 0.65
    material: winter_sand
    condition: snow
    wheel_to_spreader_m: 6.0      # measure on the truck: friction wheel to spinner
    response_s: 0.1               # measure: command to material on the road
    mode: advisory                # the safe start: the law shows where it would treat, the
                                  # driver chooses automatic from the cab (~/set_mode)
    mode_state_file: /var/lib/snowplow/controller_mode.json  # the driver's choice survives
                                  # a restart of the controller

relay_node:
  ros__parameters:
    backend: comedi
    active_low: true              # report §3.1
    watchdog_s: 1.0               # (0, 2] s
    state_period_s: 0.1           # <= watchdog_s / 4 and <= hardware_timeout_s / 2
    hardware_timeout_s: 0.25      # [0.05, 1] s: the monostable's RC (applicator README)
    comedi:
      device_path: /dev/comedi0
      subdevice: 2                # digital I/O subdevice of the Sensoray 626: check it
      channel: 0                  # the active-low SSR input
      heartbeat_channel: 1        # to the retriggerable monostable holding the SSR enable

treatment_logger_node:
  ros__parameters:
    record_file: /var/lib/snowplow/shift.gpkg   # the shift's GeoPackage (appended on restart)
    segment_length_m: 10.0
