# Defaults of relay_node: the applicator relay output of report §3.1. An ON command is a
# lease until its valid_until; the output is OFF at start-up, when the lease ends, after
# watchdog_s without a command, on SIGINT/SIGTERM and on any error. The heartbeat output
# feeds an external watchdog that cuts the relay enable if this process dies (README).
#   ros2 run applicator_control relay_node --ros-args --params-file relay.yaml
# Bounds, checked at start-up (one FATAL line, exit 1) and on a runtime change:
#   0 < watchdog_s <= 2; 0.05 <= hardware_timeout_s <= 1;
#   0.01 <= state_period_s <= min(watchdog_s / 4, hardware_timeout_s / 2).
relay_node:
  ros__parameters:
    backend: sim                  # sim | gpiod | comedi
    active_low: true              # pin low = applicator on, as wired in report §3.1
    watchdog_s: 1.0               # s of wall time without a command before OFF; (0, 2]
    state_period_s: 0.1           # s between states, lease checks and heartbeat edges
    hardware_timeout_s: 0.25      # s the external watchdog holds the enable after an edge
    diagnostics_period_s: 1.0     # s between /diagnostics reports; [0.1, 10]
    sim:
      heartbeat: true             # model the external watchdog's heartbeat output
      pin_log: ''                 # file to append "time,relay,heartbeat" per pin write
    gpiod:
      chip_path: /dev/gpiochip0   # Linux GPIO character device
      line_offset: 0              # line driving the solid-state relay
      heartbeat_line_offset: -1   # line to the external watchdog; -1: none (WARN)
    comedi:
      device_path: /dev/comedi0   # Sensoray 626 through comedi
      subdevice: 2                # digital I/O subdevice (check with comedi_board_info)
      channel: 0
      heartbeat_channel: -1       # DIO channel to the external watchdog; -1: none (WARN)
