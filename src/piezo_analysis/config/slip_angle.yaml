# Defaults of slip_angle_node (report chapters 7-8). Pass your own copy with
#   ros2 run piezo_analysis slip_angle_node --ros-args --params-file slip_angle.yaml
# All parameters are read-only: they are applied when the node starts.
slip_angle_node:
  ros__parameters:
    reference_csv: ""               # zero-slip trace of this setup (CSV or bag), for f(x); required
    input_bag: ""                   # "" = analyse input_topic live; else a bag to analyse once
    input_topic: piezo/voltage      # friction_msgs/msg/PiezoVoltage (live or in input_bag)
    frame_id: piezo_sensor          # header.frame_id of the estimates
    buffer_s: 4.0                   # s of samples analysed; > longest patch (2 s) + interval
    analysis_interval_s: 0.5        # s of new samples between analyses
    diagnostics_period_s: 1.0       # s between /diagnostics reports
    speed_m_s: 0.375                # ground speed, x = v (t - t_1) (chapter 8)
    c0_f: 2.6e-09                   # piezo film capacitance C_0 [F] (section 7.1)
    ce_f: 2.2e-08                   # external capacitance C_E [F]
    rl_ohm: 22000000.0              # load resistance R_L [ohm]
    slip_a: 0.14                    # slip = a |alpha| - b [deg], alpha in V/m (section 8.1)
    slip_b: 4.0
    bk_n_per_m2: 0.0                # bk of eq. 5.24 [N/m^2]; 0 = not calibrated, no mu
    fz_n: 0.0                       # F_z [N]; 0 = from weight_lb by eq. 6.1
    weight_lb: 100.0                # weight on the link [lb]
