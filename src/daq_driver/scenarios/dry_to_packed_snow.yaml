# Dry asphalt to packed snow at 35 mph, 25 m gradual transition.
name: dry_to_packed_snow
description: Dry asphalt -> packed snow at 35 mph
seed: 11
route_length_m: 800
speed_unit: mph
speed: {constant: 35}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 400}
  - {surface: packed_snow, transition_m: 25}
