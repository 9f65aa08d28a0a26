# Dry asphalt onto ice and back at 30 mph on a class B road, with 2-3 cm bumps and dips
# on every stretch, one just before each surface change (tests/regression/make_bags.py).
name: bumps_onto_ice
description: Dry, 250 m of ice, dry at 30 mph, with bumps and dips throughout
seed: 53
route_length_m: 620
speed_unit: mph
speed: {constant: 30}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 220}
  - {surface: ice, length_m: 250, transition_m: 2}
  - {surface: dry_asphalt, transition_m: 2}
bumps:
  - {at_distance_m: 60, height_m: 0.025, length_m: 0.5, repeat_every_m: 75}
  - {at_distance_m: 100, height_m: -0.03, length_m: 0.8, repeat_every_m: 110}
  - {at_distance_m: 214, height_m: 0.02, length_m: 0.4}
  - {at_distance_m: 465, height_m: -0.02, length_m: 0.6}
