"""Where the DAQ node's samples come from: simulator, CSV, rosbag or a Sensoray 626.

Every backend implements `SampleSource.read(n)`, which returns the next block of SI
samples with their data times and quality flags, or None at the end of the data. The
hardware and simulated backends go through `AnalogFrontEnd` (ADC codes -> SI), so they
also hand back the volts that the zero-offset routine needs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from daq_driver.analog_front_end import CHANNELS, AnalogFrontEnd, SimulatedAdc
from daq_driver.bag_io import RecordedBatch, read_wheel_samples
from daq_driver.calibration import ChannelCalibration
from daq_driver.csv_source import CsvSource
from daq_driver.errors import DaqError
from daq_driver.scenario import load_scenario, resolve_scenario


@dataclass(frozen=True)
class SampleBlock:
    """Consecutive samples in SI with per-sample friction_msgs FLAG_* bits."""

    time_s: np.ndarray                  # data time of each sample, s
    lateral_force_n: np.ndarray
    lateral_accel_mps2: np.ndarray
    vertical_accel_mps2: np.ndarray
    speed_mps: np.ndarray
    flags: np.ndarray                   # uint8
    dropped_before: int = 0             # samples lost just before this block
    first_sequence: int | None = None   # recorded sequence number (bags), else counted
    volts: np.ndarray | None = None     # (n, 4) ADC volts in CHANNELS order, if any

    def __len__(self) -> int:
        return len(self.time_s)


class SampleSource(ABC):
    """A stream of samples at `sample_rate_hz`."""

    realtime = False
    """True when `read` blocks until the hardware has acquired the samples."""

    sample_rate_hz = 400.0

    @abstractmethod
    def read(self, n: int) -> SampleBlock | None:
        """The next block (up to `n` samples; recorded sources may return one message)."""

    def close(self) -> None:  # noqa: B027 - an optional hook, most sources hold nothing
        """Release files or devices."""


def _block_from_scans(time_s: np.ndarray, front_end: AnalogFrontEnd,
                      codes: np.ndarray) -> SampleBlock:
    scans = front_end.convert(codes)
    si = scans.si
    return SampleBlock(time_s, si[:, 0], si[:, 1], si[:, 2], si[:, 3], scans.flags,
                       volts=scans.volts)


class SimSource(SampleSource):
    """The friction-wheel simulator through a simulated ADC and the node's calibration."""

    def __init__(self, scenario: str, seed: int | None, front_end: AnalogFrontEnd,
                 sensor_offsets_v: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)) -> None:
        try:  # only the simulator needs scipy: the other sources never load it
            from daq_driver.wheel_simulator import WheelSimulator
        except ImportError as error:
            raise DaqError(f'source sim: the simulator cannot be loaded ({error})') from error

        loaded = load_scenario(resolve_scenario(scenario))
        self.sample_rate_hz = loaded.sample_rate_hz
        self._simulator = WheelSimulator(loaded, seed=seed)
        self._adc = SimulatedAdc(front_end.calibrations, front_end.adc, sensor_offsets_v)
        self.front_end = front_end

    def read(self, n: int) -> SampleBlock | None:
        batch = self._simulator.next_batch(n)
        if len(batch) == 0:
            return None
        si = np.column_stack([batch.lateral_force_n, batch.lateral_accel_mps2,
                              batch.vertical_accel_mps2, batch.speed_mps])
        return _block_from_scans(batch.time_s, self.front_end, self._adc.codes(si))


class CsvFileSource(SampleSource):
    """A recorded CSV (time_s, lateral_force_n, lateral_accel_mps2, vertical_accel_mps2,
    speed_mps); NaN, saturated rows and time gaps are flagged, never dropped."""

    def __init__(self, path: str, batch_size: int, sample_rate_hz: float) -> None:
        self.sample_rate_hz = sample_rate_hz
        self._csv = CsvSource(path, batch_size=batch_size, sample_rate_hz=sample_rate_hz)

    def read(self, n: int) -> SampleBlock | None:
        batch = self._csv.read_batch()
        if batch is None:
            return None
        return SampleBlock(batch.time_s, batch.lateral_force_n, batch.lateral_accel_mps2,
                           batch.vertical_accel_mps2, batch.speed_mps,
                           batch.flags.astype(np.uint8), batch.dropped_samples)

    def close(self) -> None:
        self._csv.close()


class BagSource(SampleSource):
    """WheelSamples recorded in a rosbag2 (MCAP or sqlite3); sequence numbers, flags and
    gaps are kept as recorded, times come from the header stamps."""

    def __init__(self, path: str, topic: str = '') -> None:
        if not Path(path).exists():
            raise DaqError(f'bag {path} does not exist')
        self._messages: Iterator[RecordedBatch] = read_wheel_samples(path, topic)
        first = next(self._messages, None)
        if first is None:
            raise DaqError(f'bag {path} holds no WheelSamples message')
        self.sample_rate_hz = first.sample_rate
        self._pending: RecordedBatch | None = first

    def read(self, n: int) -> SampleBlock | None:
        batch = self._pending if self._pending is not None else next(self._messages, None)
        self._pending = None
        if batch is None:
            return None
        count = len(batch.lateral_force_n)
        times = batch.stamp_s + np.arange(count) / batch.sample_rate
        return SampleBlock(times, np.asarray(batch.lateral_force_n, float),
                           np.asarray(batch.lateral_accel_mps2, float),
                           np.asarray(batch.vertical_accel_mps2, float),
                           np.asarray(batch.speed_mps, float),
                           np.asarray(batch.flags, np.uint8), batch.dropped_samples,
                           batch.first_sequence)

    def close(self) -> None:
        self._messages.close()


class ComediSource(SampleSource):
    """A Sensoray 626 (or any comedi board) in hardware-timed acquisition at 400 Hz.

    `channels` are the board's analog input numbers of CHANNELS, in that order.
    """

    realtime = True

    def __init__(self, device_path: str, subdevice: int, channels: tuple[int, ...],
                 range_index: int, sample_rate_hz: float,
                 calibrations: tuple[ChannelCalibration, ...],
                 unflagged: frozenset[str] = frozenset()) -> None:
        from daq_driver.comedi_binding import ComediDevice  # libcomedi is loaded here

        if len(channels) != len(CHANNELS):
            raise DaqError(f'comedi channels must list {len(CHANNELS)} inputs: {CHANNELS}')
        self.sample_rate_hz = sample_rate_hz
        self._device = ComediDevice(device_path)
        try:
            adc = self._device.adc_range(subdevice, channels[0], range_index)
            self.front_end = AnalogFrontEnd(calibrations, adc, unflagged)
            self._acquisition = self._device.start_timed_acquisition(
                subdevice, list(channels), range_index, scan_rate_hz=sample_rate_hz)
        except Exception:
            self._device.close()
            raise
        self._index = 0

    def read(self, n: int) -> SampleBlock | None:
        codes = self._acquisition.read_scans(n)
        times = (self._index + np.arange(n)) / self.sample_rate_hz
        self._index += n
        return _block_from_scans(times, self.front_end, codes)

    def close(self) -> None:
        try:
            self._acquisition.close()
        finally:
            self._device.close()
