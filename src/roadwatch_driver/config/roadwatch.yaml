# Defaults of roadwatch_node (report §3.1). Pass your own copy with
#   ros2 run roadwatch_driver roadwatch_node --ros-args --params-file roadwatch.yaml
# The frame layout is documented in the package README; another firmware's frame is a
# change of the layout block below, not of the code.
roadwatch_node:
  ros__parameters:
    port: /dev/ttyUSB0          # serial device of the sensor (read-only)
    baudrate: 9600              # 8N1
    stale_timeout_s: 3.0        # s; an older reading is invalid and NaN is published
    poll_period_s: 0.05         # s between non-blocking reads
    diagnostics_period_s: 1.0   # s between /diagnostics reports
    rejected_window_s: 5.0      # s; /diagnostics warns while a frame was rejected this recently
    frame_id: roadwatch
    layout:                     # default frame: $AAAAPPPP*CC\r\n
      start_marker: "$"
      terminator: "\r\n"
      encoding: ascii
      checksum_kind: xor8          # none | xor8 | sum8, over the payload's ASCII hex characters
      checksum_position: suffix    # suffix: payload*CC ; prefix: CC*payload
      checksum_separator: "*"
      field_order: [air_temperature, pavement_temperature]
      fields:
        air_temperature:
          hex_digits: 4
          signed: true             # 16-bit two's complement
          scale: 0.1               # 0.1 degF per count
          offset: 0.0
          unit: degF
          valid_min: -60.0         # plausibility limits in the field's unit (degF)
          valid_max: 140.0
        pavement_temperature:
          hex_digits: 4
          signed: true
          scale: 0.1
          offset: 0.0
          unit: degF
          valid_min: -60.0
          valid_max: 180.0
