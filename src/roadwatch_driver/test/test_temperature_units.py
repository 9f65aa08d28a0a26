"""Tests of the °F/°C helpers (report §3.2 thresholds are in °F)."""

from hypothesis import given
from hypothesis import strategies as st
import pytest

from roadwatch_driver.errors import UnitError
from roadwatch_driver.temperature_units import (
    CELSIUS,
    FAHRENHEIT,
    celsius_to_fahrenheit,
    fahrenheit_to_celsius,
    from_celsius,
    parse_temperature_unit,
    to_celsius,
)


@pytest.mark.parametrize(('temperature_f', 'temperature_c'), [
    (32.0, 0.0), (212.0, 100.0), (-40.0, -40.0), (15.0, -85.0 / 9.0), (25.0, -35.0 / 9.0),
])
def test_known_points(temperature_f: float, temperature_c: float) -> None:
    assert fahrenheit_to_celsius(temperature_f) == pytest.approx(temperature_c, abs=1e-12)
    assert celsius_to_fahrenheit(temperature_c) == pytest.approx(temperature_f, abs=1e-12)


@given(st.floats(min_value=-500.0, max_value=500.0))
def test_round_trip(temperature_c: float) -> None:
    back = fahrenheit_to_celsius(celsius_to_fahrenheit(temperature_c))
    assert back == pytest.approx(temperature_c, abs=1e-12)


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
