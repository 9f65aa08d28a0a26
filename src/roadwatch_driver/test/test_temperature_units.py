"""Temperature units of a frame layout: names, aliases and conversions to °C."""

import pytest

from roadwatch_driver.errors import UnitError
from roadwatch_driver.temperature_units import (
    CELSIUS,
    FAHRENHEIT,
    from_celsius,
    parse_temperature_unit,
    to_celsius,
)


@pytest.mark.parametrize(('name', 'canonical'), [
    ('degF', FAHRENHEIT), ('F', FAHRENHEIT), ('°F', FAHRENHEIT), (' Fahrenheit ', FAHRENHEIT),
    ('degC', CELSIUS), ('c', CELSIUS), ('°C', CELSIUS), ('celsius', CELSIUS),
])
def test_unit_aliases(name: str, canonical: str) -> None:
    assert parse_temperature_unit(name) == canonical


def test_generic_conversions_follow_the_unit() -> None:
    assert to_celsius(50.0, 'F') == pytest.approx(10.0, abs=1e-12)
    assert to_celsius(10.0, 'C') == 10.0
    assert from_celsius(10.0, 'degF') == pytest.approx(50.0, abs=1e-12)
    assert from_celsius(10.0, 'degC') == 10.0


def test_unknown_unit_is_rejected_with_its_name() -> None:
    with pytest.raises(UnitError, match='kelvin'):
        parse_temperature_unit('kelvin')
