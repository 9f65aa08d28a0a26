# Defaults of gnss_node (NMEA 0183 GGA, RMC, VTG over RS-232/USB).
#   ros2 run daq_driver gnss_node --ros-args --params-file gnss.yaml
gnss_node:
  ros__parameters:
    source: nmea                # nmea: the receiver's serial port; gpsd: a running gpsd
    gpsd: {host: 127.0.0.1, port: 2947}
    port: /dev/ttyUSB1          # the RoadWatch sensor is on ttyUSB0
    baudrate: 4800              # NMEA 0183; many receivers are set to 9600 or more
    frame_id: gnss              # the antenna
    fix_timeout_s: 2.0          # s without a valid sentence: the receiver is quiet
    poll_period_s: 0.02
    rejected_window_s: 5.0      # s; /diagnostics warns while a sentence was rejected this recently
    diagnostics_period_s: 1.0
    simulate: true              # a simulated receiver on a pty of the node's own (truck: false)
    sim:
      scenario: skid_pad_30mph  # route: the scenario's speed, lane changes and curves
      rate_hz: 1.0
