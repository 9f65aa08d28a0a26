"""roadwatch_node against the RoadWatch simulator on a real pseudo-terminal, over DDS."""

from __future__ import annotations

import itertools
import math
import random

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_runner import latest_status
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Temperature

from roadwatch_driver.faults import checksum_passing_flips
from roadwatch_driver.frame import FrameDecoder, Reading, encode
from roadwatch_driver.simulator import RoadWatchSimulator
from snowplow_runtime.units import fahrenheit_to_celsius

from node_processes import interrupt, start
from topic_probe import TopicProbe

PAVEMENT = '/roadwatch/pavement_temperature'
AIR = '/roadwatch/air_temperature'


@pytest.fixture
def probe():
    with TopicProbe('roadwatch_probe') as p:
        p.record(PAVEMENT, Temperature, qos_profile_sensor_data)
        p.record(AIR, Temperature, qos_profile_sensor_data)
        p.record('/diagnostics', DiagnosticArray, 10)
        yield p


def driver(port: str, *params: str):
    args = ['--ros-args', '-p', f'port:={port}', '-p', 'diagnostics_period_s:=0.2',
            '-p', 'stale_timeout_s:=1.0']
    for param in params:
        args += ['-p', param]
    return start('roadwatch_driver', 'roadwatch_node', *args)


def status(probe: TopicProbe) -> DiagnosticStatus | None:
    return latest_status(probe.messages('/diagnostics'), 'roadwatch_node')


def values(item: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in item.values}


def latest(probe: TopicProbe, topic: str) -> float | None:
    messages = probe.messages(topic)
    return messages[-1].temperature if messages else None


def reads(probe: TopicProbe, celsius: float) -> bool:
    """The newest pavement reading is `celsius`, within the frame's 0.1 °F resolution."""
    value = latest(probe, PAVEMENT)
    return value is not None and abs(value - celsius) <= 0.5 * 0.1 * 5 / 9 + 1e-9


def since_first_reading(probe: TopicProbe, topic: str) -> list[float]:
    """Temperatures on `topic` from the first reading on (NaN before it: none accepted yet)."""
    values = [m.temperature for m in probe.messages(topic)]
    return list(itertools.dropwhile(math.isnan, values))


def test_publishes_the_temperatures_sent_in_celsius(probe, tmp_path):
    link = str(tmp_path / 'roadwatch')
    with RoadWatchSimulator(air_temperature_c=fahrenheit_to_celsius(20.0),
                            pavement_temperature_c=fahrenheit_to_celsius(10.0),
                            rate_hz=10.0, link_path=link):
        proc = driver(link)
        try:
            assert probe.wait_for(lambda: len(since_first_reading(probe, PAVEMENT)) >= 5, 30)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    # 10.0 °F and 20.0 °F are exact in the 0.1 °F frame encoding
    assert set(since_first_reading(probe, PAVEMENT)) == {fahrenheit_to_celsius(10.0)}
    assert set(since_first_reading(probe, AIR)) == {fahrenheit_to_celsius(20.0)}
    assert probe.messages(PAVEMENT)[0].header.frame_id == 'roadwatch'


def test_corrupt_frames_are_counted_and_never_published(probe, tmp_path):
    link = str(tmp_path / 'roadwatch')
    sent = fahrenheit_to_celsius(-4.0)
    with RoadWatchSimulator(pavement_temperature_c=sent, air_temperature_c=sent, rate_hz=50.0,
                            corrupt_ratio=0.1, link_path=link, seed=4):
        proc = driver(link)
        try:
            assert probe.wait_for(
                lambda: (s := status(probe)) is not None
                and int(values(s)['frames_rejected']) >= 10, 30)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    assert set(since_first_reading(probe, PAVEMENT)) == {sent}
    assert status(probe).level == DiagnosticStatus.WARN


def test_silence_makes_the_reading_invalid_and_port_loss_recovers(probe, tmp_path):
    link = str(tmp_path / 'roadwatch')
    with RoadWatchSimulator(pavement_temperature_c=-12.0, rate_hz=10.0,
                            link_path=link) as sim:
        proc = driver(link)
        try:
            assert probe.wait_for(lambda: reads(probe, -12.0), 30)
            sim.set_silent(True)
            assert probe.wait_for(lambda: math.isnan(latest(probe, PAVEMENT)), 5)
            # /diagnostics reports every diagnostics_period_s (1 s), not with each reading
            assert probe.wait_for(lambda: status(probe).level == DiagnosticStatus.ERROR, 2.5)
            sim.set_silent(False)
            assert probe.wait_for(lambda: reads(probe, -12.0), 5)
            sim.vanish()  # the USB adapter unplugged
            assert probe.wait_for(lambda: values(status(probe)).get('disconnects') == '1', 5)
            sim.set_temperatures(pavement_temperature_c=-15.0)
            sim.reappear()
            assert probe.wait_for(lambda: reads(probe, -15.0), 10)
            assert probe.wait_for(lambda: values(status(probe))['reconnects'] == '1', 2)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out


