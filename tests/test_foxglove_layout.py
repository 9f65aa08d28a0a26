"""The Foxglove layout in docs/ plots topics the graph publishes, by fields that exist."""

from __future__ import annotations

import json
import re

from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    ControllerStatus,
    FrictionDecision,
    FrictionEstimate,
)

from node_processes import WORKSPACE

LAYOUT = WORKSPACE / 'docs' / 'foxglove' / 'snowplow_layout.json'
TOPICS = {
    '/friction/estimate': FrictionEstimate, '/friction/decision': FrictionDecision,
    '/applicator/command': ApplicationCommand, '/applicator/state': ApplicatorState,
    '/applicator/controller_status': ControllerStatus,
}


def panel_ids(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return panel_ids(node['first']) + panel_ids(node['second'])


def test_every_panel_is_laid_out_and_every_path_names_a_field_of_its_topic():
    layout = json.loads(LAYOUT.read_text())
    assert sorted(panel_ids(layout['layout'])) == sorted(layout['configById'])
    paths = [path['value'] for panel in layout['configById'].values()
             for path in panel.get('paths', [])]
    assert len(paths) >= 9
    for path in paths:
        match = re.fullmatch(r'(/[\w/]+)\.(\w+)(\[\d+\])?', path)
        assert match, path
        topic, field, index = match.groups()
        fields = TOPICS[topic].get_fields_and_field_types()
        assert field in fields, path
        assert (index is not None) == fields[field].startswith('sequence<'), path
    raw = [panel['topicPath'] for panel in layout['configById'].values()
           if 'topicPath' in panel]
    assert raw and all(topic in TOPICS for topic in raw)
