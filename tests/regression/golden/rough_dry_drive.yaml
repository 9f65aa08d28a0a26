# Key metrics of tests/regression/bags/rough_dry_drive replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only rough_dry_drive`, not by hand.
counts:
  /friction_wheel/samples: 2400
  /roadwatch/pavement_temperature: 120
  /friction/estimate: 2400
  /friction/surface_event: 0
  /applicator/command: 314
  /applicator/state: 630
  /diagnostics (controller_node): 62
decisions: []
mu_segments:
- from_s: 0.0
  to_s: 60.0
  mu_true: 0.85
  mu_mean: 0.914
applicator_edges: []
relay_edges: []
relay_ended_off: true
alerts:
- reason: friction_invalid
  from_s: 1.0
  to_s: 1.0
  reports: 1
- reason: friction_invalid
  from_s: 61.0
  to_s: 62.0
  reports: 2
truth:
  driven_m: 1066.9
  low_friction_m: 0
  treated_m: 0
  coverage: null
  waste: 0.0
  high_friction_treated_share: 0.0
