# Key metrics of tests/regression/bags/dry_drive_manoeuvres replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only dry_drive_manoeuvres`, not by hand.
counts:
  /friction_wheel/samples: 3000
  /roadwatch/pavement_temperature: 150
  /friction/estimate: 3000
  /friction/surface_event: 0
  /applicator/command: 389
  /applicator/state: 780
  /diagnostics (controller_node): 77
decisions: []
mu_segments:
- from_s: 0.0
  to_s: 75.0
  mu_true: 0.85
  mu_mean: 0.857
applicator_edges: []
relay_edges: []
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 76.0
  to_s: 77.0
  reports: 2
truth:
  driven_m: 1502.7
  low_friction_m: 0
  treated_m: 0
  coverage: null
  waste: 0.0
  high_friction_treated_share: 0.0
