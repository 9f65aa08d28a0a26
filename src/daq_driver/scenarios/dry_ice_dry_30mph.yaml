# Dry asphalt -> ~100 m of ice -> dry asphalt at 30 mph (the Fig. 1.3 situation, both ways).
name: dry_ice_dry_30mph
description: Dry asphalt, 100 m ice stretch, dry asphalt at 30 mph
seed: 3
route_length_m: 500
speed_unit: mph
speed: {constant: 30}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 200}
  - {surface: ice, length_m: 100, transition_m: 2}
  - {surface: dry_asphalt, transition_m: 2}
