# Defaults of controller_node: the spot-treatment law of report §3.2, MnDOT rates and the
# L/V timing of §1.2.1. Pass your own copy with
#   ros2 run applicator_control controller_node --ros-args --params-file controller.yaml
controller_node:
  ros__parameters:
    pavement_on_below_f: 15.0     # degF; spot treatment only below this (report §3.2)
    pavement_off_at_f: 16.0       # degF; the cold latch clears at or above this
    mu_on_below: 0.6              # friction below this is low (report §3.2: "arbitrary")
    mu_off_at: 0.65               # the low-friction latch clears at or above this
    min_on_s: 1.0                 # s; the applicator stays on at least this long
    max_temperature_age_s: 5.0    # s; an older pavement temperature is stale: no application
    material: winter_sand         # salt_brine_prewet | salt_blend_prewet | dry_salt | winter_sand
    condition: snow               # snow | freezing_rain (MnDOT table)
    trend: falling                # rising | steady | falling pavement temperature
    use_detector_decision: true   # low friction from the change detector, else from mu
    wheel_to_spreader_m: 6.0      # m; L of Table 1.1 (20 mph -> 671 ms ... 50 mph -> 268 ms)
    response_s: 0.1               # s from command to material on the road
    estimate_timeout_s: 0.5       # s; an older friction estimate is invalid
    control_period_s: 0.01        # s between evaluations of the law and the schedule
    heartbeat_period_s: 0.2       # s between repeats of the current command (relay watchdog)
    manual_blast_s: 5.0           # s one press of ~/manual_blast spreads for (at most 10 s)
    fleet_hint_max_age_s: 0.0     # s; other trucks' reports this recent may spread (0: off)
    fleet_hint_distance_m: 15.0   # m from the truck's fix to a reported spot
    fleet_hint_fix_timeout_s: 2.0 # s; an older fix ends hint-driven spreading at once
    mode: automatic               # automatic | advisory (the law runs, relay stays OFF) | off;
                                  # config/truck.yaml starts the truck in advisory
    mode_state_file: ''           # file keeping the mode across restarts ('' = not kept);
                                  # when it exists it wins over `mode` at start-up
