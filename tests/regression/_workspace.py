"""Make the workspace's helpers importable from a regression tool run as a script.

`python tests/regression/<tool>.py` puts only this folder on sys.path: bench/_paths adds
scripts/ and tests/, and its isolate_dds keeps the tool's DDS traffic on this host, in a
domain of its own (under pytest, tests/conftest.py has already chosen one).
"""

from pathlib import Path
import sys

_BENCH = str(Path(__file__).resolve().parents[2] / 'bench')
if _BENCH not in sys.path:
    sys.path.insert(0, _BENCH)

from _paths import isolate_dds  # noqa: E402  (bench/ is on sys.path only from here on)

isolate_dds()
