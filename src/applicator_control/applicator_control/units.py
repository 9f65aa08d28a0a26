"""Application-rate units (the MnDOT table of the report's appendix gives lb per two-lane
mile); speed and temperature conversions are in snowplow_runtime.units."""

from snowplow_runtime.units import METRES_PER_MILE

KG_PER_LB = 0.45359237
"""Exact."""
LB_PER_MILE_TO_KG_PER_KM = KG_PER_LB / (METRES_PER_MILE / 1000.0)


def lb_per_mile_to_kg_per_km(rate_lb_per_mile: float) -> float:
    """lb/mile → kg/km (the MnDOT table gives rates in lb per two-lane mile)."""
    return rate_lb_per_mile * LB_PER_MILE_TO_KG_PER_KM
