"""Put the package root on sys.path so the tests use this source tree from any directory."""

from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
