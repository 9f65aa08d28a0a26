"""Change detector (section 1.4.5, eq. 1.12-1.13) and the low-friction decision."""

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.stats import norm

from friction_sensing.change_detector import (
    ChangeDetector,
    ChangeDetectorConfig,
    gaussian_log_likelihood,
)
from friction_sensing.errors import ConfigError
from friction_sensing.hann_mean import MovingStats
from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW

FS = 400.0


def filtered_mu(levels_and_seconds, seed, noise=0.05):
    """Piecewise constant mu with white noise, smoothed like a filter output."""
    rng = np.random.default_rng(seed)
    mu = np.concatenate([np.full(int(s * FS), level) for level, s in levels_and_seconds])
    return MovingStats(100).process(mu + noise * rng.standard_normal(mu.size)).mean


def test_log_likelihood_matches_scipy_gaussian():
    y = np.random.default_rng(0).normal(0.7, 0.1, 50)
    expected = norm.logpdf(y, 0.65, 0.12).sum()
    got = gaussian_log_likelihood(np.float64(y.size), y.mean(), y.var(), 0.65, 0.12**2)
    assert got == pytest.approx(expected, rel=1e-12)


FAST = {'threshold': 30.0, 'test_window_s': 0.25}
"""A short test window: the mechanics below are easier to time with it."""


@pytest.mark.parametrize('method', ['lrt', 'cusum'])
def test_fires_once_on_a_step(method):
    mu = filtered_mu([(0.8, 30.0), (0.3, 30.0)], seed=1)
    out = ChangeDetector(ChangeDetectorConfig(method=method, **FAST), FS).process(mu)
    assert len(out.events) == 1
    event = out.events[0]
    # One event: the decision change, within 300 ms of the step (the 100-sample smoothing
    # alone needs 125 ms to pass half of it), placed back near the step itself.
    assert 0 < event.index - 30 * FS <= 0.3 * FS
    assert abs(event.change_index - 30 * FS) <= 0.2 * FS
    assert event.change_index < event.index
    assert event.low_friction is True
    assert event.mu_before == pytest.approx(0.8, abs=0.01)
    assert event.mu_after < 0.6
    assert event.statistic > event.threshold
    assert event.method == method
    switch = np.flatnonzero(np.diff(out.low_friction.astype(int)))
    assert switch.size == 1 and switch[0] + 1 == event.index
    assert np.all(out.low_friction[int(31 * FS) :])
    assert out.level[-1] == pytest.approx(0.3, abs=0.01)


def test_onset_is_moved_back_by_the_filter_delay():
    mu = filtered_mu([(0.8, 30.0), (0.3, 30.0)], seed=1)
    config = ChangeDetectorConfig(method='lrt', **FAST)
    plain = ChangeDetector(config, FS).process(mu).events[0]
    lagged = ChangeDetector(config, FS, onset_lag_samples=50).process(mu).events[0]
    assert lagged.index == plain.index
    assert lagged.change_index == plain.change_index - 50


def test_default_detector_decides_a_step_within_a_second():
    mu = filtered_mu([(0.8, 30.0), (0.3, 30.0)], seed=1)
    out = ChangeDetector(ChangeDetectorConfig(), FS).process(mu)
    assert len(out.events) == 1
    assert 0 < out.events[0].index - 30 * FS <= 1.0 * FS
    assert out.events[0].low_friction


@pytest.mark.parametrize('method', ['lrt', 'cusum', 'weighted_cusum'])
def test_silent_on_stationary_noise(method):
    mu = filtered_mu([(0.8, 600.0)], seed=2)
    out = ChangeDetector(ChangeDetectorConfig(method=method), FS).process(mu)
    assert out.events == []
    assert not out.low_friction.any()


def test_lrt_statistic_is_small_on_stationary_noise():
    mu = filtered_mu([(0.8, 600.0)], seed=3)
    config = ChangeDetectorConfig(method='lrt')
    out = ChangeDetector(config, FS).process(mu)
    assert out.events == []
    assert out.statistic.max() < config.threshold / 2


def test_weighted_cusum_decides_a_step_and_leaves_it():
    mu = filtered_mu([(0.8, 20.0), (0.3, 10.0), (0.8, 10.0)], seed=11)
    sigma = np.full(mu.size, 0.02)
    out = ChangeDetector(ChangeDetectorConfig(), FS, onset_lag_samples=20).process(
        mu, None, sigma
    )
    assert [e.low_friction for e in out.events] == [True, False]
    down, up = out.events
    assert 0 < down.index - 20 * FS <= 0.2 * FS
    assert abs(down.change_index - 20 * FS) <= 0.15 * FS
    assert down.method == 'weighted_cusum' and down.statistic > down.threshold
    assert down.mu_before == pytest.approx(0.8, abs=0.02)
    assert down.mu_after < 0.6
    assert 0 < up.index - 30 * FS <= 0.3 * FS
    assert out.level[-1] == pytest.approx(0.8, abs=0.02)


