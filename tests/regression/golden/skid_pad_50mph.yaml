# Key metrics of tests/regression/bags/skid_pad_50mph replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only skid_pad_50mph`, not by hand.
counts:
  /friction_wheel/samples: 895
  /roadwatch/pavement_temperature: 45
  /friction/estimate: 895
  /friction/surface_event: 1
  /applicator/command: 128
  /applicator/state: 257
  /diagnostics (controller_node): 25
decisions:
- sequence: 6022
  time_s: 15.05
  change_sequence: 5974
  low_friction: true
  mu_before: 0.857
  mu_after: 0.607
mu_segments:
- from_s: 0.0
  to_s: 14.75
  mu_true: 0.85
  mu_mean: 0.86
- from_s: 15.45
  to_s: 17.0
  mu_true: 0.4
  mu_mean: 0.396
- from_s: 17.65
  to_s: 22.35
  mu_true: 0.15
  mu_mean: 0.172
applicator_edges:
- apply: true
  time_s: 15.55
  reason: apply
  late: true
- apply: false
  time_s: 23.4
  reason: friction_invalid
  late: false
relay_edges:
- applicator_on: true
  time_s: 15.45
- applicator_on: false
  time_s: 23.4
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 24.0
  to_s: 25.0
  reports: 2
truth:
  driven_m: 494.0
  low_friction_m: 155.7
  treated_m: 152.4
  coverage: 0.979
  waste: 0.0
  high_friction_treated_share: 0.0
