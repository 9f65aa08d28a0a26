"""Tests of the pyserial link over real pseudo-terminals driven by the simulator (§3.1)."""

from collections.abc import Callable
from pathlib import Path
import time

import pytest

from roadwatch_driver.errors import ConfigError, PortNotFoundError
from roadwatch_driver.frame import FrameDecoder, Reading, encode
from roadwatch_driver.serial_link import SerialLink, SerialLinkConfig
from roadwatch_driver.simulator import RoadWatchSimulator
from roadwatch_driver.staleness import FreshnessTracker

RATE_HZ = 50.0


def expected_reading(air_c: float, pavement_c: float) -> tuple[float, float]:
    """What a correct decoder must report for these temperatures (0.1 degF quantisation)."""
    (reading,) = FrameDecoder().feed(encode(air_c, pavement_c), 0.0)
    return reading.air_temperature_c, reading.pavement_temperature_c


def read_until(link: SerialLink, decoder: FrameDecoder, done: Callable[[list[Reading]], bool],
               timeout_s: float = 3.0) -> list[Reading]:
    readings: list[Reading] = []
    deadline = time.monotonic() + timeout_s
    while not done(readings) and time.monotonic() < deadline:
        readings += decoder.feed(link.read_available(), time.monotonic())
    return readings


def fast_config(port: str) -> SerialLinkConfig:
    return SerialLinkConfig(port=port, read_timeout_s=0.02, reconnect_initial_s=0.05,
                            reconnect_max_s=0.2)


def test_missing_port_gives_a_clear_error(tmp_path: Path) -> None:
    port = str(tmp_path / 'ttyUSB_roadwatch')
    link = SerialLink(fast_config(port))
    with pytest.raises(PortNotFoundError, match=f"'{port}' does not exist"):
        link.open()
    assert link.read_available() == b''
    assert not link.connected
    assert 'does not exist' in (link.last_error or '')
    assert link.counters.open_failures >= 1


def test_reopen_attempts_back_off_exponentially(tmp_path: Path) -> None:
    now = [100.0]
    config = SerialLinkConfig(port=str(tmp_path / 'absent'), reconnect_initial_s=0.125,
                              reconnect_max_s=0.5)
    link = SerialLink(config, clock=lambda: now[0])
    attempts = []
    for step in range(128):                  # 2 s of polling every 1/64 s (exact in binary)
        now[0] = 100.0 + step / 64
        before = link.counters.open_failures
        link.read_available()
        if link.counters.open_failures > before:
            attempts.append(now[0] - 100.0)
    # gaps 0.125, 0.25, 0.5, then capped at 0.5
    assert attempts == [0.0, 0.125, 0.375, 0.875, 1.375, 1.875]
    assert link.next_attempt_s == 100.0 + 2.375


@pytest.mark.parametrize('changes', [
    {'port': ''}, {'baudrate': 0}, {'baudrate': 9600.0}, {'read_timeout_s': -1.0},
    {'reconnect_initial_s': 1.0, 'reconnect_max_s': 0.5}, {'max_read_bytes': 0},
])
def test_invalid_config(changes: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        SerialLinkConfig(**({'port': '/dev/ttyS0'} | changes))


def test_real_pty_reads_the_sent_temperatures() -> None:
    with RoadWatchSimulator(rate_hz=RATE_HZ, air_temperature_c=-20.0,
                            pavement_temperature_c=-30.0) as simulator:
        assert simulator.device_path.startswith('/dev/')
        decoder = FrameDecoder()
        with SerialLink(fast_config(simulator.device_path)) as link:
            readings = read_until(link, decoder, lambda r: len(r) >= 5)
            assert link.connected
            assert len(readings) >= 5
            assert all((r.air_temperature_c, r.pavement_temperature_c) == (-20.0, -30.0)
                       for r in readings)              # -4.0 and -22.0 degF exactly
            simulator.set_temperatures(air_temperature_c=1.5)
            new = expected_reading(1.5, -30.0)
            readings = read_until(link, decoder, lambda r: any(
                (x.air_temperature_c, x.pavement_temperature_c) == new for x in r))
            assert (readings[-1].air_temperature_c, readings[-1].pavement_temperature_c) == new
            assert readings[-1].air_temperature_c == pytest.approx(1.5, abs=0.03)
        assert decoder.counters.frames_rejected == 0
        assert link.counters.bytes_read >= 14 * decoder.counters.frames_ok


def test_vanish_and_reappear_reconnects(tmp_path: Path) -> None:
    port = str(tmp_path / 'roadwatch')
    with RoadWatchSimulator(rate_hz=RATE_HZ, link_path=port, air_temperature_c=-5.0,
                            pavement_temperature_c=-8.0) as simulator:
        decoder = FrameDecoder()
        link = SerialLink(fast_config(port))
        first = read_until(link, decoder, lambda r: len(r) >= 3)
        assert {(r.air_temperature_c, r.pavement_temperature_c) for r in first} == {
            expected_reading(-5.0, -8.0)}
        assert Path(port).resolve() == Path(simulator.slave_path)
        simulator.vanish()
        deadline = time.monotonic() + 2.0
        while link.connected and time.monotonic() < deadline:
            decoder.feed(link.read_available(), time.monotonic())
        assert not link.connected
        assert link.counters.disconnects == 1
        assert 'failed' in (link.last_error or '') or 'disappeared' in (link.last_error or '')
        simulator.set_temperatures(2.0, 3.0)
        end = time.monotonic() + 0.3
        while time.monotonic() < end:          # the symlink is gone: opening fails cleanly
            assert link.read_available() == b''
            time.sleep(0.01)
        assert link.counters.open_failures >= 1
        assert 'does not exist' in (link.last_error or '')
        simulator.reappear()
        assert simulator.counters.ptys_opened == 2
        assert Path(port).resolve() == Path(simulator.slave_path)
        target = expected_reading(2.0, 3.0)
        later = read_until(link, decoder, lambda r: len(r) >= 3)
        assert link.connected
        assert link.counters.reconnects == 1 and link.counters.connects == 2
        assert len(later) >= 3
        assert all((r.air_temperature_c, r.pavement_temperature_c) == target for r in later)
        link.close()


def test_silence_makes_the_reading_stale_then_fresh_again() -> None:
    with RoadWatchSimulator(rate_hz=RATE_HZ) as simulator:
        decoder = FrameDecoder()
        tracker = FreshnessTracker(timeout_s=0.5)   # 25 frame periods
        with SerialLink(fast_config(simulator.device_path)) as link:
            def poll(duration_s: float) -> int:
                count = 0
                end = time.monotonic() + duration_s
                while time.monotonic() < end:
                    for reading in decoder.feed(link.read_available(), time.monotonic()):
                        tracker.update(reading.receive_time_s)
                        count += 1
                return count

            assert poll(0.2) >= 3 and tracker.is_fresh(time.monotonic())
            simulator.set_silent(True)
            poll(0.05)                                   # drain frames already in flight
            assert poll(0.6) == 0
            assert not tracker.is_fresh(time.monotonic())
            assert tracker.silence_s(time.monotonic()) > 0.55
            assert link.connected                        # silence is not a disconnect
            simulator.set_silent(False)
            assert poll(0.2) >= 3 and tracker.is_fresh(time.monotonic())
