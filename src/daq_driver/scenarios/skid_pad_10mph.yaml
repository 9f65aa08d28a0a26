# Skid pad of report §2.3.2 (Fig. 2.4) at 10 mph: ~0.5 km closed roadway, two thirds
# dry asphalt, then a gradual transition through a mixture of wet asphalt and soft ice
# to hard ice. A bumpy spot on the ice (the 30/40 mph runs of Fig. 2.5) is included.
name: skid_pad_10mph
description: Skid pad dry asphalt -> wet asphalt/soft ice mix -> ice at 10 mph
seed: 10
route_length_m: 500
speed_unit: mph
speed: {constant: 10}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 330}
  - {surface: wet_asphalt_soft_ice_mix, length_m: 50, transition_m: 15}
  - {surface: ice, transition_m: 15}
bumps:
  - {at_distance_m: 440, height_m: 0.015, length_m: 0.3, repeat_every_m: 1.5, repeat_count: 3}
