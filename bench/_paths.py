"""Make the workspace's shared helpers (scripts/, tests/) importable from bench scripts."""

import os
from pathlib import Path
import random
import sys

WORKSPACE = Path(__file__).resolve().parents[1]
for folder in ('scripts', 'tests'):
    if str(WORKSPACE / folder) not in sys.path:
        sys.path.insert(0, str(WORKSPACE / folder))

RESULTS = WORKSPACE / 'results'


def isolate_dds() -> None:
    """Keep this run's DDS traffic on this host, in a domain of its own."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(101, 200)))
