# Key metrics of tests/regression/bags/roadwatch_dropout replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only roadwatch_dropout`, not by hand.
counts:
  /friction_wheel/samples: 1504
  /roadwatch/pavement_temperature: 57
  /friction/estimate: 1504
  /friction/surface_event: 1
  /applicator/command: 204
  /applicator/state: 408
  /diagnostics (controller_node): 40
decisions:
- sequence: 4381
  time_s: 10.95
  change_sequence: 4321
  low_friction: true
  mu_before: 0.829
  mu_after: 0.405
mu_segments:
- from_s: 0.0
  to_s: 10.75
  mu_true: 0.85
  mu_mean: 0.84
- from_s: 10.9
  to_s: 37.6
  mu_true: 0.15
  mu_mean: 0.154
applicator_edges:
- apply: true
  time_s: 14.15
  reason: apply
  late: true
- apply: false
  time_s: 38.6
  reason: friction_invalid
  late: false
relay_edges:
- applicator_on: true
  time_s: 14.05
- applicator_on: false
  time_s: 38.6
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: temperature_stale
  from_s: 9.0
  to_s: 14.0
  reports: 6
- reason: friction_invalid
  from_s: 39.0
  to_s: 40.0
  reports: 2
truth:
  driven_m: 414.0
  low_friction_m: 257.6
  treated_m: 261.6
  coverage: 1.0
  waste: 0.0
  high_friction_treated_share: 0.0
