"""Unit conversions used at the edges of the library (the report mixes °F, mph and lb/mile)."""

MPH_TO_MPS = 0.44704
"""Exact: 1 mile = 1609.344 m, 1 h = 3600 s."""

LB_PER_MILE_TO_KG_PER_KM = 0.45359237 / 1.609344
"""Exact: 1 lb = 0.45359237 kg, 1 mile = 1.609344 km."""


def celsius_to_fahrenheit(temp_c: float) -> float:
    """°C → °F (the MnDOT table and §3.2 give pavement temperatures in °F)."""
    return temp_c * 9.0 / 5.0 + 32.0


def fahrenheit_to_celsius(temp_f: float) -> float:
    """°F → °C."""
    return (temp_f - 32.0) * 5.0 / 9.0


def mph_to_mps(speed_mph: float) -> float:
    """mph → m/s (Table 1.1 lists truck speeds in mph)."""
    return speed_mph * MPH_TO_MPS


def lb_per_mile_to_kg_per_km(rate_lb_per_mile: float) -> float:
    """lb/mile → kg/km (the MnDOT table gives rates in lb per two-lane mile)."""
    return rate_lb_per_mile * LB_PER_MILE_TO_KG_PER_KM
