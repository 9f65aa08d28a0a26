"""Volts -> SI calibration, zero-offset estimation and 16-bit saturation detection."""

from __future__ import annotations

import numpy as np
import pytest

from daq_driver.calibration import (
    AdcRange,
    ChannelCalibration,
    apply_calibration,
    estimate_zero_offsets,
    with_offsets,
)
from daq_driver.errors import CalibrationError

ADC = AdcRange()  # Sensoray 626: 16 bit, +-10 V (§2.1)
# load cell: negative volts in compression (§1.2.2); 500 N/V with the sign folded in
LOAD_CELL = ChannelCalibration("lateral_force_n", gain=-500.0, offset_v=0.12)
ACCEL = ChannelCalibration("vertical_accel_mps2", gain=49.03, offset_v=2.5)


def test_codes_to_volts_is_comedis_linear_map() -> None:
    codes = np.array([0, 1, 32768, 65534, 65535])
    volts = ADC.codes_to_volts(codes)
    assert volts[0] == -10.0 and volts[-1] == 10.0
    assert volts[1] == pytest.approx(-10.0 + 20.0 / 65535)
    assert volts[2] == pytest.approx(20.0 * 32768 / 65535 - 10.0)
    assert ADC.maxdata == 65535


def test_saturated_codes_near_both_rails() -> None:
    codes = np.array([0, 2, 3, 30000, 65532, 65533, 65535])
    assert ADC.saturated_codes(codes).tolist() == [True, True, False, False, False, True, True]
    assert ADC.saturated_codes(codes, margin_codes=0).tolist() == [
        True, False, False, False, False, False, True]


def test_saturated_volts_variant() -> None:
    volts = np.array([-10.0, -9.995, -9.9, 0.0, 9.975, 9.999, 10.0, np.nan])
    assert ADC.saturated_volts(volts).tolist() == [
        True, True, False, False, False, True, True, False]


def test_linear_calibration_and_limits() -> None:
    assert LOAD_CELL.to_si(np.array([0.12, -1.88]))[1] == pytest.approx(1000.0)
    low, high = LOAD_CELL.si_limits(ADC)
    assert low == pytest.approx(-500 * 9.88) and high == pytest.approx(500 * 10.12)
    block = np.array([[-1.88, 2.5], [np.nan, 3.5]])
    si = apply_calibration(block, [LOAD_CELL, ACCEL])
    assert si[0] == pytest.approx([1000.0, 0.0])
    assert np.isnan(si[1, 0]) and si[1, 1] == pytest.approx(49.03)
    with pytest.raises(CalibrationError, match=r"expected \(n, 2\) volts"):
        apply_calibration(np.zeros((4, 3)), [LOAD_CELL, ACCEL])


def test_zero_offset_estimation_recovers_the_drift() -> None:
    rng = np.random.default_rng(0)
    n = 4000
    true_offsets = (0.31, 2.47)
    noise = 0.02
    volts = np.column_stack([o + noise * rng.standard_normal(n) for o in true_offsets])
    volts[::97, 0] = np.nan  # dropouts are ignored, not averaged in
    offsets = estimate_zero_offsets(volts, [LOAD_CELL, ACCEL])
    tolerance = 4 * noise / np.sqrt(n)
    assert offsets == pytest.approx(true_offsets, abs=tolerance)
    recalibrated = with_offsets([LOAD_CELL, ACCEL], offsets)
    assert recalibrated[0].gain == LOAD_CELL.gain
    assert np.nanmean(apply_calibration(volts, recalibrated), axis=0) == pytest.approx(
        [0.0, 0.0], abs=1e-9)


def test_zero_offset_towards_an_expected_value() -> None:
    # e.g. an accelerometer axis that reads +1 g at rest
    volts = np.full((500, 1), 2.7)
    (offset,) = estimate_zero_offsets(volts, [ACCEL], expected_si=[9.80665])
    assert ACCEL.gain * (2.7 - offset) == pytest.approx(9.80665)


def test_zero_offset_needs_enough_finite_samples() -> None:
    volts = np.full((150, 1), np.nan)
    volts[:99, 0] = 0.1
    with pytest.raises(CalibrationError, match="lateral_force_n: 99 finite samples"):
        estimate_zero_offsets(volts, [LOAD_CELL])
    with pytest.raises(CalibrationError, match="1 offsets for 2 channels"):
        with_offsets([LOAD_CELL, ACCEL], [0.0])
