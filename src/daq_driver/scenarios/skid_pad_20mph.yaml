# Skid pad of report §2.3.2 (Fig. 2.4) at 20 mph: ~0.5 km closed roadway, two thirds
# dry asphalt, then a gradual transition through a mixture of wet asphalt and soft ice
# to hard ice. A bumpy spot on the ice (the 30/40 mph runs of Fig. 2.5) is included.
name: skid_pad_20mph
description: Skid pad dry asphalt -> wet asphalt/soft ice mix -> ice at 20 mph
seed: 20
route_length_m: 500
speed_unit: mph
speed: {constant: 20}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 330}
  - {surface: wet_asphalt_soft_ice_mix, length_m: 50, transition_m: 15}
  - {surface: ice, transition_m: 15}
bumps:
  - {at_distance_m: 440, height_m: 0.015, length_m: 0.3, repeat_every_m: 1.5, repeat_count: 3}
