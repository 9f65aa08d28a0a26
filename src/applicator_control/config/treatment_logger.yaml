# Defaults of treatment_logger_node: the georeferenced treatment record of the shift.
#   ros2 run applicator_control treatment_logger_node --ros-args --params-file treatment_logger.yaml
treatment_logger_node:
  ros__parameters:
    record_file: ''               # shift GeoPackage; '' = ~/.ros/treatment_record/shift_<UTC date>.gpkg
    segment_length_m: 10.0        # m of road per record (and one per change of state)
    max_segment_s: 30.0           # s; a record also ends after this long (standing still)
    temperature_timeout_s: 5.0    # s; an older pavement or air temperature is stale
    state_timeout_s: 1.0          # s; an older relay state or decision is unknown
    fix_timeout_s: 2.0            # s; no position is interpolated across a longer GNSS gap
    max_sample_gap_s: 0.5         # s; a longer gap between friction samples is flagged
    report_period_s: 1.0          # s between /diagnostics reports
