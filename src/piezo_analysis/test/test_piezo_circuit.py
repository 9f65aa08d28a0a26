"""Measurement circuit G(s) (eq. 4.9) and its inverse over a patch (eq. 7.1-7.3)."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.tire_models import parabolic_pressure


def test_default_components_and_derived_constants():
    c = PiezoCircuit()
    assert (c.c0_f, c.ce_f, c.rl_ohm) == (2.6e-9, 22e-9, 22e6)
    assert c.time_constant_s == pytest.approx(22e6 * 24.6e-9)  # eq. 4.10: 0.5412 s
    assert c.cutoff_hz == pytest.approx(1 / (2 * np.pi * 0.5412), rel=1e-4)  # eq. 4.11
    assert c.proportional_gain == pytest.approx(24.6 / 2.6)  # eq. 7.3
    assert c.integral_gain_per_s == pytest.approx(1 / (22e6 * 2.6e-9))
    with pytest.raises(ValueError):
        PiezoCircuit(c0_f=0.0)


def test_forward_circuit_is_a_high_pass_with_the_eq_4_9_gains():
    c = PiezoCircuit()
    fs = 1000.0
    step = c.measured_from_developed(np.ones(5000), fs)
    # High-frequency gain C0 / (C0 + CE), then decay with tau.
    assert step[0] == pytest.approx(2.6 / 24.6, rel=1e-3)
    t = np.arange(5000) / fs
    expected = 2.6 / 24.6 * np.exp(-t / c.time_constant_s)
    assert step == pytest.approx(expected, abs=2e-4)


@given(bias=st.floats(-0.5, 0.5), start=st.integers(50, 400))
@settings(max_examples=30, deadline=None)
def test_inverse_over_patch_recovers_developed_voltage_despite_bias(bias, start):
    c = PiezoCircuit()
    fs = 1000.0
    t = np.arange(3000) / fs
    two_a, speed = 0.09, 0.375
    entry = start / fs
    developed = -3e-4 * parabolic_pressure(speed * (t - entry), two_a, 174.75, 0.025, 0.3)
    measured = c.measured_from_developed(developed, fs) + bias
    end = start + 240
    recovered = c.developed_over_patch(t[start: end + 1], measured[start: end + 1])
    assert recovered == pytest.approx(developed[start: end + 1], abs=1e-9)
