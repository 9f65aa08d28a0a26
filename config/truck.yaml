# Parameters of the whole graph on the truck (report §2.1, §3.1): Sensoray 626 DAQ,
# RoadWatch on the first USB serial port, the applicator relay on the Sensoray's digital
# output. Every node reads its own section; anything not set here keeps the package
# default in src/<package>/config/. Use it with each node:
#   ros2 run daq_driver daq_node --ros-args --params-file config/truck.yaml
# or with all of them at once (full Jazzy install):
#   ros2 launch launch/snowplow.launch.py
# The offline tool reads the same file: friction_sensing offline --params-file config/truck.yaml

daq_node:
  ros__parameters:
    source: comedi
    sample_rate_hz: 400.0
    batch_size: 10                # 25 ms batches
    comedi:
      device: /dev/comedi0
      subdevice: 0
      channels: [0, 1, 2, 3]      # load cell, lateral accel, vertical accel, speed
      range_index: 0              # +-10 V
    calibration:                  # set from the sensors' data sheets; offsets by ~/zero_offset
      lateral_force: {gain: 500.0, offset_v: 0.0}
      lateral_accel: {gain: 49.033, offset_v: 0.0}
      vertical_accel: {gain: 49.033, offset_v: 0.0}
      speed: {gain: 4.0, offset_v: 0.0}

steering_compensation_node:
  ros__parameters:
    enabled: true

filter_node:
  ros__parameters:
    friction:
      normal_force_n: 1500.0      # N, set from the dashpot pressure

change_detector_node:
  ros__parameters:
    mu_threshold: 0.6             # report §3.2

roadwatch_node:
  ros__parameters:
    port: /dev/ttyUSB0
    baudrate: 9600
    stale_timeout_s: 3.0

controller_node:
  ros__parameters:
    pavement_on_below_f: 15.0     # report §3.2
    mu_on_below: 0.6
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
    watchdog_s: 1.0
    comedi:
      device_path: /dev/comedi0
      subdevice: 2                # digital I/O subdevice of the Sensoray 626: check it
      channel: 0
