"""Start and stop the workspace's installed executables as separate processes.

Shared by the demo (scripts/demo.py) and the workspace tests. Each process gets its
own process group, so it is started the way `ros2 run` would and can be stopped like
Ctrl-C would stop it, whatever signal disposition the calling shell had. A captured
process writes to a temporary file, never to a pipe: a pipe that nobody reads until
the node stops fills up (64 KB) and then stalls the node.
"""

from __future__ import annotations

from collections.abc import Callable
import os
from pathlib import Path
import signal
import subprocess
import tempfile
import time

WORKSPACE = Path(__file__).resolve().parents[1]
INSTALL = WORKSPACE / 'install'


def executable(package: str, name: str) -> Path:
    """Path `ros2 run <package> <name>` resolves to: install/<pkg>/lib/<pkg>/<name>."""
    return INSTALL / package / 'lib' / package / name


class NodeProcess(subprocess.Popen):
    """A started executable whose output, when captured, goes to a temporary file."""

    def __init__(self, argv: list[str], capture: bool) -> None:
        self._log = tempfile.TemporaryFile() if capture else None
        self._final_output: str | None = None
        super().__init__(
            argv, stdout=self._log, stderr=subprocess.STDOUT if capture else None,
            start_new_session=True, env=os.environ.copy(),
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))

    def output(self) -> str:
        """Everything the process has printed so far (empty if not captured)."""
        if self._final_output is not None:
            return self._final_output
        if self._log is None:
            return ''
        fd = self._log.fileno()
        return os.pread(fd, os.fstat(fd).st_size, 0).decode(errors='replace')

    def close_log(self) -> str:
        """Keep the output in memory and delete the temporary file; returns the output."""
        if self._final_output is None:
            self._final_output = self.output()
            if self._log is not None:
                self._log.close()
        return self._final_output


def start(package: str, name: str, *args: str, capture: bool = True) -> NodeProcess:
    """Start an installed executable in a new process group with SIGINT at its default."""
    path = executable(package, name)
    if not path.is_file():
        raise FileNotFoundError(f'{path} is not installed: run scripts/setup.sh')
    return NodeProcess([str(path), *args], capture)


def finish(proc: NodeProcess, timeout: float = 15.0) -> tuple[int, str]:
    """Wait for the process to exit; SIGKILL its group after `timeout` s.

    Returns the exit code and whatever the process printed (empty if not captured).
    """
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        return -signal.SIGKILL, proc.close_log()
    return proc.returncode, proc.close_log()


def interrupt(proc: NodeProcess, timeout: float = 15.0) -> tuple[int, str]:
    """Send SIGINT as Ctrl-C would, then `finish` the process."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    return finish(proc, timeout)


def catches(proc: subprocess.Popen, signum: int) -> bool:
    """Whether the running process has a handler for `signum` (Linux /proc: SigCgt)."""
    try:
        status = Path(f'/proc/{proc.pid}/status').read_text()
    except OSError:  # it has exited
        return False
    caught = next(line for line in status.splitlines() if line.startswith('SigCgt:'))
    return bool(int(caught.split()[1], 16) >> (signum - 1) & 1)


def wait_until(predicate: Callable[[], bool], timeout: float, interval: float = 0.05) -> bool:
    """Poll `predicate` until it is true or `timeout` seconds have passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()
