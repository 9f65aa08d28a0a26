# Dry asphalt onto a long icy stretch at 25 mph. In the regression bag the RoadWatch
# pavement temperature stops for 10 s, from the dry road until well onto the ice
# (tests/regression/make_bags.py).
name: roadwatch_dropout
description: Dry asphalt, then 300 m of ice at 25 mph (pavement temperature drops out)
seed: 41
route_length_m: 420
speed_unit: mph
speed: {constant: 25}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 120}
  - {surface: ice, transition_m: 2}
