# Key metrics of tests/regression/bags/bumps_onto_ice replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only bumps_onto_ice`, not by hand.
counts:
  /friction_wheel/samples: 842
  /roadwatch/pavement_temperature: 43
  /friction/estimate: 842
  /friction/surface_event: 1
  /applicator/command: 122
  /applicator/state: 244
  /diagnostics (controller_node): 24
decisions:
- sequence: 4009
  time_s: 10.0
  change_sequence: 3952
  low_friction: true
  mu_before: 0.915
  mu_after: 0.219
mu_segments:
- from_s: 0.0
  to_s: 9.85
  mu_true: 0.85
  mu_mean: 0.905
- from_s: 9.95
  to_s: 21.05
  mu_true: 0.15
  mu_mean: 0.187
applicator_edges:
- apply: true
  time_s: 10.45
  reason: apply
  late: true
- apply: false
  time_s: 22.05
  reason: friction_invalid
  late: false
relay_edges:
- applicator_on: true
  time_s: 10.4
- applicator_on: false
  time_s: 22.05
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 23.0
  to_s: 24.0
  reports: 2
truth:
  driven_m: 464.0
  low_friction_m: 243.3
  treated_m: 235.9
  coverage: 0.97
  waste: 0.0
  high_friction_treated_share: 0.0
