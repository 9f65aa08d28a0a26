# Report §2.3.1 (Fig. 2.3): from standstill to 30 mph and back to a stop on dry asphalt.
name: accel_brake_30mph
description: Standstill -> 30 mph -> standstill on dry asphalt
seed: 41
duration_s: 70
speed_unit: mph
speed:
  points: [[0, 0], [5, 0], [20, 30], [40, 30], [55, 0], [70, 0]]
roughness: average
surfaces:
  - {surface: dry_asphalt}
