"""§3.2 spot-treatment control law: thresholds, hysteresis, minimum on-time, faults."""

import math

import pytest

from applicator_control.control_law import (
    ControlInputs,
    ControlLawConfig,
    Reason,
    SpotTreatmentControlLaw,
)
from applicator_control.errors import ConfigurationError, InvalidInputError, UnknownNameError
from snowplow_runtime.units import fahrenheit_to_celsius


def inputs(t=0.0, mu=0.3, temp_f=10.0, age=0.1, mu_valid=True, low_friction=None):
    temp_c = None if temp_f is None else fahrenheit_to_celsius(temp_f)
    return ControlInputs(
        t=t,
        mu=mu,
        mu_valid=mu_valid,
        pavement_temp_c=temp_c,
        temp_age_s=age,
        low_friction=low_friction,
    )


@pytest.fixture
def law():
    return SpotTreatmentControlLaw(ControlLawConfig(min_on_s=1.0, max_temp_age_s=5.0))


@pytest.mark.parametrize(
    ('temp_f', 'apply', 'row'),
    [
        (35.0, False, None),
        (27.0, False, None),
        (22.0, False, None),
        (17.0, False, None),
        (10.0, True, 15),
        (-5.0, True, 16),
    ],
)
def test_each_temperature_band_with_low_friction(law, temp_f, apply, row):
    decision = law.step(inputs(mu=0.3, temp_f=temp_f))
    assert decision.apply is apply
    if apply:
        assert decision.reason is Reason.APPLY
        assert decision.rate.row == row
        assert decision.rate.default_lb_per_two_lane_mile == 625.0
        assert decision.rate.default_lb_per_lane_mile == 312.5
    else:
        assert decision.reason is Reason.PAVEMENT_NOT_COLD
        assert decision.rate is None


@pytest.mark.parametrize(('temp_f', 'apply'), [(14.99, True), (15.0, False), (15.01, False)])
def test_temperature_threshold_edge(law, temp_f, apply):
    assert law.step(inputs(temp_f=temp_f)).apply is apply


@pytest.mark.parametrize(('mu', 'apply'), [(0.5999, True), (0.6, False), (0.6001, False)])
def test_friction_threshold_edge(law, mu, apply):
    decision = law.step(inputs(mu=mu))
    assert decision.apply is apply
    assert decision.reason is (Reason.APPLY if apply else Reason.FRICTION_OK)


def test_temperature_hysteresis_both_ways(law):
    assert law.step(inputs(t=0.0, temp_f=14.0)).apply
    held = law.step(inputs(t=2.0, temp_f=15.5))
    assert held.apply and held.cold and held.reason is Reason.APPLY
    # 15.5 °F lies in the "15 - 20" band, whose snow column has no sand rate
    assert held.rate is None and 'winter_sand' in held.rate_unavailable
    assert law.step(inputs(t=3.0, temp_f=15.99)).apply
    released = law.step(inputs(t=4.0, temp_f=16.0))
    assert not released.apply and released.reason is Reason.PAVEMENT_NOT_COLD
    assert not law.step(inputs(t=5.0, temp_f=15.5)).apply  # must go below 15 °F again
    assert not law.step(inputs(t=6.0, temp_f=15.0)).apply
    assert law.step(inputs(t=7.0, temp_f=14.9)).apply


def test_friction_hysteresis_both_ways(law):
    assert law.step(inputs(t=0.0, mu=0.5)).apply
    assert law.step(inputs(t=2.0, mu=0.64)).apply
    off = law.step(inputs(t=3.0, mu=0.65))
    assert not off.apply and off.reason is Reason.FRICTION_OK
    assert not law.step(inputs(t=4.0, mu=0.62)).apply
    assert not law.step(inputs(t=5.0, mu=0.6)).apply
    assert law.step(inputs(t=6.0, mu=0.59)).apply


def test_minimum_on_time(law):
    assert law.step(inputs(t=10.0, mu=0.3)).apply
    for t in (10.2, 10.999):
        decision = law.step(inputs(t=t, mu=0.9))
        assert decision.apply and decision.reason is Reason.MIN_ON_TIME
        assert decision.rate.row == 15
    released = law.step(inputs(t=11.0, mu=0.9))
    assert not released.apply and released.reason is Reason.FRICTION_OK
    # a new spot restarts the minimum on-time
    assert law.step(inputs(t=20.0, mu=0.3)).apply
    assert law.step(inputs(t=20.5, temp_f=30.0)).reason is Reason.MIN_ON_TIME
    assert not law.step(inputs(t=21.0, temp_f=30.0)).apply


