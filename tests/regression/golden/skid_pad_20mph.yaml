# Key metrics of tests/regression/bags/skid_pad_20mph replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only skid_pad_20mph`, not by hand.
counts:
  /friction_wheel/samples: 2238
  /roadwatch/pavement_temperature: 112
  /friction/estimate: 2238
  /friction/surface_event: 1
  /applicator/command: 296
  /applicator/state: 593
  /diagnostics (controller_node): 58
decisions:
- sequence: 15220
  time_s: 38.05
  change_sequence: 15138
  low_friction: true
  mu_before: 0.796
  mu_after: 0.593
mu_segments:
- from_s: 0.0
  to_s: 36.9
  mu_true: 0.85
  mu_mean: 0.82
- from_s: 38.6
  to_s: 42.5
  mu_true: 0.4
  mu_mean: 0.404
- from_s: 44.2
  to_s: 55.95
  mu_true: 0.15
  mu_mean: 0.15
applicator_edges:
- apply: true
  time_s: 38.5
  reason: apply
  late: false
- apply: false
  time_s: 56.9
  reason: friction_invalid
  late: false
relay_edges:
- applicator_on: true
  time_s: 38.4
- applicator_on: false
  time_s: 56.9
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 57.0
  to_s: 58.0
  reports: 2
truth:
  driven_m: 494.0
  low_friction_m: 155.7
  treated_m: 155.6
  coverage: 0.999
  waste: 0.0
  high_friction_treated_share: 0.0
