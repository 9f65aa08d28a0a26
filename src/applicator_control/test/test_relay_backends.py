"""Relay backends (§3.1): active-low mapping, OFF on open/close, unavailable hardware."""

from dataclasses import dataclass
import enum
import sys
import types

import pytest

from applicator_control.errors import (
    ConfigurationError,
    RelayError,
    RelayUnavailable,
    UnknownNameError,
)
from applicator_control.relay_backends import (
    ComediRelay,
    GpiodRelay,
    SimRelay,
    make_relay,
)
from applicator_control.watchdog_hardware import PinSample, parse_pin_log


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_sim_relay_is_active_low_by_default():
    clock = Clock()
    relay = SimRelay(clock=clock)
    relay.open()
    assert relay.read() is True  # OFF = pin high
    clock.now = 1.0
    relay.set(True)
    assert relay.read() is False  # ON = pin pulled low
    clock.now = 2.0
    relay.close()
    assert not relay.is_open
    assert list(relay.timeline) == [(0.0, True), (1.0, False), (2.0, True)]


def test_sim_relay_appends_every_pin_write_to_its_pin_log(tmp_path):
    clock = Clock()
    log = tmp_path / 'pins.csv'
    log.write_text('1.000000,1,0\n')  # an earlier run's lines are kept
    relay = SimRelay(clock=clock, pin_log=str(log))
    relay.open()
    clock.now = 0.1
    relay.toggle_heartbeat()
    clock.now = 0.2
    relay.set(True)
    relay.toggle_heartbeat()
    clock.now = 0.3
    relay.close()
    assert parse_pin_log(log.read_text()) == [
        PinSample(1.0, True, False),
        PinSample(0.0, True, False),   # open: OFF (high), heartbeat low
        PinSample(0.1, True, True),
        PinSample(0.2, False, True),   # ON
        PinSample(0.2, False, False),
        PinSample(0.3, True, False),   # OFF before close
    ]


def test_sim_relay_pin_log_that_cannot_be_opened_is_unavailable(tmp_path):
    relay = SimRelay(pin_log=str(tmp_path / 'missing' / 'pins.csv'))
    with pytest.raises(RelayUnavailable, match='sim pin log'):
        relay.open()


def test_sim_relay_injected_failures():
    relay = SimRelay(clock=Clock())
    relay.open()
    relay.fail_writes = True
    with pytest.raises(RelayError, match='injected sim write failure'):
        relay.set(True)
    with pytest.raises(RelayError, match='injected sim write failure'):
        relay.toggle_heartbeat()
    assert relay.read() is True  # the pin kept its level
    relay.fail_reads = True
    with pytest.raises(RelayError, match='injected sim read failure'):
        relay.read()


def test_a_relay_without_heartbeat_refuses_to_toggle_it():
    relay = SimRelay(clock=Clock(), heartbeat=False)
    relay.open()
    assert not relay.has_heartbeat
    with pytest.raises(RelayError, match='no heartbeat output'):
        relay.toggle_heartbeat()


def test_sim_relay_active_high():
    relay = SimRelay(active_low=False, clock=Clock())
    relay.open()
    relay.set(True)
    relay.close()
    assert [level for _, level in relay.timeline] == [False, True, False]


def test_closed_relay_refuses_commands_and_open_close_are_idempotent():
    relay = SimRelay(clock=Clock())
    with pytest.raises(RelayError):
        relay.set(True)
    with pytest.raises(RelayError):
        relay.read()
    with pytest.raises(RelayError):
        relay.toggle_heartbeat()
    relay.open()
    relay.open()
    relay.close()
    relay.close()
    assert len(relay.timeline) == 2


def test_make_relay():
    relay = make_relay('sim', active_low=False)
    assert isinstance(relay, SimRelay) and relay.active_low is False
    assert isinstance(make_relay('gpiod', chip_path='/dev/gpiochip3'), GpiodRelay)
    assert isinstance(make_relay('comedi', subdevice=1), ComediRelay)
    with pytest.raises(UnknownNameError, match='sim, gpiod, comedi'):
        make_relay('parallel_port')
    with pytest.raises(UnknownNameError, match='chip'):
        make_relay('sim', chip='/dev/gpiochip0')


