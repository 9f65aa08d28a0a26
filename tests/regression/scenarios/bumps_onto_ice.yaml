# Dry asphalt onto ice at 50 mph on a class B road, with 2-3 cm bumps and dips on both
# stretches, one just before the ice (tests/regression/make_bags.py). Its edges are clear
# of the replay's 2 m bound between late and on time: the ON edge misses about 6 m (at
# 30 mph it missed about 2 m, late in one replay and on time in the next; leaving the ice
# at 50 mph did the same). Below 12 m/s the steering gate flags these bumps:
# docs/benchmarks.md, "Applicator coverage".
name: bumps_onto_ice
description: Dry, then 250 m of ice at 50 mph, with bumps and dips throughout
seed: 53
route_length_m: 470
speed_unit: mph
speed: {constant: 50}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 220}
  - {surface: ice, transition_m: 2}
bumps:
  - {at_distance_m: 60, height_m: 0.025, length_m: 0.5, repeat_every_m: 75}
  - {at_distance_m: 100, height_m: -0.03, length_m: 0.8, repeat_every_m: 110}
  - {at_distance_m: 214, height_m: 0.02, length_m: 0.4}
