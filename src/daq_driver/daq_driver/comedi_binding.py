"""ctypes binding to libcomedi (comedilib) for the DAQ board (report §2.1: Sensoray 626,
16-bit A/D, digital I/O driving the applicator relay, §3.1).

Structures and constants mirror comedilib's ``comedi.h`` / ``comedilib.h``. A missing
``libcomedi.so.0`` or device node raises :class:`ComediUnavailable`; a failing call raises
:class:`ComediError` with ``comedi_strerror`` text.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import ctypes
from enum import IntEnum
import os
from pathlib import Path
import select
from types import TracebackType

import numpy as np

from daq_driver.calibration import AdcRange
from daq_driver.errors import ComediError, ComediUnavailable

LIBRARY_NAME = "libcomedi.so.0"
DEFAULT_DEVICE = "/dev/comedi0"

lsampl_t = ctypes.c_uint
sampl_t = ctypes.c_ushort

# comedi.h: analog references (CR_PACK aref field)
AREF_GROUND = 0x00
AREF_COMMON = 0x01
AREF_DIFF = 0x02
AREF_OTHER = 0x03

# comedi.h: command flags and trigger sources
CMDF_WAKE_EOS = 0x00000020
TRIG_NONE = 0x00000001
TRIG_NOW = 0x00000002
TRIG_FOLLOW = 0x00000004
TRIG_TIMER = 0x00000010
TRIG_COUNT = 0x00000020

SDF_LSAMPL = 0x10000000  # subdevice uses 32-bit samples (lsampl_t) in the read buffer

COMEDI_INPUT = 0
COMEDI_OUTPUT = 1

UNIT_VOLT = 0
UNIT_MA = 1
UNIT_NONE = 2

COMEDI_OOR_NAN = 1  # comedilib.h enum comedi_oor_behavior


class SubdeviceType(IntEnum):
    """comedi.h ``enum comedi_subdevice_type``."""

    UNUSED = 0
    AI = 1
    AO = 2
    DI = 3
    DO = 4
    DIO = 5
    COUNTER = 6
    TIMER = 7
    MEMORY = 8
    CALIB = 9
    PROC = 10
    SERIAL = 11
    PWM = 12


class ComediRange(ctypes.Structure):
    """comedilib.h ``comedi_range``."""

    _fields_ = [("min", ctypes.c_double), ("max", ctypes.c_double), ("unit", ctypes.c_uint)]


class ComediCmd(ctypes.Structure):
    """comedi.h ``struct comedi_cmd_struct``."""

    _fields_ = [
        ("subdev", ctypes.c_uint),
        ("flags", ctypes.c_uint),
        ("start_src", ctypes.c_uint),
        ("start_arg", ctypes.c_uint),
        ("scan_begin_src", ctypes.c_uint),
        ("scan_begin_arg", ctypes.c_uint),
        ("convert_src", ctypes.c_uint),
        ("convert_arg", ctypes.c_uint),
        ("scan_end_src", ctypes.c_uint),
        ("scan_end_arg", ctypes.c_uint),
        ("stop_src", ctypes.c_uint),
        ("stop_arg", ctypes.c_uint),
        ("chanlist", ctypes.POINTER(ctypes.c_uint)),
        ("chanlist_len", ctypes.c_uint),
        ("data", ctypes.POINTER(sampl_t)),
        ("data_len", ctypes.c_uint),
    ]


def cr_pack(channel: int, range_index: int, aref: int) -> int:
    """comedi.h ``CR_PACK``: ((aref & 3) << 24) | ((range & 0xff) << 16) | chan."""
    return ((aref & 0x3) << 24) | ((range_index & 0xFF) << 16) | channel


_PROTOTYPES: dict[str, tuple[object, list[object]]] = {
    "comedi_open": (ctypes.c_void_p, [ctypes.c_char_p]),
    "comedi_close": (ctypes.c_int, [ctypes.c_void_p]),
    "comedi_errno": (ctypes.c_int, []),
    "comedi_strerror": (ctypes.c_char_p, [ctypes.c_int]),
    "comedi_fileno": (ctypes.c_int, [ctypes.c_void_p]),
    "comedi_set_global_oor_behavior": (ctypes.c_int, [ctypes.c_int]),
    "comedi_find_subdevice_by_type": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int,
                                                     ctypes.c_uint]),
    "comedi_get_n_channels": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint]),
    "comedi_get_subdevice_flags": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint]),
    "comedi_get_maxdata": (lsampl_t, [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint]),
    "comedi_get_range": (ctypes.POINTER(ComediRange),
                         [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint]),
    "comedi_data_read": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint,
                                        ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(lsampl_t)]),
    "comedi_to_phys": (ctypes.c_double, [lsampl_t, ctypes.POINTER(ComediRange), lsampl_t]),
    "comedi_dio_config": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint,
                                         ctypes.c_uint]),
    "comedi_dio_write": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint,
                                        ctypes.c_uint]),
    "comedi_dio_read": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint,
                                       ctypes.POINTER(ctypes.c_uint)]),
    "comedi_command_test": (ctypes.c_int, [ctypes.c_void_p, ctypes.POINTER(ComediCmd)]),
    "comedi_command": (ctypes.c_int, [ctypes.c_void_p, ctypes.POINTER(ComediCmd)]),
    "comedi_cancel": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_uint]),
}


class ComediLibrary:
    """libcomedi loaded with typed prototypes; out-of-range conversions give NaN."""

    def __init__(self, name: str = LIBRARY_NAME) -> None:
        try:
            self.lib = ctypes.CDLL(name)
        except OSError as exc:
            raise ComediUnavailable(
                f"cannot load {name} ({exc}); install comedilib (Debian package libcomedi0)"
            ) from exc
        for function, (restype, argtypes) in _PROTOTYPES.items():
            try:
                proto = getattr(self.lib, function)
            except AttributeError as exc:
                raise ComediUnavailable(f"{name} lacks {function}: not a comedilib") from exc
            proto.restype = restype
            proto.argtypes = argtypes
        self.lib.comedi_set_global_oor_behavior(COMEDI_OOR_NAN)

    def last_error(self) -> str:
        """``comedi_strerror(comedi_errno())``."""
        errno = self.lib.comedi_errno()
        message = self.lib.comedi_strerror(errno)
        return f"{message.decode(errors='replace') if message else 'unknown error'} ({errno})"

    def to_phys(self, data: int, rng: ComediRange, maxdata: int) -> float:
        """``comedi_to_phys``: code -> physical units of ``rng``; NaN at the rails."""
        return float(self.lib.comedi_to_phys(data, ctypes.byref(rng), maxdata))


def build_timed_command(
    subdevice: int, chanlist: Sequence[int], scan_rate_hz: float = 400.0
) -> tuple[ComediCmd, ctypes.Array[ctypes.c_uint]]:
    """Continuous timed acquisition: one scan over ``chanlist`` (CR_PACK values) every
    1/scan_rate_hz (TRIG_TIMER), channels converted back to back, woken each scan.
    Returns the command and the chanlist array it points to (keep the array alive until
    ``comedi_command`` has been called)."""
    if not chanlist:
        raise ValueError("chanlist is empty")
    array = (ctypes.c_uint * len(chanlist))(*chanlist)
    cmd = ComediCmd()
    cmd.subdev = subdevice
    cmd.flags = CMDF_WAKE_EOS
    cmd.start_src, cmd.start_arg = TRIG_NOW, 0
    cmd.scan_begin_src, cmd.scan_begin_arg = TRIG_TIMER, round(1e9 / scan_rate_hz)
    cmd.convert_src, cmd.convert_arg = TRIG_TIMER, 0  # command_test raises it to the minimum
    cmd.scan_end_src, cmd.scan_end_arg = TRIG_COUNT, len(chanlist)
    cmd.stop_src, cmd.stop_arg = TRIG_NONE, 0
    cmd.chanlist = ctypes.cast(array, ctypes.POINTER(ctypes.c_uint))
    cmd.chanlist_len = len(chanlist)
    return cmd, array


class TimedAcquisition:
    """Reads whole scans of a running comedi command from the device file descriptor."""

    def __init__(
        self,
        fd: int,
        n_channels: int,
        sample_bytes: int,
        scan_period_ns: int,
        cancel: Callable[[], None] | None = None,
        timeout_s: float = 1.0,
    ) -> None:
        if sample_bytes not in (2, 4):
            raise ValueError(f"sample_bytes must be 2 or 4, got {sample_bytes}")
        self.n_channels = n_channels
        self.scan_period_ns = scan_period_ns
        self._fd = fd
        self._dtype = np.dtype(np.uint16 if sample_bytes == 2 else np.uint32)
        self._scan_bytes = n_channels * sample_bytes
        self._buffer = bytearray()
        self._cancel = cancel
        self._timeout_s = timeout_s

    def read_scans(self, n_scans: int) -> np.ndarray:
        """Block until ``n_scans`` scans arrived; raw codes, shape (n_scans, n_channels)."""
        needed = n_scans * self._scan_bytes
        while len(self._buffer) < needed:
            ready, _, _ = select.select([self._fd], [], [], self._timeout_s)
            if not ready:
                raise ComediError(f"no data from the acquisition for {self._timeout_s} s")
            try:
                chunk = os.read(self._fd, max(needed - len(self._buffer), self._scan_bytes))
            except OSError as exc:
                raise ComediError(f"acquisition read failed ({exc.strerror}): "
                                  "buffer overflow or device error") from exc
            if not chunk:
                raise ComediError("acquisition ended (device reported end of data)")
            self._buffer += chunk
        data = np.frombuffer(bytes(self._buffer[:needed]), dtype=self._dtype)
        del self._buffer[:needed]
        return data.reshape(n_scans, self.n_channels)

    def close(self) -> None:
        """Stop the acquisition (comedi_cancel)."""
        if self._cancel is not None:
            self._cancel()
            self._cancel = None


class ComediDevice:
    """An open comedi device (``comedi_open``); use as a context manager."""

    def __init__(self, path: str | Path = DEFAULT_DEVICE, library_name: str = LIBRARY_NAME):
        self.path = Path(path)
        if not self.path.exists():
            raise ComediUnavailable(
                f"{self.path} does not exist: no comedi device node (is the board's driver,"
                " e.g. s626, loaded and the device configured?)"
            )
        self.comedi = ComediLibrary(library_name)
        handle = self.comedi.lib.comedi_open(str(self.path).encode())
        if not handle:
            raise ComediError(f"comedi_open({self.path}): {self.comedi.last_error()}")
        self._handle: int | None = handle

    def __enter__(self) -> ComediDevice:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    @property
    def handle(self) -> int:
        if self._handle is None:
            raise ComediError(f"{self.path} is closed")
        return self._handle

    def _check(self, result: int, call: str) -> int:
        if result < 0:
            raise ComediError(f"{call} on {self.path}: {self.comedi.last_error()}")
        return result

    def close(self) -> None:
        if self._handle is not None:
            handle, self._handle = self._handle, None
            self._check(self.comedi.lib.comedi_close(handle), "comedi_close")

    def find_subdevice_by_type(self, subdevice_type: SubdeviceType, start: int = 0) -> int:
        """First subdevice of ``subdevice_type`` at index >= ``start``."""
        return self._check(
            self.comedi.lib.comedi_find_subdevice_by_type(self.handle, int(subdevice_type),
                                                          start),
            f"comedi_find_subdevice_by_type({subdevice_type.name})",
        )

    def n_channels(self, subdevice: int) -> int:
        return self._check(self.comedi.lib.comedi_get_n_channels(self.handle, subdevice),
                           "comedi_get_n_channels")

    def get_maxdata(self, subdevice: int, channel: int) -> int:
        maxdata = int(self.comedi.lib.comedi_get_maxdata(self.handle, subdevice, channel))
        if maxdata == 0:
            raise ComediError(f"comedi_get_maxdata on {self.path}: {self.comedi.last_error()}")
        return maxdata

    def get_range(self, subdevice: int, channel: int, range_index: int) -> ComediRange:
        """A copy of the channel's range ``range_index``."""
        pointer = self.comedi.lib.comedi_get_range(self.handle, subdevice, channel, range_index)
        if not pointer:
            raise ComediError(f"comedi_get_range on {self.path}: {self.comedi.last_error()}")
        found = pointer.contents
        return ComediRange(found.min, found.max, found.unit)

    def adc_range(self, subdevice: int, channel: int, range_index: int) -> AdcRange:
        """Range and maxdata as an :class:`AdcRange` (vectorised conversion, saturation)."""
        rng = self.get_range(subdevice, channel, range_index)
        return AdcRange(rng.min, rng.max, self.get_maxdata(subdevice, channel))

    def data_read(self, subdevice: int, channel: int, range_index: int,
                  aref: int = AREF_GROUND) -> int:
        """One raw sample (``comedi_data_read``)."""
        value = lsampl_t()
        self._check(
            self.comedi.lib.comedi_data_read(self.handle, subdevice, channel, range_index, aref,
                                             ctypes.byref(value)),
            "comedi_data_read",
        )
        return int(value.value)

    def to_phys(self, data: int, rng: ComediRange, maxdata: int) -> float:
        return self.comedi.to_phys(data, rng, maxdata)

    def dio_config(self, subdevice: int, channel: int, output: bool) -> None:
        """Configure a digital line as output (True) or input (False)."""
        direction = COMEDI_OUTPUT if output else COMEDI_INPUT
        self._check(self.comedi.lib.comedi_dio_config(self.handle, subdevice, channel,
                                                      direction), "comedi_dio_config")

    def dio_write(self, subdevice: int, channel: int, bit: bool | int) -> None:
        """Drive a digital output line high (truthy) or low."""
        self._check(self.comedi.lib.comedi_dio_write(self.handle, subdevice, channel,
                                                     1 if bit else 0), "comedi_dio_write")

    def dio_read(self, subdevice: int, channel: int) -> int:
        """Read a digital line's level (0 or 1)."""
        bit = ctypes.c_uint(0)
        self._check(self.comedi.lib.comedi_dio_read(self.handle, subdevice, channel,
                                                    ctypes.byref(bit)), "comedi_dio_read")
        return int(bit.value)

    def start_timed_acquisition(
        self,
        subdevice: int,
        channels: Sequence[int],
        range_index: int = 0,
        aref: int = AREF_GROUND,
        scan_rate_hz: float = 400.0,
        timeout_s: float = 1.0,
    ) -> TimedAcquisition:
        """Start a continuous TRIG_TIMER acquisition of ``channels`` (report: 400 Hz)."""
        chanlist = [cr_pack(c, range_index, aref) for c in channels]
        cmd, array = build_timed_command(subdevice, chanlist, scan_rate_hz)
        lib = self.comedi.lib
        result = 0
        for _ in range(3):  # drivers adjust arguments; two passes normally settle
            result = lib.comedi_command_test(self.handle, ctypes.byref(cmd))
            if result in (0, -1, 1, 2, 5):
                break
        if result != 0:
            raise ComediError(f"comedi_command_test rejected the command (code {result}): "
                              f"{self.comedi.last_error()}")
        self._check(lib.comedi_command(self.handle, ctypes.byref(cmd)), "comedi_command")
        flags = self._check(lib.comedi_get_subdevice_flags(self.handle, subdevice),
                            "comedi_get_subdevice_flags")
        del array  # comedi_command copied the chanlist into the kernel
        handle = self.handle

        def cancel() -> None:
            lib.comedi_cancel(handle, subdevice)

        return TimedAcquisition(
            fd=self._check(lib.comedi_fileno(self.handle), "comedi_fileno"),
            n_channels=len(chanlist),
            sample_bytes=4 if flags & SDF_LSAMPL else 2,
            scan_period_ns=int(cmd.scan_begin_arg),
            cancel=cancel,
            timeout_s=timeout_s,
        )