# --- gpiod -------------------------------------------------------------------------------


def test_gpiod_unavailable_on_this_machine():
    relay = GpiodRelay(chip_path='/dev/no-such-gpiochip')
    with pytest.raises(RelayUnavailable, match='gpio'):
        relay.open()
    assert not relay.is_open


def test_gpiod_import_error_is_converted(monkeypatch):
    monkeypatch.setitem(sys.modules, 'gpiod', None)
    with pytest.raises(RelayUnavailable, match='not installed'):
        GpiodRelay().open()


class FakeGpiod:
    """The parts of the libgpiod v2 Python API the backend uses, recording calls."""

    def __init__(self, missing_chip=False):
        self.calls = []
        self.missing_chip = missing_chip
        line = types.ModuleType('gpiod.line')
        line.Direction = enum.Enum('Direction', 'AS_IS INPUT OUTPUT')
        line.Value = enum.Enum('Value', 'INACTIVE ACTIVE')
        module = types.ModuleType('gpiod')
        module.line = line

        @dataclass
        class LineSettings:
            direction: object = None
            output_value: object = line.Value.INACTIVE

        module.LineSettings = LineSettings
        module.request_lines = self.request_lines
        self.line, self.module = line, module

    def request_lines(self, path, consumer=None, config=None):
        if self.missing_chip:
            raise FileNotFoundError(2, 'No such file or directory', path)
        self.calls.append(('request', path, consumer, config))
        self.values = {offset: settings.output_value for offset, settings in config.items()}
        fake = self

        class Request:
            def set_value(self, offset, value):
                fake.calls.append(('set', offset, value))
                fake.values[offset] = value

            def get_value(self, offset):
                return fake.values[offset]

            def release(self):
                fake.calls.append(('release',))

        return Request()


def install(monkeypatch, fake):
    monkeypatch.setitem(sys.modules, 'gpiod', fake.module)
    monkeypatch.setitem(sys.modules, 'gpiod.line', fake.line)


def test_gpiod_requests_output_initialised_off_and_maps_levels(monkeypatch):
    fake = FakeGpiod()
    install(monkeypatch, fake)
    relay = GpiodRelay('/dev/gpiochip1', line_offset=17, consumer='plow')
    relay.open()
    assert relay.read() is True
    relay.set(True)
    assert relay.read() is False
    relay.set(False)
    relay.close()
    active, inactive = fake.line.Value.ACTIVE, fake.line.Value.INACTIVE
    (_, path, consumer, config) = fake.calls[0]
    assert (path, consumer, list(config)) == ('/dev/gpiochip1', 'plow', [17])
    assert config[17].direction is fake.line.Direction.OUTPUT
    assert config[17].output_value is active  # OFF = high with the active-low wiring
    assert not relay.has_heartbeat
    assert fake.calls[1:] == [
        ('set', 17, inactive),
        ('set', 17, active),
        ('set', 17, active),
        ('release',),
    ]


def test_gpiod_drives_the_heartbeat_on_a_second_line(monkeypatch):
    fake = FakeGpiod()
    install(monkeypatch, fake)
    relay = GpiodRelay('/dev/gpiochip0', line_offset=4, heartbeat_line_offset=5)
    relay.open()
    relay.toggle_heartbeat()
    relay.toggle_heartbeat()
    relay.close()
    active, inactive = fake.line.Value.ACTIVE, fake.line.Value.INACTIVE
    config = fake.calls[0][3]
    assert list(config) == [4, 5] and config[5].output_value is inactive
    assert config[5].direction is fake.line.Direction.OUTPUT
    assert fake.calls[1:] == [('set', 5, active), ('set', 5, inactive), ('set', 4, active),
                              ('release',)]


def test_gpiod_heartbeat_on_the_relay_line_is_refused():
    with pytest.raises(ConfigurationError, match='its own GPIO line'):
        GpiodRelay(line_offset=3, heartbeat_line_offset=3)


def test_gpiod_missing_chip_is_unavailable(monkeypatch):
    install(monkeypatch, FakeGpiod(missing_chip=True))
    with pytest.raises(RelayUnavailable, match='/dev/gpiochip9'):
        GpiodRelay('/dev/gpiochip9').open()


