"""Temperature units of a RoadWatch frame layout (report §3.1): °F or °C by name.

The library works in °C internally (REP-103); a layout may give its fields in °F, and
these convert at that edge with the shared conversions of snowplow_runtime.units.
"""

from snowplow_runtime.units import celsius_to_fahrenheit, fahrenheit_to_celsius

from .errors import UnitError

FAHRENHEIT = "degF"
CELSIUS = "degC"

_UNIT_ALIASES: dict[str, str] = {
    "degf": FAHRENHEIT,
    "f": FAHRENHEIT,
    "°f": FAHRENHEIT,
    "fahrenheit": FAHRENHEIT,
    "degc": CELSIUS,
    "c": CELSIUS,
    "°c": CELSIUS,
    "celsius": CELSIUS,
}


def parse_temperature_unit(name: str) -> str:
    """Return the canonical unit (``degF`` or ``degC``) for a unit name or alias."""
    canonical = _UNIT_ALIASES.get(str(name).strip().lower())
    if canonical is None:
        raise UnitError(
            f"unknown temperature unit {name!r}; use one of {sorted(set(_UNIT_ALIASES))}"
        )
    return canonical


def to_celsius(value: float, unit: str) -> float:
    """Convert ``value`` expressed in ``unit`` (any accepted alias) to °C."""
    if parse_temperature_unit(unit) == FAHRENHEIT:
        return fahrenheit_to_celsius(value)
    return float(value)


def from_celsius(temperature_c: float, unit: str) -> float:
    """Convert a °C temperature to ``unit`` (any accepted alias)."""
    if parse_temperature_unit(unit) == FAHRENHEIT:
        return celsius_to_fahrenheit(temperature_c)
    return float(temperature_c)
