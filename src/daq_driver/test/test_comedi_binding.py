"""libcomedi binding: unavailability errors, comedi.h layouts, command building and the
scan reader. No DAQ board is needed."""

from __future__ import annotations

import ctypes
import os
from pathlib import Path
import threading

import numpy as np
import pytest

from daq_driver.calibration import AdcRange
from daq_driver.comedi_binding import (
    AREF_DIFF,
    AREF_GROUND,
    CMDF_WAKE_EOS,
    DEFAULT_DEVICE,
    TRIG_COUNT,
    TRIG_NONE,
    TRIG_NOW,
    TRIG_TIMER,
    UNIT_VOLT,
    ComediCmd,
    ComediDevice,
    ComediLibrary,
    ComediRange,
    SubdeviceType,
    TimedAcquisition,
    build_timed_command,
    cr_pack,
)
from daq_driver.errors import ComediError, ComediUnavailable


def library_or_none() -> ComediLibrary | None:
    try:
        return ComediLibrary()
    except ComediUnavailable:
        return None


def test_missing_device_node_is_unavailable(tmp_path: Path) -> None:
    node = tmp_path / "comedi0"
    with pytest.raises(ComediUnavailable, match=f"{node} does not exist"):
        ComediDevice(node)


@pytest.mark.skipif(Path(DEFAULT_DEVICE).exists(), reason="a comedi device is present")
def test_default_device_is_unavailable_here() -> None:
    with pytest.raises(ComediUnavailable, match="/dev/comedi0"):
        ComediDevice()


def test_missing_library_is_unavailable() -> None:
    with pytest.raises(ComediUnavailable, match=r"cannot load libcomedi-absent\.so\.0"):
        ComediLibrary("libcomedi-absent.so.0")


def test_a_library_that_is_not_comedilib_is_unavailable() -> None:
    with pytest.raises(ComediUnavailable, match="lacks comedi_open"):
        ComediLibrary("libc.so.6")


@pytest.mark.skipif(ctypes.sizeof(ctypes.c_void_p) != 8, reason="offsets are for LP64")
def test_struct_layouts_match_comedi_h() -> None:
    # sizeof/offsetof of comedi_cmd and comedi_range compiled from comedilib 0.11 headers
    assert ctypes.sizeof(ComediCmd) == 80
    offsets = {name: getattr(ComediCmd, name).offset for name, _ in ComediCmd._fields_}
    assert offsets == {
        "subdev": 0, "flags": 4, "start_src": 8, "start_arg": 12, "scan_begin_src": 16,
        "scan_begin_arg": 20, "convert_src": 24, "convert_arg": 28, "scan_end_src": 32,
        "scan_end_arg": 36, "stop_src": 40, "stop_arg": 44, "chanlist": 48,
        "chanlist_len": 56, "data": 64, "data_len": 72,
    }
    assert ctypes.sizeof(ComediRange) == 24 and ComediRange.unit.offset == 16


def test_cr_pack_and_constants() -> None:
    assert cr_pack(3, 1, AREF_DIFF) == 33619971  # CR_PACK(3, 1, AREF_DIFF) in C
    assert cr_pack(0, 0, AREF_GROUND) == 0
    assert cr_pack(15, 2, 1) == (1 << 24) | (2 << 16) | 15
    assert (TRIG_NONE, TRIG_NOW, TRIG_TIMER, TRIG_COUNT) == (1, 2, 16, 32)
    assert (SubdeviceType.AI, SubdeviceType.DIO, SubdeviceType.PWM) == (1, 5, 12)


def test_timed_command_at_400hz() -> None:
    chanlist = [cr_pack(c, 0, AREF_DIFF) for c in (0, 1, 2, 3)]
    cmd, array = build_timed_command(2, chanlist, scan_rate_hz=400.0)
    assert cmd.subdev == 2 and cmd.flags == CMDF_WAKE_EOS
    assert (cmd.start_src, cmd.scan_begin_src, cmd.convert_src) == (TRIG_NOW, TRIG_TIMER,
                                                                      TRIG_TIMER)
    assert cmd.scan_begin_arg == 2_500_000  # ns
    assert (cmd.scan_end_src, cmd.scan_end_arg) == (TRIG_COUNT, 4)
    assert (cmd.stop_src, cmd.stop_arg) == (TRIG_NONE, 0)
    assert cmd.chanlist_len == 4
    assert [cmd.chanlist[i] for i in range(4)] == chanlist
    assert ctypes.addressof(array) == ctypes.cast(cmd.chanlist, ctypes.c_void_p).value
    with pytest.raises(ValueError):
        build_timed_command(0, [])


def test_scan_reader_reassembles_partial_reads() -> None:
    read_fd, write_fd = os.pipe()
    scans = np.arange(30, dtype=np.uint16).reshape(10, 3) * 1000
    payload = scans.tobytes()
    cancelled: list[bool] = []
    acquisition = TimedAcquisition(read_fd, n_channels=3, sample_bytes=2,
                                   scan_period_ns=2_500_000,
                                   cancel=lambda: cancelled.append(True), timeout_s=2.0)

    def feed() -> None:
        for start in range(0, len(payload), 7):  # odd chunks split samples and scans
            os.write(write_fd, payload[start:start + 7])

    writer = threading.Thread(target=feed)
    writer.start()
    try:
        first = acquisition.read_scans(4)
        rest = acquisition.read_scans(6)
    finally:
        writer.join()
    np.testing.assert_array_equal(np.vstack([first, rest]), scans)
    assert first.dtype == np.uint16
    os.close(write_fd)
    with pytest.raises(ComediError, match="acquisition ended"):
        acquisition.read_scans(1)
    acquisition.close()
    acquisition.close()
    assert cancelled == [True]
    os.close(read_fd)


def test_scan_reader_times_out_and_reads_32_bit_samples() -> None:
    read_fd, write_fd = os.pipe()
    try:
        acquisition = TimedAcquisition(read_fd, 2, 4, 2_500_000, timeout_s=0.05)
        with pytest.raises(ComediError, match="no data"):
            acquisition.read_scans(1)
        os.write(write_fd, np.array([70000, 5], dtype=np.uint32).tobytes())
        assert acquisition.read_scans(1).tolist() == [[70000, 5]]
    finally:
        os.close(read_fd)
        os.close(write_fd)
    with pytest.raises(ValueError):
        TimedAcquisition(0, 1, 3, 1)


@pytest.mark.skipif(library_or_none() is None, reason="libcomedi.so.0 not installed")
def test_to_phys_matches_the_vectorised_conversion() -> None:
    library = library_or_none()
    assert library is not None
    rng = ComediRange(-10.0, 10.0, UNIT_VOLT)
    adc = AdcRange(-10.0, 10.0, 65535)
    for code in (1, 12345, 32768, 65534):
        assert library.to_phys(code, rng, 65535) == pytest.approx(
            float(adc.codes_to_volts(np.array([code]))[0]), abs=1e-12)
    assert np.isnan(library.to_phys(0, rng, 65535))  # out of range at the rails
    assert np.isnan(library.to_phys(65535, rng, 65535))