def test_weighted_cusum_discounts_a_dip_where_the_force_is_noisy():
    # Section 1.3.2: on a rough stretch the mean falls while the variance rises; the same
    # dip to 0.55 for 0.4 s counts little when the standard error is large.
    mu = filtered_mu([(0.8, 10.0), (0.55, 0.4), (0.8, 10.0)], seed=12, noise=0.01)
    quiet = np.full(mu.size, 0.02)
    rough = quiet.copy()
    rough[int(9.8 * FS) : int(10.8 * FS)] = 0.08
    config = ChangeDetectorConfig()
    assert ChangeDetector(config, FS).process(mu, None, quiet / config.mu_sigma_gain).events
    assert not ChangeDetector(config, FS).process(mu, None, rough).events


def test_weighted_entering_threshold_follows_the_speed_schedule():
    config = ChangeDetectorConfig(weighted_threshold=10.0, weighted_reference_speed_mps=13.4,
                                  weighted_speed_exponent=2.0, weighted_min_speed_mps=2.0,
                                  weighted_max_speed_mps=26.8)
    speed = np.array([13.4, 26.8, 40.0, 6.7, 1.0, np.nan, np.inf])
    np.testing.assert_allclose(config.weighted_enter_threshold(speed),
                               [10.0, 2.5, 2.5, 40.0, 448.9, 448.9, 448.9], rtol=1e-12)
    assert config.weighted_enter_threshold(None) == 10.0
    flat = replace(config, weighted_speed_exponent=0.0)
    assert flat.weighted_enter_threshold(speed) == 10.0


def test_a_marginal_dip_decides_at_speed_but_not_when_slow():
    # The same dip and noise: its largest CUSUM value G is the entering threshold at the
    # reference speed; 20 % faster it decides (threshold G / 1.44), 20 % slower not.
    mu = filtered_mu([(0.8, 10.0), (0.58, 0.3), (0.8, 10.0)], seed=13, noise=0.01)
    sigma = np.full(mu.size, 0.02)
    never = ChangeDetectorConfig(weighted_threshold=1e9, weighted_speed_exponent=0.0)
    peak = ChangeDetector(never, FS).process(mu, None, sigma).statistic.max()
    assert peak > 1.0
    config = ChangeDetectorConfig(weighted_threshold=peak, weighted_max_speed_mps=30.0)
    v_ref = config.weighted_reference_speed_mps
    fast = ChangeDetector(config, FS).process(mu, None, sigma, np.full(mu.size, 1.2 * v_ref))
    slow = ChangeDetector(config, FS).process(mu, None, sigma, np.full(mu.size, v_ref / 1.2))
    down = fast.events[0]
    assert down.low_friction and down.threshold == pytest.approx(peak / 1.44)
    assert down.statistic > down.threshold
    assert not slow.low_friction.any() and slow.events == []
    # without a speed the threshold is the constant one: g only reaches it, never exceeds
    assert ChangeDetector(config, FS).process(mu, None, sigma).events == []


def test_leaving_low_friction_keeps_the_constant_threshold():
    mu = filtered_mu([(0.8, 20.0), (0.3, 10.0), (0.8, 10.0)], seed=11)
    sigma = np.full(mu.size, 0.02)
    config = ChangeDetectorConfig()
    slow = np.full(mu.size, 4.0)
    down, up = ChangeDetector(config, FS).process(mu, None, sigma, slow).events
    assert down.threshold == pytest.approx(config.weighted_threshold * (13.4 / 4.0) ** 2)
    assert not up.low_friction and up.threshold == config.weighted_threshold
    assert [e.index for e in ChangeDetector(config, FS).process(mu, None, sigma).events][1] \
        == up.index


def test_window_variance_mode_reacts_to_a_spread_change():
    # Same level, spread 0.02 -> 0.07: only the "window" mode (theta with the window's
    # own MLE variance) sees a change; the decision stays high in both.
    mu = filtered_mu([(0.8, 20.0)], seed=4, noise=0.02)
    rng = np.random.default_rng(5)
    mu = np.r_[mu, 0.8 + 0.07 * rng.standard_normal(int(5 * FS))]
    config = ChangeDetectorConfig(method='lrt', **FAST)
    reference = ChangeDetector(config, FS).process(mu)
    window = ChangeDetector(replace(config, variance_mode='window'), FS).process(mu)
    assert reference.statistic.max() < config.threshold
    fired = np.flatnonzero(window.statistic > config.threshold)
    assert fired.size and 0 <= fired[0] - 20 * FS <= 0.25 * FS
    assert reference.events == [] and window.events == []


