"""SIGINT and SIGTERM as a stop request: a flag, caught before a node module is imported.

A node's executable (its package's `scripts/<name>`) runs `run_entry_point`: it installs
the flag-setting handlers, and only then imports the node module (and with it rclpy) and
calls its main(); run_node ends the spin on the flag. Any number of signals from then on
only set it; once main() returns they are ignored, so none can cut the interpreter's own
shutdown short. No rclpy here.
"""

from __future__ import annotations

import importlib
import signal
import threading

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
stop_requested = threading.Event()
"""Set by the first SIGINT or SIGTERM once `catch_stop_signals` ran."""


def catch_stop_signals() -> None:
    """Make SIGINT and SIGTERM set `stop_requested` (from the main thread)."""
    for signum in STOP_SIGNALS:
        signal.signal(signum, lambda *_: stop_requested.set())


def run_entry_point(module: str) -> None:
    """Catch the stop signals, then import `module` and call its main(), unless a stop was
    requested before; the signals are ignored from then on."""
    catch_stop_signals()
    try:
        main = importlib.import_module(module).main
        if not stop_requested.is_set():
            main()
    finally:
        for signum in STOP_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)
