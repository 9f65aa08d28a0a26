"""Regression bags replayed through the running graph match their golden key metrics.

Each bag of tests/regression/bags/ is played into the friction nodes, the controller and
the relay on the bag's own clock; what they publish is reduced to key metrics (decision
transitions, μ per steady segment, applicator and relay edges, alerts, message counts)
and compared with tests/regression/golden/, and where the relay put material is checked
against the bag's true μ (coverage and waste). After an intended change of behaviour:
`python tests/regression/regenerate.py` (README, "Regression bags").
"""

from __future__ import annotations

import pytest
from regression.replay import (
    BAGS,
    DIAGNOSTICS,
    MAX_LAG_S,
    Recording,
    alert_messages,
    bag_named,
    compare,
    controller_reports,
    key_metrics,
    load_golden,
    replay,
    replay_note,
)

from friction_sensing.node_support import section_defaults


def differences(recording: Recording, name: str) -> list[str]:
    """What differs from the golden file; the replay must have kept the graph in step."""
    assert recording.max_lag_s <= MAX_LAG_S, (
        f'{replay_note(recording)}: more than {MAX_LAG_S} s, the controller saw stale '
        'estimates; the comparison would not be about behaviour')
    return compare(load_golden(name), key_metrics(recording))


MIN_COVERAGE = 0.95
"""Share of the low-friction road that must get material (issue targets, whole graph) ..."""
MAX_WASTE = 0.05
"""... the most of the material that may land on other road ..."""
MAX_HIGH_FRICTION_SHARE = 0.01
"""... and the most of the distance driven that may be treated high-friction road."""


@pytest.fixture(scope='module', params=BAGS, ids=[bag.name for bag in BAGS])
def replayed(request) -> tuple[str, Recording]:
    """Each bag replayed once through the graph, for the tests below."""
    return request.param.name, replay(request.param.path)


def test_the_replay_matches_the_golden_metrics(replayed):
    name, recording = replayed
    found = differences(recording, name)
    why = alert_messages(controller_reports(recording.messages[DIAGNOSTICS]))
    assert not found, (f'{name} differs from tests/regression/golden/{name}.yaml '
                       '(- golden, + now); after an intended change run '
                       '`python tests/regression/regenerate.py --only '
                       f'{name}`:\n' + '\n'.join(found)
                       + '\nthe controller\'s ERROR reports:\n' + '\n'.join(why))


def test_the_material_lands_where_the_true_friction_is_low(replayed):
    """Against the drive's true μ, not the previous run: the low-friction road is treated,
    and little else."""
    name, recording = replayed
    truth = key_metrics(recording)['truth']
    if truth['low_friction_m'] > 0.0:
        assert truth['coverage'] >= MIN_COVERAGE, (name, truth)
    assert truth['waste'] <= MAX_WASTE, (name, truth)
    assert truth['high_friction_treated_share'] <= MAX_HIGH_FRICTION_SHARE, (name, truth)


ALARM_THRESHOLD = {'lrt': 'threshold', 'cusum': 'cusum_threshold',
                   'weighted_cusum': 'weighted_threshold'}
"""The change detector's alarm threshold, per method (config/friction.yaml)."""


def test_a_doubled_detector_threshold_fails_on_the_decision_transitions():
    bag = bag_named('skid_pad_50mph')
    defaults = section_defaults('change_detector_node')
    key = ALARM_THRESHOLD[defaults['method']]
    threshold = 2.0 * float(defaults[key])
    found = differences(replay(bag.path, {'change_detector_node': {key: threshold}}), bag.name)
    report = '\n'.join(found)
    assert any(line.startswith('decisions:') for line in found), report
    assert not any(line.startswith('mu_segments:') for line in found), \
        f'the threshold of the detector must not change the estimated mu:\n{report}'
    print(f'{key} {threshold:g}:\n{report}')
