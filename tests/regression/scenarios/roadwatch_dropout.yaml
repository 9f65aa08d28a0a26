# Dry asphalt onto a long icy stretch at 25 mph: the RoadWatch pavement temperature of the
# regression bag stops for 8 s while the truck is on the ice (tests/regression/make_bags.py).
name: roadwatch_dropout
description: Dry asphalt, then 360 m of ice at 25 mph (pavement temperature drops out)
seed: 41
route_length_m: 440
speed_unit: mph
speed: {constant: 25}
roughness: average
surfaces:
  - {surface: dry_asphalt, length_m: 80}
  - {surface: ice, transition_m: 2}
