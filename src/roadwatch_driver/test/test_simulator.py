"""Tests of the RoadWatch pty simulator and its CLI (report §3.1)."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

from roadwatch_driver.errors import ConfigError, EncodeError, SimulatorError
from roadwatch_driver.frame import FrameDecoder, Reading
from roadwatch_driver.serial_link import SerialLink, SerialLinkConfig
from roadwatch_driver.simulator import RoadWatchSimulator, main

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def collect(port: str, frames: int,
            timeout_s: float = 5.0) -> tuple[FrameDecoder, list[Reading]]:
    """Read ``port`` until ``frames`` readings were decoded (or the timeout)."""
    decoder = FrameDecoder()
    config = SerialLinkConfig(port=port, read_timeout_s=0.02, reconnect_initial_s=0.05,
                              reconnect_max_s=0.1)
    deadline = time.monotonic() + timeout_s
    with SerialLink(config) as link:
        readings = []
        while len(readings) < frames and time.monotonic() < deadline:
            readings += decoder.feed(link.read_available(), time.monotonic())
    return decoder, readings


@pytest.mark.parametrize('stop_signal', [signal.SIGTERM, signal.SIGINT])
def test_cli_prints_the_device_and_exits_zero_on_signal(tmp_path: Path,
                                                        stop_signal: int) -> None:
    link = tmp_path / 'roadwatch'
    process = subprocess.Popen(
        [sys.executable, '-m', 'roadwatch_driver.simulator', '--link', str(link),
         '--air-f', '10.4', '--pavement-c', '-3.5', '--rate', '40'],
        cwd=PACKAGE_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=os.environ | {'PYTHONPATH': os.pathsep.join(
            [str(PACKAGE_ROOT), os.environ.get('PYTHONPATH', '')])})
    try:
        assert process.stdout.readline().strip() == str(link)
        assert link.is_symlink()
        _, readings = collect(str(link), frames=4)
        process.send_signal(stop_signal)
        assert process.wait(timeout=5.0) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    process.stdout.close()
    assert process.stderr.read() == ''
    process.stderr.close()
    assert len(readings) >= 4
    for reading in readings:   # 10.4 degF = -12 degC exactly; -3.5 degC = 25.7 degF exactly
        assert reading.air_temperature_c == pytest.approx(-12.0, abs=1e-9)
        assert reading.pavement_temperature_c == pytest.approx(-3.5, abs=1e-9)
    assert not link.exists()


def test_cli_duration_and_bad_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    started = time.monotonic()
    assert main(['--duration', '0.2', '--air-c', '1.0']) == 0
    assert 0.2 <= time.monotonic() - started < 2.0
    assert capsys.readouterr().out.strip().startswith('/dev/')
    with pytest.raises(SystemExit) as error:
        main(['--rate', '0'])
    assert error.value.code == 2
    assert 'rate_hz' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(['--air-f', '1', '--air-c', '1'])


def test_corrupted_frames_are_rejected_and_clean_ones_exact() -> None:
    with RoadWatchSimulator(rate_hz=200.0, air_temperature_c=-20.0,
                            pavement_temperature_c=-30.0, corrupt_ratio=0.5,
                            seed=11) as simulator:
        decoder, readings = collect(simulator.device_path, frames=40)
    counters = simulator.counters
    assert len(readings) >= 40
    assert all((r.air_temperature_c, r.pavement_temperature_c) == (-20.0, -30.0)
               for r in readings)
    assert decoder.counters.frames_rejected >= 10
    assert 0.3 < counters.frames_corrupted / counters.frames_sent < 0.7
    assert counters.frames_dropped == 0


def test_rate_is_respected() -> None:
    with RoadWatchSimulator(rate_hz=20.0) as simulator:
        time.sleep(0.5)
        sent = simulator.counters.frames_sent
    assert 7 <= sent <= 12       # 0.5 s at 20 Hz is 10 frames plus the immediate first one


def test_misuse_is_rejected() -> None:
    with pytest.raises(ConfigError, match='rate_hz'):
        RoadWatchSimulator(rate_hz=-1.0)
    with pytest.raises(ConfigError, match='corrupt_ratio'):
        RoadWatchSimulator(corrupt_ratio=1.5)
    simulator = RoadWatchSimulator()
    with pytest.raises(EncodeError):
        simulator.set_temperatures(air_temperature_c=5000.0)
    assert simulator.temperatures_c[0] == pytest.approx((20.0 - 32.0) * 5.0 / 9.0)
    with pytest.raises(SimulatorError):
        simulator.vanish()
    with pytest.raises(SimulatorError):
        simulator.reappear()
    with simulator:
        with pytest.raises(SimulatorError):
            simulator.start()
        with pytest.raises(SimulatorError):
            simulator.reappear()
        simulator.vanish()
        assert simulator.device_path is None
    assert simulator.slave_path is None
