# Wet asphalt to slush at 25 mph, 30 m gradual transition (small friction step).
name: wet_to_slush
description: Wet asphalt -> slush at 25 mph
seed: 12
route_length_m: 800
speed_unit: mph
speed: {constant: 25}
roughness: average
surfaces:
  - {surface: wet_asphalt, length_m: 400}
  - {surface: slush, transition_m: 30}