def test_hysteresis_keeps_decision_between_thresholds():
    # Low at 0.3, then 0.62 (between 0.6 on and 0.65 off): stays low; 0.8 releases it.
    mu = filtered_mu([(0.8, 10.0), (0.3, 10.0), (0.62, 10.0), (0.8, 10.0)], seed=6, noise=0.005)
    out = ChangeDetector(ChangeDetectorConfig(method='lrt', **FAST), FS).process(mu)
    assert [e.low_friction for e in out.events] == [True, False]
    assert out.events[1].mu_before == pytest.approx(0.62, abs=0.01)
    assert out.events[1].mu_after > 0.65
    assert out.low_friction[int(19 * FS) : int(30 * FS)].all()
    assert not out.low_friction[int(31 * FS) :].any()
    assert np.count_nonzero(np.diff(out.low_friction.astype(int))) == 2


def test_minimum_dwell_separates_switches():
    mu = filtered_mu([(0.8, 10.0), (0.3, 0.5), (0.8, 10.0)], seed=7, noise=0.005)
    config = ChangeDetectorConfig(min_dwell_s=2.0, min_reference_s=0.2)
    out = ChangeDetector(config, FS).process(mu)
    switches = np.flatnonzero(np.diff(out.low_friction.astype(int)))
    assert switches.size == 2
    assert switches[1] - switches[0] == pytest.approx(2.0 * FS, abs=1)


def test_invalid_samples_are_skipped():
    mu = filtered_mu([(0.8, 20.0)], seed=8)
    valid = np.ones(mu.size, bool)
    valid[4000:6000] = False
    corrupted = mu.copy()
    corrupted[4000:5000] = 0.05  # garbage while invalid
    corrupted[5000:6000] = np.nan
    out = ChangeDetector(ChangeDetectorConfig(), FS).process(corrupted, valid)
    assert out.events == []
    assert not out.low_friction.any()


@settings(max_examples=25, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 8000), max_size=10).map(sorted),
    method=st.sampled_from(['lrt', 'cusum', 'weighted_cusum']),
)
def test_batch_split_invariance(cuts, method):
    mu = filtered_mu([(0.8, 6.0), (0.3, 4.0), (0.9, 10.0)], seed=9)[:8000]
    valid = np.ones(mu.size, bool)
    valid[3000:3100] = False
    sigma = np.linspace(0.01, 0.03, mu.size)
    speed = np.linspace(25.0, 5.0, mu.size)
    config = ChangeDetectorConfig(
        method=method, min_dwell_s=0.5, min_reference_s=0.5, **FAST
    )
    whole = ChangeDetector(config, FS, onset_lag_samples=30).process(mu, valid, sigma, speed)
    stage = ChangeDetector(config, FS, onset_lag_samples=30)
    parts = [
        stage.process(m, v, g, u)
        for m, v, g, u in zip(*(np.split(a, cuts) for a in (mu, valid, sigma, speed)),
                              strict=True)
    ]
    np.testing.assert_array_equal(
        np.concatenate([p.low_friction for p in parts]), whole.low_friction
    )
    for name in ('statistic', 'level'):
        joined = np.concatenate([getattr(p, name) for p in parts])
        field = getattr(whole, name)
        np.testing.assert_allclose(joined, field, rtol=1e-9, atol=1e-12)
    events = [e for p in parts for e in p.events]
    assert [(e.index, e.change_index, e.low_friction, e.method) for e in events] == [
        (e.index, e.change_index, e.low_friction, e.method) for e in whole.events
    ]
    assert [e.low_friction for e in whole.events] == [True, False]
    for a, b in zip(events, whole.events, strict=True):
        assert a.mu_before == pytest.approx(b.mu_before, rel=1e-9)
        assert a.mu_after == pytest.approx(b.mu_after, rel=1e-9)
        assert a.statistic == pytest.approx(b.statistic, rel=1e-9)
        assert a.threshold == pytest.approx(b.threshold, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(0, 16000), max_size=10).map(sorted))
def test_batch_split_invariance_with_the_online_noise_weight(cuts):
    # the spread is 1-3 x the assumed s_k, so the weight moves, and the step still decides
    mu = filtered_mu([(0.8, 20.0), (0.3, 10.0), (0.9, 10.0)], seed=9, noise=0.3)[:16000]
    sigma = np.linspace(0.005, 0.015, mu.size)
    config = ChangeDetectorConfig(adaptive_noise_window_s=5.0, min_dwell_s=0.5,
                                  min_reference_s=0.5)
    whole = ChangeDetector(config, FS).process(mu, None, sigma)
    stage = ChangeDetector(config, FS)
    parts = [stage.process(m, None, g)
             for m, g in zip(np.split(mu, cuts), np.split(sigma, cuts), strict=True)]
    np.testing.assert_array_equal(
        np.concatenate([p.low_friction for p in parts]), whole.low_friction
    )
    for name in ('statistic', 'level'):
        joined = np.concatenate([getattr(p, name) for p in parts])
        np.testing.assert_allclose(joined, getattr(whole, name), rtol=1e-9, atol=1e-12)
    assert [e.index for p in parts for e in p.events] == [e.index for e in whole.events]
    assert [e.low_friction for e in whole.events] == [True, False]


