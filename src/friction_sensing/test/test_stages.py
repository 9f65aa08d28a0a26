"""The three node stages: their composition is FrictionPipeline, batch by batch."""

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import InputDataError
from friction_sensing.pipeline import (
    BAD_SAMPLE_FLAGS,
    FLAG_UNCOMPENSATED,
    DetectionStage,
    Estimate,
    EstimationStage,
    FrictionPipeline,
    SteeringStage,
    filter_delay_samples,
)
from friction_sensing.pipeline_config import FILTER_TYPES, FilterConfig, PipelineConfig

from drive_signals import FS, drive


def run_stages(config, run, cuts):
    steering, estimation, detection = (
        SteeringStage(config), EstimationStage(config), DetectionStage(config)
    )
    pieces = {k: np.split(v, cuts) for k, v in run.items()}
    outputs = []
    for i in range(len(cuts) + 1):
        part = {k: pieces[k][i] for k in run}
        force, flags = steering.process(
            part['lateral_force_n'], part['lateral_accel_mps2'], part['vertical_accel_mps2'],
            part['speed_mps'], part['flags'],
        )
        estimate = estimation.process(force, part['vertical_accel_mps2'], part['speed_mps'], flags)
        filtered_mu = estimate.filtered_force_n / config.friction.normal_force_n
        outputs.append((force, flags, estimate,
                        detection.process(filtered_mu, estimate.valid, estimate.mu_sigma,
                                          estimate.speed_mps)))
    return outputs


