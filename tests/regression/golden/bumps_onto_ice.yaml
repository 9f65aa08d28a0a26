# Key metrics of tests/regression/bags/bumps_onto_ice replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only bumps_onto_ice`, not by hand.
counts:
  /friction_wheel/samples: 1850
  /roadwatch/pavement_temperature: 93
  /friction/estimate: 1850
  /friction/surface_event: 2
  /applicator/command: 248
  /applicator/state: 481
  /diagnostics (controller_node): 49
decisions:
- sequence: 6634
  time_s: 16.6
  change_sequence: 6586
  low_friction: true
  mu_before: 0.871
  mu_after: 0.325
- sequence: 14112
  time_s: 35.3
  change_sequence: 14062
  low_friction: false
  mu_before: 0.171
  mu_after: 0.801
mu_segments:
- from_s: 0.0
  to_s: 16.4
  mu_true: 0.85
  mu_mean: 0.876
- from_s: 16.55
  to_s: 35.05
  mu_true: 0.15
  mu_mean: 0.167
- from_s: 35.2
  to_s: 46.25
  mu_true: 0.85
  mu_mean: 0.845
applicator_edges:
- apply: true
  time_s: 17.0
  reason: apply
  late: false
- apply: false
  time_s: 35.6
  reason: friction_ok
  late: false
relay_edges:
- applicator_on: true
  time_s: 16.95
- applicator_on: false
  time_s: 35.55
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 48.0
  to_s: 49.0
  reports: 2
truth:
  driven_m: 614.0
  low_friction_m: 250.6
  treated_m: 249.4
  coverage: 0.992
  waste: 0.003
  high_friction_treated_share: 0.0014
