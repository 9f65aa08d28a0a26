# Defaults of roadwatch_node (report §3.1). Pass your own copy with
#   ros2 run roadwatch_driver roadwatch_node --ros-args --params-file roadwatch.yaml
# The frame ($AAAAPPPP*CC\r\n) is documented in the package README.
roadwatch_node:
  ros__parameters:
    port: /dev/ttyUSB0          # serial device of the sensor (read-only)
    baudrate: 9600              # 8N1
    stale_timeout_s: 3.0        # s; with no accepted reading for this long, NaN is published
    poll_period_s: 0.05         # s between non-blocking reads
    diagnostics_period_s: 1.0   # s between /diagnostics reports
    rejected_window_s: 5.0      # s; /diagnostics warns while a frame was rejected this recently
    frame_id: roadwatch
    # plausibility of each reading (the XOR checksum misses some double-bit errors)
    pavement_on_below_f: 15.0   # degF; the controller's spot-treatment line (report §3.2)
    max_rate_f_per_min: 10.0    # degF/min; fastest plausible change of either temperature
    tolerance_f: 0.5            # degF; allowed change between frames on top of the rate
    confirm_frames: 3           # agreeing frames to start, to cross the line, or to jump
