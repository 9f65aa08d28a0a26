# Default parameters of the friction sensing pipeline (ROS 2 parameters file).
# Report: Erdogan, Alexander, Agrawal, Rajamani, "Automated Winter Road Maintenance Using
# Road Surface Condition Measurements" (University of Minnesota). Section and equation
# numbers below refer to it. All values are SI; they are initial values to be tuned.

/**:
  ros__parameters:
    sample_rate_hz: 400.0             # [Hz] data acquisition rate (section 2.1)

filter_node:
  ros__parameters:
    filter_type: fused                # [-] butterworth | hann_mean | biased_qmf | accel_aided |
                                      #     fused (section 1.4; 2.3.2 recommends the biased QMF;
                                      #     fused = Hann mean + speed-aware QMF variance term,
                                      #     lower noise and bias in the benchmark, README.md)
    butterworth:                      # baseline linear low-pass (section 1.4.1)
      order: 2                        # [-] filter order (Figure 1.5: 2nd order)
      cutoff_hz: 1.0                  # [Hz] cut-off (Table 1.2 comparison uses 1 Hz)
    hann_mean:                        # Hann-weighted arithmetic mean (section 1.4.2)
      window_s: 0.25                  # [s] window m / fs (~250 ms delay, section 1.4.4)
    biased_qmf:                       # biased quadratic mean filter (eq. 1.4-1.7)
      window_s: 0.25                  # [s] Hann window m / fs of eq. 1.4
      initial_bias_n: 0.0             # [N] bias K at start (eq. 1.4; 0 = plain QMF eq. 1.2)
      adapt_bias: true                # [-] adapt K from long-run statistics (eq. 1.7)
      bias_time_constant_s: 60.0      # [s] forgetting time of the K regression (eq. 1.7)
      bias_smoothing_s: 0.25          # [s] low-pass of window mean/variance before regression
      bias_detrend_s: 2.0             # [s] slower average removed from them (band-pass)
      bias_prior_variance_std_n2: 500.0  # [N^2] variance swing below which K stays initial
      bias_min_n: 0.0                 # [N] lower clamp of K (keeps mu + K > 0)
      bias_max_n: 100000.0            # [N] upper clamp of K (large K = arithmetic mean)
    accel_aided:                      # accelerometer aided filter (section 1.4.3)
      smoothing_window_s: 0.025       # [s] Hann smoothing of force and vertical accel
      delays_samples: [-3, -2, -1, 0, 1, 2, 3]  # [samples] shift set P (eq. 1.8)
      correlation_window_s: 0.5       # [s] window of the correlation coefficient (eq. 1.9)
      secondary_window_s: 0.25        # [s] secondary Hann-weighted mean
      min_accel_var_m2ps4: 1.0e-6     # [(m/s^2)^2] regularises the scale estimate
      accel_mean_time_constant_s: 10.0  # [s] long-run accel mean removed (gravity, offset)
    fused:                            # Hann mean + QMF variance term (eq. 1.5, fused.py)
      window_s: 0.15                  # [s] Hann window of the mean and variance
      variance_gain: 1.0              # [-] gamma: y = m + gamma (v_ref / v) (s^2 - s_n^2) / m
      reference_speed_mps: 13.4       # [m/s] v_ref (30 mph) at which gamma applies
      min_speed_mps: 2.0              # [m/s] speeds below count as this in v_ref / v
      noise_variance_n2: 225.0        # [N^2] load-cell noise variance s_n^2 (15 N rms)
      max_correction: 1.0             # [-] variance term at most this share of the mean
    friction:                         # mu = F_lat / F_N (eq. 1.1)
      normal_force_n: 1500.0          # [N] normal force of the pneumatic dashpot (1.2.2)
      sigma_window_s: 0.5             # [s] window of the standard error of mu
      smoothing_time_constant_s: 0.5  # [s] exponential mean of the published mu (0 = none;
                                      #     the detector tests the unsmoothed filtered mu)
    validity:                         # when the estimate is published as valid
      min_speed_mps: 2.0              # [m/s] below this speed mu is not valid
      window_s: 0.2                   # [s] window for the share of good force samples
      min_coverage: 0.95              # [-] minimum share of good force samples (a window
                                      #     cut by the steering gate is not valid)
    low_speed_smoothing:              # mu averaged over road distance at low speed
      distance_m: 22.0                # [m] EWMA time constant distance / v below ...
      below_speed_mps: 6.0            # [m/s] ... this speed (13 mph; targets are 20-50
                                      #     mph; at 10 mph lane changes saturate the slip
                                      #     angle: 74 -> 1 false decisions/h, README.md)
      min_speed_mps: 2.0              # [m/s] speeds below count as this

steering_compensation_node:
  ros__parameters:                    # steering compensation (section 2.2, Figure 2.2)
    enabled: true                     # [-] subtract the lateral-acceleration term
    lpf_order: 2                      # [-] Butterworth order of the force/accel LPF
    lpf_cutoff_hz: 4.0                # [Hz] LPF cut-off: passes steering, stops 10-20 Hz
    lag_min_s: 0.0                    # [s] smallest lag searched (accel leading force > 0)
    lag_max_s: 0.25                   # [s] largest lag searched (cross-correlation)
    lag_step_s: 0.01                  # [s] lag grid step
    delay_time_constant_s: 10.0       # [s] forgetting time of the lag co-moments
    model: additive                   # [-] additive: F - s a (section 2.2) | relative:
                                      #     F / (1 + k a / v^2), one truck constant k (an
                                      #     option: fewer false decisions only by gating,
                                      #     README.md)
    initial_scale_n_per_mps2: 0.0     # [N/(m/s^2)] additive: scale s at start (2.2)
    scale_prior_accel_std_mps2: 0.05  # [m/s^2] additive: accel spread below which s stays
    initial_gain_m: 0.0               # [m] relative: gain k at start ("initial value", 2.2)
    gain_prior_curvature_std_per_m: 0.001  # [1/m] relative: a / v^2 spread below which k stays
    scale_time_constant_s: 30.0       # [s] s or k adaptation ("long period", 2.2; s goes
                                      #     as 1/v^2 and must follow speed; k: ~600 s)
    min_speed_mps: 2.0                # [m/s] relative: speeds below count as this in a / v^2
    level_floor_n: 50.0               # [N] relative: |force| floor of the log-force regression
    max_relative_correction: 0.5      # [-] relative: |k a / v^2| limited to this
    regression_cutoff_hz: 0.0         # [Hz] extra LPF of the regression signals (0 = none)
    lead_response_hz: 0.0             # [Hz] lateral accel lags the slip angle through the
                                      #     truck's roll/yaw response; a lead of this natural
                                      #     frequency cancels it (0 = no lead; the simulator's
                                      #     truck: 1.2)
    lead_damping: 0.7                 # [-] damping ratio of that response
    lead_cutoff_hz: 3.0               # [Hz] 2nd-order roll-off of the lead
    cross_axis_removal: false         # [-] remove the vertical axis' cross-axis share from
                                      #     the lateral accel (the wheel's 10-20 Hz bounce)
    cross_axis_low_hz: 5.0            # [Hz] band of the cross-axis regression: low edge ...
    cross_axis_high_hz: 30.0          # [Hz] ... and high edge
    cross_axis_time_constant_s: 60.0  # [s] forgetting time of the cross-axis regression
    curvature_source: lateral_accel   # [-] lateral demand: lateral_accel (the accelerometer,
                                      #     2.2) | yaw_rate (r * v = kappa * v^2 from
                                      #     sensor_msgs/Imu on vehicle/imu, remappable; body
                                      #     roll and sway do not reach it; the accelerometer
                                      #     where r is stale) | steering_angle (kappa * v^2,
                                      #     kappa = tan((angle - offset) / ratio) / wheelbase
                                      #     from vehicle/steering_wheel_angle, status OK only)
    yaw_rate_max_age_s: 0.1           # [s] a yaw rate older than this at a sample is not used
    steering_angle_max_age_s: 0.1     # [s] the same for the steering wheel angle (<= 1)
    steering_ratio: 20.0              # [-] steering wheel to road wheel angle (5 .. 40)
    wheelbase_m: 5.0                  # [m] kinematic bicycle model's wheelbase (2 .. 10)
    steering_angle_offset_rad: 0.0    # [rad] steering wheel angle read when straight (+-1)
    update_period_s: 0.02             # [s] lag/scale update period (section 1.4.3 allows)
    gate_force_n: 130.0               # [N] additive: force not good while |correction| >
                                      #     this (strong steering transient; the accelerometer
                                      #     lags the slip angle, section 2.2); 0 = off
    gate_relative: 0.1                # [-] relative: the same where |k a / v^2| > this
    gate_below_speed_mps: 12.0        # [m/s] ... only below this speed (27 mph; at 50 mph
                                      #     body sway gated 2 s of straight ice, README.md)
    gate_hold_s: 0.25                 # [s] the gate stays closed this long after

change_detector_node:
  ros__parameters:                    # change detection (section 1.4.5)
    method: weighted_cusum            # [-] lrt (eq. 1.12-1.13) | cusum | weighted_cusum
                                      #     (variance-weighted CUSUM of the eq. 1.12
                                      #     likelihood ratio on filtered_force / F_N; ~350 ms
                                      #     faster than lrt at the same false-decision rate
                                      #     in the benchmark, README.md)
    variance_mode: reference          # [-] lrt: reference tests the level; window: +spread
    threshold: 45.0                   # [-] lrt: threshold on Lambda (eq. 1.13)
    test_window_s: 0.75               # [s] lrt/cusum: recent window of the MLE theta
                                      #     (eq. 1.13); also the level decided on after a change
    reference_time_constant_s: 5.0    # [s] forgetting time of the reference theta_r
    min_reference_s: 1.0              # [s] reference length needed before a change fires
    decorrelation_s: 0.05             # [s] spacing of effectively independent samples
    min_sigma: 0.02                   # [-] floor of the standard deviation of mu
    cusum_drift: 0.5                  # [sigma] CUSUM allowance per sample (method cusum)
    cusum_threshold: 10.0             # [-] CUSUM alarm level (method cusum)
    mu_on_below: 0.6                  # [-] report §3.2: low friction below this (lrt/cusum:
                                      #     the level's line; = controller_node's)
    mu_off_at: 0.65                   # [-] low friction clears at or above (hysteresis)
    min_dwell_s: 1.0                  # [s] minimum time between decision switches
    weighted_enter_margin: 0.04       # [-] weighted_cusum: entering test midpoint m =
                                      #     mu_on_below + this (mu = m + span/2 against
                                      #     m - span/2: 0.64 tests 0.74 against 0.54)
    weighted_exit_margin: 0.03        # [-] weighted_cusum: leaving test midpoint =
                                      #     mu_off_at + this
    weighted_span: 0.2                # [-] weighted_cusum: distance of the two hypotheses
    weighted_threshold: 10.0          # [-] weighted_cusum: alarm level of the CUSUM (leaving
                                      #     low friction; entering it at the reference speed)
    weighted_reference_speed_mps: 13.4  # [m/s] entering alarm level = weighted_threshold x
                                      #     (this / v)^exponent: 30 mph keeps 10 ...
    weighted_speed_exponent: 2.0      # [-] ... the slip change of a manoeuvre goes as a_y / v^2
                                      #     (2.2); 0 = constant (10 mph: 90, 20 mph: 22.5)
    weighted_min_speed_mps: 2.0       # [m/s] speeds below (or not finite) count as this ...
    weighted_max_speed_mps: 17.9      # [m/s] ... and above (40 mph) as this: a floor of 5.6
                                      #     (3.6 at 50 mph decided on a dry dip of the
                                      #     skid_pad_50mph regression bag)
    mu_sigma_gain: 2.1                # [-] weighted_cusum: noise of the filtered mu per unit
                                      #     of its standard error mu_sigma (filter_node)
    adaptive_noise_window_s: 0.0      # [s] weighted_cusum: window of the online noise weight
                                      #     (spread of mu about its level / s_k, scales s_k
                                      #     up, never down; noise_weight.py); 0 = off