def test_the_online_noise_weight_turns_a_rough_stretch_into_evidence_needed():
    # a dry road whose filtered mu spreads ~3 x s_k, then a real step to 0.3 and back
    mu = filtered_mu([(0.8, 60.0), (0.3, 20.0), (0.8, 20.0)], seed=21, noise=0.6)
    sigma = np.full(mu.size, 0.01)
    speed = np.full(mu.size, 13.4)
    off = ChangeDetector(ChangeDetectorConfig(), FS).process(mu, None, sigma, speed)
    on = ChangeDetector(ChangeDetectorConfig(adaptive_noise_window_s=30.0), FS).process(
        mu, None, sigma, speed)
    assert sum(e.low_friction and e.index < 60 * FS for e in off.events) >= 5
    assert [e.low_friction for e in on.events] == [True, False]
    assert 0 < on.events[0].index - 60 * FS <= 0.5 * FS
    assert 0 < on.events[1].index - 80 * FS <= 1.0 * FS


def test_on_a_quiet_road_the_online_noise_weight_changes_nothing():
    # the spread stays below s_k: the weight is the configured gain, bit for bit
    mu = filtered_mu([(0.8, 20.0), (0.3, 10.0), (0.8, 10.0)], seed=22, noise=0.05)
    sigma = np.full(mu.size, 0.02)
    off = ChangeDetector(ChangeDetectorConfig(), FS).process(mu, None, sigma)
    on = ChangeDetector(ChangeDetectorConfig(adaptive_noise_window_s=30.0), FS).process(
        mu, None, sigma)
    np.testing.assert_array_equal(on.statistic, off.statistic)
    np.testing.assert_array_equal(on.low_friction, off.low_friction)
    assert [e.index for e in on.events] == [e.index for e in off.events]


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=200),
    st.sampled_from(['lrt', 'cusum']),
)
def test_outputs_are_finite_for_any_input(values, method):
    config = ChangeDetectorConfig(method=method, min_reference_s=0.01)
    out = ChangeDetector(config, FS).process(np.array(values))
    assert np.all(np.isfinite(out.statistic))
    for event in out.events:
        assert np.isfinite([event.mu_before, event.mu_after, event.statistic]).all()


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [
        ({'mu_on_below': 1.5}, r'mu_on_below must be in \[0.0, 1.0\]'),
        ({'mu_off_at': -0.1}, 'mu_off_at'),
        ({'mu_on_below': 0.7, 'mu_off_at': 0.6}, 'must be >= mu_on_below'),
        ({'method': 'glr'}, "unknown change_detector.method 'glr'"),
        ({'test_window_s': -0.25}, 'test_window_s'),
        ({'threshold': 0.0}, 'threshold'),
        ({'weighted_speed_exponent': -1.0}, r'weighted_speed_exponent must be in \[0.0, 4.0\]'),
        ({'weighted_reference_speed_mps': 0.0}, 'weighted_reference_speed_mps'),
        ({'weighted_min_speed_mps': float('nan')}, 'weighted_min_speed_mps'),
        ({'weighted_min_speed_mps': 20.0}, 'weighted_max_speed_mps = 17.9 must be >= '),
        ({'adaptive_noise_window_s': -1.0}, 'adaptive_noise_window_s'),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        replace(ChangeDetectorConfig(), **kwargs)


@pytest.mark.parametrize('method', ['lrt', 'cusum', 'weighted_cusum'])
@pytest.mark.parametrize('speed_mps', [4.5, 13.4, 22.4])
def test_the_rule_of_section_3_2_whatever_the_method(method, speed_mps):
    """mu_on_below 0.6 and mu_off_at 0.65 frame every method's margins: a steady 0.66 is
    never low, a steady 0.55 always becomes low, at 10, 30 and 50 mph."""
    config = ChangeDetectorConfig(method=method)
    assert (config.mu_on_below, config.mu_off_at) == (MU_ON_BELOW, MU_OFF_AT)
    for seed in range(3):
        for level, low in ((0.66, False), (0.55, True)):
            mu = filtered_mu([(0.8, 10.0), (level, 30.0)], seed=seed, noise=0.05)
            out = ChangeDetector(config, FS).process(mu, None, np.full(mu.size, 0.02),
                                                     np.full(mu.size, speed_mps))
            steady = out.low_friction[int(15 * FS):]
            assert steady.all() if low else not out.low_friction.any(), (level, seed)
