"""Unit conversions used at the edges (scenario files, report tables). SI inside."""

METRES_PER_MILE = 1609.344
SECONDS_PER_HOUR = 3600.0
STANDARD_GRAVITY_MPS2 = 9.80665


def mph_to_mps(speed_mph: float) -> float:
    """Miles per hour to metres per second (report Table 1.1 speeds are in mph)."""
    return speed_mph * METRES_PER_MILE / SECONDS_PER_HOUR
