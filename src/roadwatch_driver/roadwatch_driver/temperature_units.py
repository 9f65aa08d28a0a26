"""Temperature unit conversions, the only place where °F appears (report §3.1, §3.2).

The library works in °C internally (REP-103); the RoadWatch sensor and the applicator
guidelines of report §3.2 (15 °F / 25 °F thresholds) use °F, so conversions happen at
those edges only, through the helpers below.
"""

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


def fahrenheit_to_celsius(temperature_f: float) -> float:
    """Convert an absolute temperature from °F to °C."""
    return (temperature_f - 32.0) * 5.0 / 9.0


def celsius_to_fahrenheit(temperature_c: float) -> float:
    """Convert an absolute temperature from °C to °F."""
    return temperature_c * 9.0 / 5.0 + 32.0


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
