"""snowplow_runtime.units: the edge conversions (Table 1.1 in mph, §3.2 in °F)."""

from hypothesis import given
from hypothesis import strategies as st
import pytest

from snowplow_runtime.units import celsius_to_fahrenheit, fahrenheit_to_celsius, mph_to_mps


@pytest.mark.parametrize(('temperature_f', 'temperature_c'), [
    (32.0, 0.0), (212.0, 100.0), (-40.0, -40.0), (15.0, -85.0 / 9.0), (25.0, -35.0 / 9.0),
])
def test_known_temperatures(temperature_f: float, temperature_c: float) -> None:
    assert fahrenheit_to_celsius(temperature_f) == pytest.approx(temperature_c, abs=1e-12)
    assert celsius_to_fahrenheit(temperature_c) == pytest.approx(temperature_f, abs=1e-12)


@given(st.floats(min_value=-500.0, max_value=500.0))
def test_temperature_round_trip(temperature_c: float) -> None:
    back = fahrenheit_to_celsius(celsius_to_fahrenheit(temperature_c))
    assert back == pytest.approx(temperature_c, abs=1e-12)


def test_table_1_1_speeds() -> None:
    # L / V = 6 m at 50 mph is the report's 268 ms (Table 1.1)
    assert mph_to_mps(50.0) == pytest.approx(22.352, abs=1e-12)
    assert 6.0 / mph_to_mps(50.0) == pytest.approx(0.268, abs=5e-4)
