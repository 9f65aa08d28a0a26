"""Tire-road friction coefficients of the road surfaces the scenarios use.

Typical peak lateral friction of a small pneumatic wheel at ~5 deg slip (report §1.2.2,
eq. 1.1: F_lat = mu * F_N). The skid pad of §2.3.2 is dry asphalt, a mixed zone of wet
asphalt and soft ice, and hard ice.
"""

from types import MappingProxyType

SURFACE_FRICTION: MappingProxyType[str, float] = MappingProxyType(
    {
        "dry_asphalt": 0.85,
        "wet_asphalt": 0.65,
        "slush": 0.45,
        "wet_asphalt_soft_ice_mix": 0.40,
        "packed_snow": 0.35,
        "loose_snow": 0.30,
        "soft_ice": 0.25,
        "ice": 0.15,
        "black_ice": 0.10,
    }
)
