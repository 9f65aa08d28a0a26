# Ten minutes of dry highway at 45 mph with lane changes, curves, slowdowns and bumps.
# Every event repeats without limit, so the same file runs for an hour with a longer
# duration (e.g. scenario_export --duration 3600).
name: long_dry_drive
description: 10 min dry drive at 45 mph with lane changes, curves, braking and bumps
seed: 21
duration_s: 600
speed_unit: mph
speed: {constant: 45}
roughness: average
surfaces:
  - {surface: dry_asphalt}
manoeuvres:
  - {type: lane_change, at_time_s: 20, duration_s: 4, offset_m: 3.6, repeat_every_s: 90}
  - {type: lane_change, at_time_s: 65, duration_s: 5, offset_m: -3.6, repeat_every_s: 90}
  - {type: curve, at_distance_m: 1200, radius_m: 400, length_m: 250, transition_m: 60,
     repeat_every_m: 3000}
  - {type: curve, at_distance_m: 2600, radius_m: -300, length_m: 180, transition_m: 50,
     repeat_every_m: 3000}
  - {type: speed_change, at_time_s: 140, to_speed: 25, rate_mps2: 1.5, hold_s: 15,
     repeat_every_s: 200}
bumps:
  - {at_distance_m: 500, height_m: 0.02, length_m: 0.4, repeat_every_m: 900}
  - {at_distance_m: 2100, height_m: -0.03, length_m: 0.8, repeat_every_m: 2700}
