# Defaults of daq_node (report §1.2.2, §2.1: load cell and dual-axis accelerometer at 400 Hz).
#   ros2 run daq_driver daq_node --ros-args --params-file daq.yaml
daq_node:
  ros__parameters:
    source: sim                 # sim | csv | bag | comedi (Sensoray 626)
    sample_rate_hz: 400.0       # Hz, csv and comedi (sim: the scenario's rate)
    batch_size: 10              # samples per message: 25 ms at 400 Hz
    rate_factor: 1.0            # replay speed; 0 = as fast as subscribers keep up, lossless
    reliable: false             # sensor-data QoS for the live stream; true = reliable keep-all
    wait_for_subscribers: 1     # at rate_factor 0, start once this many subscribers listen
    publish_clock: false        # publish /clock with the data time (replay with use_sim_time)
    frame_id: friction_wheel
    zero_offset_window_s: 2.0   # s averaged by ~/zero_offset (wheel lifted, truck at rest)
    diagnostics_period_s: 1.0
    speed:
      source: analog            # analog (calibration.speed) | bus (vehicle/twist) | gnss (gnss/vel)
      bus_max_age_s: 0.3        # s; older: the samples' speed is NaN, FLAG_SPEED_STALE
      gnss_max_age_s: 1.5       # s; a 1 Hz receiver needs more than 1 s
    sim:
      scenario: skid_pad_30mph  # a shipped scenario name (share/daq_driver/scenarios) or a path
      seed: -1                  # -1: the scenario's own seed
      sensor_offsets_v: [0.0, 0.0, 0.0, 0.0]   # V, simulated sensor zero errors
    csv:
      path: ""                  # time_s, lateral_force_n, lateral_accel_mps2, vertical_accel_mps2, speed_mps
    bag:
      path: ""                  # rosbag2 directory or .mcap file with WheelSamples
      topic: ""                 # empty: the bag's only WheelSamples topic
    comedi:
      device: /dev/comedi0
      subdevice: 0              # analog input subdevice of the Sensoray 626
      channels: [0, 1, 2, 3]    # lateral force, lateral accel, vertical accel, speed
      range_index: 0            # +-10 V
    calibration:                # si = gain * (volts - offset_v)
      lateral_force: {gain: 500.0, offset_v: 0.0}      # N/V
      lateral_accel: {gain: 49.033, offset_v: 0.0}     # m/s^2 per V (0.2 V/g, +-50 g part)
      vertical_accel: {gain: 49.033, offset_v: 0.0}    # the hub sees 30 g on bumps; gravity
                                                       # is removed by the zero offset
      speed: {gain: 4.0, offset_v: 0.0}                # m/s per V