@settings(max_examples=8, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 8000), max_size=6).map(sorted),
    filter_type=st.sampled_from(FILTER_TYPES),
    lag_min_s=st.sampled_from([0.0, -0.02]),
)
def test_stages_fed_batch_by_batch_equal_the_pipeline_exactly(cuts, filter_type, lag_min_s):
    run = drive(20.0, 12.0, seed=3, flagged=True)
    config = PipelineConfig(filter=FilterConfig(filter_type=filter_type))
    config = replace(config, steering=replace(config.steering, lag_min_s=lag_min_s))
    stages = run_stages(config, run, cuts)
    pipeline = FrictionPipeline(config)
    pieces = {k: np.split(v, cuts) for k, v in run.items()}
    for i, (_, _, estimate, detection) in enumerate(stages):
        out = pipeline.process(**{k: pieces[k][i] for k in run})
        np.testing.assert_array_equal(out.filtered_force_n, estimate.filtered_force_n)
        np.testing.assert_array_equal(out.mu, estimate.mu)
        np.testing.assert_array_equal(out.mu_sigma, estimate.mu_sigma)
        np.testing.assert_array_equal(out.valid, estimate.valid)
        np.testing.assert_array_equal(estimate.speed_mps, pieces['speed_mps'][i])
        np.testing.assert_array_equal(out.low_friction, detection.low_friction)
        assert out.events == detection.events
    # ... and, within rounding, the pipeline run in one batch
    whole = FrictionPipeline(config).process(**run)
    joined_mu = np.concatenate([s[2].mu for s in stages])
    np.testing.assert_allclose(joined_mu, whole.mu, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(
        np.concatenate([s[3].low_friction for s in stages]), whole.low_friction
    )
    assert [e for s in stages for e in s[3].events] == whole.events or all(
        a.index == b.index and a.change_index == b.change_index
        for a, b in zip([e for s in stages for e in s[3].events], whole.events, strict=True)
    )


def test_stage_outputs_types_and_events():
    run = drive(40.0, 30.0, seed=1, flagged=True)
    config = PipelineConfig()
    force, flags = SteeringStage(config).process(
        run['lateral_force_n'], run['lateral_accel_mps2'], run['vertical_accel_mps2'],
        run['speed_mps'], run['flags'],
    )
    assert force.dtype == np.float64 and flags.dtype == np.uint8
    estimate = EstimationStage(config).process(
        force, run['vertical_accel_mps2'], run['speed_mps'], flags
    )
    assert isinstance(estimate, Estimate)
    assert all(a.dtype == np.float64 for a in (estimate.mu, estimate.mu_sigma))
    assert estimate.valid.dtype == bool
    detection = DetectionStage(config).process(
        estimate.filtered_force_n / config.friction.normal_force_n, estimate.valid,
        estimate.mu_sigma, estimate.speed_mps,
    )
    assert detection.low_friction.dtype == np.uint8
    assert detection.statistic.dtype == np.float64
    [event] = detection.events
    assert event.low_friction is True
    assert 30 * FS < event.index < 31 * FS
    assert 29.5 * FS < event.change_index < 30.5 * FS
    assert event.mu_before > 0.7 and event.mu_after < 0.6
    assert event.method == config.detector.method and event.statistic > event.threshold


def test_flag_semantics():
    run = drive(10.0, 100.0, seed=2, flagged=True)
    config = PipelineConfig()
    force, flags = SteeringStage(config).process(
        run['lateral_force_n'], run['lateral_accel_mps2'], run['vertical_accel_mps2'],
        run['speed_mps'], run['flags'],
    )
    # the NaN force and the upstream UNCOMPENSATED samples are (still) uncompensated ...
    assert np.all(flags[1000:1010] & FLAG_UNCOMPENSATED)
    assert np.all(flags[2600:2640] & FLAG_UNCOMPENSATED)
    # ... informational bits pass through and make nothing bad
    assert np.all(flags[1500:1520] == 4)
    assert np.count_nonzero(flags & BAD_SAMPLE_FLAGS) == 50
    assert np.all(np.isfinite(force))
    # a bad lateral acceleration marks the compensation not good
    lateral = run['lateral_accel_mps2'].copy()
    lateral[3000:3005] = np.nan
    _, flags2 = SteeringStage(config).process(run['lateral_force_n'], lateral,
                                              run['vertical_accel_mps2'], run['speed_mps'],
                                              run['flags'])
    assert np.all(flags2[3000:3005] == FLAG_UNCOMPENSATED)
    # UNCOMPENSATED makes the force bad but not the vertical acceleration or the speed
    estimation = EstimationStage(config)
    n = force.size
    bits = np.zeros(n, np.uint16)
    bits[2000:2400] = FLAG_UNCOMPENSATED
    out = estimation.process(force, run['vertical_accel_mps2'], run['speed_mps'], bits)
    assert out.valid[1000:2000].all() and not out.valid[2250:2400].any()


def test_steering_disabled_passes_through():
    run = drive(2.0, 100.0, seed=4, flagged=True)
    config = PipelineConfig()
    config = replace(config, steering=replace(config.steering, enabled=False))
    force, flags = SteeringStage(config).process(
        run['lateral_force_n'], run['lateral_accel_mps2'], run['vertical_accel_mps2'],
        run['speed_mps'], run['flags'],
    )
    np.testing.assert_array_equal(force, run['lateral_force_n'])
    np.testing.assert_array_equal(flags, run['flags'])
    assert flags is not run['flags']


def test_negative_lag_delays_force_and_flags_together():
    run = drive(5.0, 100.0, seed=5, flagged=True)
    config = PipelineConfig()
    config = replace(config, steering=replace(config.steering, lag_min_s=-0.02))
    stage = SteeringStage(config)
    assert stage.output_delay == 8
    _, flags = stage.process(run['lateral_force_n'], run['lateral_accel_mps2'],
                             run['vertical_accel_mps2'], run['speed_mps'], run['flags'])
    assert np.all(flags[1008:1018] & 2) and not np.any(flags[1000:1008] & 2)


@pytest.mark.parametrize(
    ('flags', 'message'),
    [
        (np.zeros(3, np.uint8), 'flags has 3 samples, expected 4'),
        (np.array([0, 1, -1, 0]), r'flags must lie in \[0, 65535\]'),
        (np.zeros(4, float), 'flags must be integers'),
    ],
)
def test_bad_flags_are_rejected(flags, message):
    with pytest.raises(InputDataError, match=message):
        SteeringStage(PipelineConfig()).process(np.ones(4), np.zeros(4), np.zeros(4), np.ones(4),
                                                flags)


def test_filter_delays():
    config = PipelineConfig()
    assert filter_delay_samples(replace(config.filter, filter_type='hann_mean'), FS) == 50
    assert filter_delay_samples(config.filter, FS) == 30  # fused, 0.15 s
    # 2nd-order Butterworth at 1 Hz: sqrt(2) / (2 pi) s
    butter_delay = filter_delay_samples(replace(config.filter, filter_type='butterworth'), FS)
    assert butter_delay == round(np.sqrt(2) / (2 * np.pi) * FS)
