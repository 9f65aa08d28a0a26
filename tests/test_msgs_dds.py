"""Every friction_msgs message crosses DDS between two processes with exact field values."""

import json
from pathlib import Path
import subprocess
import sys

from msg_samples import MESSAGE_TYPES, as_plain, sample
from node_processes import NodeProcess, interrupt

PEER = Path(__file__).with_name('msg_peer.py')


def test_each_message_round_trips_between_processes(tmp_path):
    out = tmp_path / 'received.json'
    publisher = NodeProcess([sys.executable, str(PEER), 'publish'], capture=True)
    try:
        receiver = subprocess.run([sys.executable, str(PEER), 'receive', str(out)],
                                  capture_output=True, text=True, timeout=60)
    finally:
        code, log = interrupt(publisher)
    assert code == 0, log
    received = json.loads(out.read_text(encoding='utf-8'))
    assert sorted(received) == sorted(MESSAGE_TYPES), receiver.stdout + receiver.stderr
    for name in MESSAGE_TYPES:
        assert received[name] == as_plain(sample(name)), name


def test_samples_use_every_field_with_distinct_values():
    """The round trip only proves something if no field is left at its default."""
    from msg_samples import message_class
    for name in MESSAGE_TYPES:
        default = as_plain(message_class(name)())
        populated = as_plain(sample(name))
        for field, value in populated.items():
            assert value != default[field], f'{name}.{field} left at its default'