def test_a_missing_port_is_reported_and_retried_without_a_traceback(probe, tmp_path):
    link = str(tmp_path / 'not_plugged_in')
    proc = driver(link)
    try:
        assert probe.wait_for(lambda: (s := status(probe)) is not None
                              and s.level == DiagnosticStatus.ERROR, 30)
        assert 'does not exist' in status(probe).message
        with RoadWatchSimulator(pavement_temperature_c=-3.0, rate_hz=10.0, link_path=link):
            assert probe.wait_for(lambda: reads(probe, -3.0), 15)
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    assert 'does not exist' in out and 'Traceback' not in out


LINE_F = 15.0         # pavement_on_below_f
TOLERANCE_F = 0.5     # tolerance_f (the node's defaults)


def decoded(frame: bytes) -> Reading | None:
    readings = FrameDecoder().feed(frame, 0.0)
    return readings[0] if readings else None


def distinguishable_flips(frame: bytes) -> list[bytes]:
    """The double-bit corruptions of `frame` that pass the checksum and the decoder and move
    a temperature by more than the tolerance or the pavement across the line (the others
    are a change of at most 0.4 degF, within the sensor's noise)."""
    sent = decoded(frame)
    result = []
    for corrupted in checksum_passing_flips(frame):
        bad = decoded(corrupted)
        if bad is None:
            continue
        moved = max(abs(bad.air_temperature_c - sent.air_temperature_c),
                    abs(bad.pavement_temperature_c - sent.pavement_temperature_c)) * 9 / 5
        line_c = fahrenheit_to_celsius(LINE_F)
        crossed = (bad.pavement_temperature_c < line_c) != (sent.pavement_temperature_c < line_c)
        if moved > TOLERANCE_F + 0.05 or crossed:
            result.append(corrupted)
    return result


def test_frames_that_pass_the_checksum_but_were_never_sent_are_not_published(probe, tmp_path):
    """Every fourth frame carries the same bit flipped in two characters; none of their
    values is published, the sensor's are: at 89.6/77.7 degF (as seen in the field), after
    a step to 15.2 degF, and across the 15 degF line to 14.6 degF."""
    rng = random.Random(5)
    cycle = itertools.cycle([False, False, False, True])

    def every_fourth(frame: bytes, _rng: random.Random) -> bytes:
        return rng.choice(distinguishable_flips(frame)) if next(cycle) else frame

    link = str(tmp_path / 'roadwatch')
    steps_f = [(77.7, 89.6), (20.0, 15.2), (20.0, 14.6)]
    sent = {decoded(encode(fahrenheit_to_celsius(air), fahrenheit_to_celsius(pavement)))
            for air, pavement in steps_f}
    with RoadWatchSimulator(air_temperature_c=fahrenheit_to_celsius(77.7),
                            pavement_temperature_c=fahrenheit_to_celsius(89.6),
                            rate_hz=20.0, corrupt_ratio=1.0, corrupt=every_fourth,
                            link_path=link) as sim:
        proc = driver(link)
        try:
            for air_f, pavement_f in steps_f:
                sim.set_temperatures(fahrenheit_to_celsius(air_f),
                                     fahrenheit_to_celsius(pavement_f))
                target = decoded(encode(*sim.temperatures_c)).pavement_temperature_c
                assert probe.wait_for(lambda t=target: sum(
                    m.temperature == t for m in probe.messages(PAVEMENT)) >= 10, 20), pavement_f
            counts = probe.wait_for(
                lambda: (s := status(probe)) is not None
                and int(values(s).get('readings_implausible_rate', 0)) >= 10
                and int(values(s).get('readings_unconfirmed_crossing', 0)) >= 1, 20)
            assert counts, status(probe)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    published = since_first_reading(probe, PAVEMENT)
    assert set(published) <= {r.pavement_temperature_c for r in sent}
    assert set(since_first_reading(probe, AIR)) <= {r.air_temperature_c for r in sent}
    assert len(published) >= 30
    assert int(values(status(probe))['frames_ok']) > len(published)