@pytest.mark.parametrize(
    ('kwargs', 'reason'),
    [
        ({'temp_f': None}, Reason.TEMPERATURE_MISSING),
        ({'age': 5.01}, Reason.TEMPERATURE_STALE),
        ({'age': math.nan}, Reason.TEMPERATURE_STALE),
        ({'mu_valid': False}, Reason.FRICTION_INVALID),
        ({'mu': math.nan}, Reason.FRICTION_INVALID),
    ],
)
def test_faults_stop_application_and_alert(law, kwargs, reason):
    decision = law.step(inputs(**kwargs))
    assert not decision.apply
    assert decision.reason is reason and decision.alert


def test_nan_temperature_is_missing(law):
    decision = law.step(ControlInputs(0.0, 0.3, True, math.nan, 0.0))
    assert decision.reason is Reason.TEMPERATURE_MISSING and not decision.apply


def test_temperature_exactly_at_max_age_is_fresh(law):
    assert law.step(inputs(age=5.0)).apply


def test_fault_overrides_minimum_on_time_and_clears_the_latch(law):
    assert law.step(inputs(t=0.0, temp_f=14.0)).apply
    stale = law.step(inputs(t=0.2, temp_f=14.0, age=6.0))
    assert not stale.apply and stale.reason is Reason.TEMPERATURE_STALE
    # latch cleared: 15.5 °F (inside the hysteresis band) no longer counts as cold
    assert not law.step(inputs(t=0.4, temp_f=15.5)).apply


def test_temperature_fault_reported_before_friction_fault(law):
    assert law.step(inputs(temp_f=None, mu_valid=False)).reason is Reason.TEMPERATURE_MISSING


def test_detector_decision_replaces_mu_threshold(law):
    assert law.step(inputs(t=0.0, mu=0.9, low_friction=True)).apply
    assert law.step(inputs(t=2.0, mu=0.1, low_friction=False)).reason is Reason.FRICTION_OK
    assert law.step(inputs(t=3.0, mu=math.nan, low_friction=True)).apply
    invalid = law.step(inputs(t=5.0, mu=0.1, mu_valid=False, low_friction=True))
    assert invalid.reason is Reason.FRICTION_INVALID


def test_time_must_not_go_backwards(law):
    law.step(inputs(t=5.0))
    with pytest.raises(InvalidInputError):
        law.step(inputs(t=4.9))


def test_custom_thresholds():
    law = SpotTreatmentControlLaw(
        ControlLawConfig(
            temp_on_c=fahrenheit_to_celsius(12.0),
            temp_off_c=fahrenheit_to_celsius(12.0),
            mu_on=0.4,
            mu_off=0.4,
            material='salt_blend_prewet',
        )
    )
    assert not law.step(inputs(t=0.0, mu=0.45, temp_f=5.0)).apply
    decision = law.step(inputs(t=1.0, mu=0.39, temp_f=5.0))
    assert decision.apply and decision.rate.default_lb_per_two_lane_mile == 350.0
    assert not law.step(inputs(t=3.0, mu=0.39, temp_f=12.0)).apply


@pytest.mark.parametrize(
    'kwargs',
    [
        {'temp_on_c': -9.0, 'temp_off_c': -10.0},
        {'mu_on': 0.7, 'mu_off': 0.6},
        {'mu_on': 0.0, 'mu_off': 0.6},
        {'min_on_s': -1.0},
        {'max_temp_age_s': 0.0},
        {'temp_on_c': math.nan},
        {'material': 'salt_brine_prewet'},  # "Not recommended" below 15 °F
        {'condition': 'freezing_rain'},  # no guideline row below 15 °F
    ],
)
def test_bad_configuration_is_rejected(kwargs):
    with pytest.raises(ConfigurationError):
        SpotTreatmentControlLaw(ControlLawConfig(**kwargs))


def test_unknown_material_name_is_rejected():
    with pytest.raises(UnknownNameError):
        ControlLawConfig(material='gravel')
