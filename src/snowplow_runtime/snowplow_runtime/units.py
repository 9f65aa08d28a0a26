"""Unit conversions at the edges of the graph (SI and °C inside, REP-103).

The report gives speeds in mph (Table 1.1) and temperatures in °F (§3.1–3.2); every
package converts through these, and only where data enters or leaves. No rclpy here.
"""

METRES_PER_MILE = 1609.344
"""Exact (international mile)."""
SECONDS_PER_HOUR = 3600.0
STANDARD_GRAVITY_MPS2 = 9.80665


def mph_to_mps(speed_mph: float) -> float:
    """Miles per hour to metres per second."""
    return speed_mph * METRES_PER_MILE / SECONDS_PER_HOUR


def fahrenheit_to_celsius(temperature_f: float) -> float:
    """An absolute temperature from °F to °C."""
    return (temperature_f - 32.0) * 5.0 / 9.0


def celsius_to_fahrenheit(temperature_c: float) -> float:
    """An absolute temperature from °C to °F."""
    return temperature_c * 9.0 / 5.0 + 32.0
