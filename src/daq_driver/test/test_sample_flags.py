"""Per-sample flags: NaN and saturation are flagged, values are left as read."""

from __future__ import annotations

import numpy as np
import pytest

from daq_driver.sample_flags import UNUSABLE, SampleFlag, flag_batch, usable


def test_non_finite_in_any_channel_is_flagged_and_kept() -> None:
    force = np.array([100.0, np.nan, 120.0, 130.0])
    accel = np.array([0.1, 0.2, np.inf, 0.4])
    flags = flag_batch({"force": force, "accel": accel})
    assert flags.tolist() == [0, SampleFlag.NON_FINITE, SampleFlag.NON_FINITE, 0]
    assert np.isnan(force[1]) and np.isinf(accel[2])  # not replaced
    assert usable(flags).tolist() == [True, False, False, True]


def test_values_at_or_beyond_limits_are_saturated() -> None:
    force = np.array([-5000.0, -4999.0, 0.0, 4999.0, 5000.0, 6000.0])
    flags = flag_batch({"force": force, "speed": np.zeros(6)}, {"force": (-5000.0, 5000.0)})
    saturated = (flags & SampleFlag.SATURATED) != 0
    assert saturated.tolist() == [True, False, False, False, True, True]
    assert not np.any(flags & SampleFlag.NON_FINITE)


def test_flags_combine() -> None:
    flags = flag_batch({"a": np.array([np.inf])}, {"a": (-1.0, 1.0)})
    assert SampleFlag(int(flags[0])) == SampleFlag.NON_FINITE | SampleFlag.SATURATED
    assert UNUSABLE & SampleFlag.DROPOUT_BEFORE == 0
    assert usable(np.array([SampleFlag.DROPOUT_BEFORE])).tolist() == [True]


def test_channels_must_have_equal_length() -> None:
    with pytest.raises(ValueError, match="differ in length"):
        flag_batch({"a": np.zeros(3), "b": np.zeros(4)})
