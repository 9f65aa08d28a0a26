"""Put the package root (and this directory, for the shared test helpers) on sys.path, so the tests
use this source tree from any directory."""

from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
