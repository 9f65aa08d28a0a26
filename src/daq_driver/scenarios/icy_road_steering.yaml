# Icy road at 25 mph with lane changes and curves: steering moves the (small) ice force.
name: icy_road_steering
description: Ice at 25 mph with lane changes, curves and a few bumps
seed: 31
duration_s: 240
speed_unit: mph
speed: {constant: 25}
roughness: average
surfaces:
  - {surface: ice}
manoeuvres:
  - {type: lane_change, at_time_s: 15, duration_s: 5, offset_m: 3.6, repeat_every_s: 60}
  - {type: lane_change, at_time_s: 45, duration_s: 5, offset_m: -3.6, repeat_every_s: 60}
  - {type: curve, at_distance_m: 700, radius_m: 150, length_m: 120, transition_m: 40,
     repeat_every_m: 1500}
  - {type: curve, at_distance_m: 1300, radius_m: -200, length_m: 100, transition_m: 40,
     repeat_every_m: 1500}
bumps:
  - {at_distance_m: 400, height_m: 0.015, length_m: 0.3, repeat_every_m: 650}
