"""The mode state file: it round-trips, is replaced whole and a bad one is a clear error."""

from __future__ import annotations

import pytest

from applicator_control.errors import ConfigurationError
from applicator_control.mode_store import load_mode, save_mode
from applicator_control.operator_modes import Mode


def test_a_saved_mode_is_read_back_and_replaced_without_leftovers(tmp_path):
    path = tmp_path / 'state' / 'controller_mode.json'
    assert load_mode(path) is None
    save_mode(path, Mode.ADVISORY, 3)
    assert load_mode(path) is Mode.ADVISORY
    save_mode(path, Mode.OFF)
    assert load_mode(path) is Mode.OFF
    assert [p.name for p in path.parent.iterdir()] == ['controller_mode.json']


@pytest.mark.parametrize('text', ['', '{"mode": "turbo"}', '["off"]', '{"state": "off"}'])
def test_a_damaged_state_file_is_a_clear_error(tmp_path, text):
    path = tmp_path / 'controller_mode.json'
    path.write_text(text)
    with pytest.raises(ConfigurationError, match='is not a saved mode'):
        load_mode(path)