# --- comedi ------------------------------------------------------------------------------


class ComediUnavailable(Exception):  # noqa: N818 - mirrors daq_driver.comedi_binding
    pass


def fake_comedi(monkeypatch, fail_open=False, fail_config=False, fail_read=False):
    calls = []
    levels = {}

    class ComediDevice:
        def __init__(self, path):
            if fail_open:
                raise ComediUnavailable('libcomedi.so.0 not found')
            calls.append(('open', path))

        def dio_config(self, subdevice, channel, output):
            if fail_config:
                raise OSError('not a DIO subdevice')
            calls.append(('config', subdevice, channel, output))

        def dio_write(self, subdevice, channel, bit):
            calls.append(('write', subdevice, channel, bit))
            levels[channel] = bit

        def dio_read(self, subdevice, channel):
            if fail_read:
                raise OSError('comedi_dio_read: Input/output error')
            return levels[channel]

        def close(self):
            calls.append(('close',))

    binding = types.ModuleType('daq_driver.comedi_binding')
    binding.ComediDevice = ComediDevice
    binding.ComediUnavailable = ComediUnavailable
    package = types.ModuleType('daq_driver')
    package.comedi_binding = binding
    monkeypatch.setitem(sys.modules, 'daq_driver', package)
    monkeypatch.setitem(sys.modules, 'daq_driver.comedi_binding', binding)
    return calls


def test_comedi_missing_binding_is_unavailable(monkeypatch):
    monkeypatch.setitem(sys.modules, 'daq_driver.comedi_binding', None)
    with pytest.raises(RelayUnavailable, match='daq_driver'):
        ComediRelay().open()


def test_comedi_unavailable_is_converted(monkeypatch):
    fake_comedi(monkeypatch, fail_open=True)
    relay = ComediRelay('/dev/comedi0')
    with pytest.raises(RelayUnavailable, match='libcomedi'):
        relay.open()
    assert not relay.is_open


def test_comedi_configures_output_and_writes_active_low_bits(monkeypatch):
    calls = fake_comedi(monkeypatch)
    relay = ComediRelay('/dev/comedi1', subdevice=2, channel=5)
    relay.open()
    relay.set(True)
    assert relay.read() is False
    relay.close()
    assert calls == [
        ('open', '/dev/comedi1'),
        ('config', 2, 5, True),
        ('write', 2, 5, 1),  # OFF on open
        ('write', 2, 5, 0),  # ON: pin low
        ('write', 2, 5, 1),  # OFF before close
        ('close',),
    ]


def test_comedi_config_failure_closes_the_device(monkeypatch):
    calls = fake_comedi(monkeypatch, fail_config=True)
    with pytest.raises(RelayUnavailable, match='DIO 2/0'):
        ComediRelay().open()
    assert calls == [('open', '/dev/comedi0'), ('close',)]


def test_comedi_drives_the_heartbeat_on_a_second_channel(monkeypatch):
    calls = fake_comedi(monkeypatch)
    relay = ComediRelay('/dev/comedi0', subdevice=2, channel=0, heartbeat_channel=1)
    relay.open()
    relay.toggle_heartbeat()
    relay.close()
    assert calls == [
        ('open', '/dev/comedi0'),
        ('config', 2, 0, True),
        ('write', 2, 0, 1),  # relay OFF on open
        ('config', 2, 1, True),
        ('write', 2, 1, 0),  # heartbeat low
        ('write', 2, 1, 1),  # one edge
        ('write', 2, 0, 1),  # OFF before close
        ('close',),
    ]


def test_comedi_read_failure_is_a_relay_error(monkeypatch):
    fake_comedi(monkeypatch, fail_read=True)
    relay = ComediRelay()
    relay.open()
    with pytest.raises(RelayError, match='reading comedi DIO 2/0'):
        relay.read()


def test_comedi_heartbeat_on_the_relay_channel_is_refused():
    with pytest.raises(ConfigurationError, match='its own DIO channel'):
        ComediRelay(channel=2, heartbeat_channel=2)
