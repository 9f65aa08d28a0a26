"""Regression bags, their golden key metrics, and the tools that replay and regenerate them.

The tools also run as scripts (`python tests/regression/regenerate.py`), where they import
each other by module name; this folder goes on sys.path so that works from the tests too.
"""

from pathlib import Path
import sys

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.append(_HERE)
