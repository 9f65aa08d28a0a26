"""The composed pipeline and its configuration."""

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError, InputDataError
from friction_sensing.hann_mean import HannMeanConfig
from friction_sensing.pipeline import FrictionPipeline
from friction_sensing.pipeline_config import (
    FILTER_TYPES,
    FilterConfig,
    PipelineConfig,
    ValidityConfig,
)

from drive_signals import FS, drive


@pytest.mark.parametrize('filter_type', FILTER_TYPES)
def test_detects_ice_with_every_filter(filter_type):
    # drive() steers with an additive force, not a share of mu F_N: no steering gate
    config = PipelineConfig(
        filter=FilterConfig(filter_type=filter_type),
        steering=replace(PipelineConfig().steering, gate_force_n=0.0),
    )
    out = FrictionPipeline(config).process(**drive(40.0, 30.0, seed=1))
    dry = slice(int(10 * FS), int(29 * FS))
    icy = slice(int(32 * FS), None)
    assert np.median(out.mu[dry]) == pytest.approx(0.8, abs=0.03)
    assert np.median(out.mu[icy]) == pytest.approx(0.3, abs=0.03)
    assert not out.low_friction[dry].any()
    assert out.low_friction[icy].all()
    assert out.low_friction.dtype == np.uint8
    first_low = np.argmax(out.low_friction == 1)
    assert 0 < first_low - 30 * FS < 0.6 * FS
    assert any(e.mu_before > 0.7 and 30 * FS <= e.index < 31 * FS for e in out.events)
    assert out.valid[int(1 * FS) :].all()


def test_low_speed_and_flags_make_samples_invalid():
    run = drive(10.0, 100.0, seed=2)
    run['speed_mps'][2000:2400] = 0.5
    flags = np.zeros(4000, np.int64)
    flags[3000:3400] = 1  # SATURATED
    flags[600:1000] = 4 | 16  # DROPOUT_BEFORE, TIME_NOT_INCREASING: informational only
    out = FrictionPipeline().process(**run, flags=flags)
    assert not out.valid[2000:2400].any()
    assert out.valid[1000:2000].all()
    assert out.valid[600:1000].all()
    assert not out.valid[3200:3400].any()  # more than half of the 0.5 s window flagged
    assert np.all(np.isfinite(out.mu)) and np.all(np.isfinite(out.filtered_force_n))
    assert not out.low_friction.any()


@settings(max_examples=10, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 6000), max_size=8).map(sorted),
    filter_type=st.sampled_from(FILTER_TYPES),
)
def test_batch_split_invariance(cuts, filter_type):
    run = drive(15.0, 8.0, seed=3)
    run = {k: v[:6000] for k, v in run.items()}
    run['lateral_force_n'][1234] = np.nan
    config = PipelineConfig(filter=FilterConfig(filter_type=filter_type))
    whole = FrictionPipeline(config).process(**run)
    pipeline = FrictionPipeline(config)
    pieces = {k: np.split(v, cuts) for k, v in run.items()}
    parts = [pipeline.process(**{k: pieces[k][i] for k in run}) for i in range(len(cuts) + 1)]
    for name in ('filtered_force_n', 'mu', 'mu_sigma'):
        joined = np.concatenate([getattr(p, name) for p in parts])
        field = getattr(whole, name)
        np.testing.assert_allclose(joined, field, rtol=1e-9, atol=1e-9 * np.abs(field).max())
    for name in ('low_friction', 'valid'):
        joined = np.concatenate([getattr(p, name) for p in parts])
        np.testing.assert_array_equal(joined, getattr(whole, name))
    assert [e.index for p in parts for e in p.events] == [e.index for e in whole.events]


def test_mismatched_batch_lengths_are_rejected():
    run = drive(1.0, 10.0, seed=4)
    run['speed_mps'] = run['speed_mps'][:-1]
    with pytest.raises(InputDataError, match='speed_mps has 399 samples, expected 400'):
        FrictionPipeline().process(**run)


@pytest.mark.parametrize(
    ('build', 'message'),
    [
        (lambda: FilterConfig(filter_type='kalman'), "unknown filter_type 'kalman'"),
        (lambda: HannMeanConfig(window_s=-0.25), 'hann_mean.window_s must be > 0'),
        (lambda: ValidityConfig(min_coverage=1.5), r'min_coverage must be in \[0.0, 1.0\]'),
        (lambda: PipelineConfig(sample_rate_hz=0.0), 'sample_rate_hz must be > 0'),
        (lambda: PipelineConfig(filter={'filter_type': 'hann_mean'}), 'filter must be a'),
        (lambda: replace(PipelineConfig(), sample_rate_hz='400'), 'must be a number'),
    ],
)
def test_config_validation_messages(build, message):
    with pytest.raises(ConfigError, match=message):
        build()


def test_window_too_short_for_the_sample_rate_is_rejected():
    config = PipelineConfig(sample_rate_hz=10.0)
    with pytest.raises(ConfigError, match='at least'):
        FrictionPipeline(config)
