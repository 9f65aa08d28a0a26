# A minute of dry asphalt on an ISO 8608 class C road at 40 mph: lane changes both ways,
# a curve, 2-3 cm bumps and dips. No low friction anywhere: every pound is waste
# (tests/regression/make_bags.py).
name: rough_dry_drive
description: 60 s dry, class C roughness, 40 mph, lane changes, a curve, bumps and dips
seed: 52
duration_s: 60
speed_unit: mph
speed: {constant: 40}
roughness: rough
surfaces:
  - {surface: dry_asphalt}
manoeuvres:
  - {type: lane_change, at_time_s: 8, duration_s: 4, offset_m: 3.6, repeat_every_s: 24}
  - {type: lane_change, at_time_s: 20, duration_s: 4, offset_m: -3.6, repeat_every_s: 24}
  - {type: curve, at_distance_m: 560, radius_m: 350, length_m: 150, transition_m: 50}
bumps:
  - {at_distance_m: 90, height_m: 0.025, length_m: 0.5, repeat_every_m: 170}
  - {at_distance_m: 150, height_m: -0.03, length_m: 0.8, repeat_every_m: 230}
