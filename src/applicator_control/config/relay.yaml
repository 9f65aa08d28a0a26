# Defaults of relay_node: the applicator relay output of report §3.1. It is OFF at
# start-up, after watchdog_s without a command, on SIGINT/SIGTERM and on any error.
#   ros2 run applicator_control relay_node --ros-args --params-file relay.yaml
relay_node:
  ros__parameters:
    backend: sim                  # sim | gpiod | comedi
    active_low: true              # pin low = applicator on, as wired in report §3.1
    watchdog_s: 1.0               # s without a command before the output is forced OFF
    state_period_s: 0.1           # s between ApplicatorState publications and watchdog checks
    gpiod:
      chip_path: /dev/gpiochip0   # Linux GPIO character device
      line_offset: 0              # line driving the solid-state relay
    comedi:
      device_path: /dev/comedi0   # Sensoray 626 through comedi
      subdevice: 2                # digital I/O subdevice (check with comedi_board_info)
      channel: 0
