"""Exceptions raised by the DAQ driver library (no printing, no exit: callers decide)."""


class DaqError(Exception):
    """Base class of every error raised by this package."""


class ScenarioError(DaqError):
    """A scenario file or mapping is invalid; the message names the offending field."""


class CalibrationError(DaqError):
    """Calibration data cannot be applied or estimated (e.g. too few finite samples)."""


class CsvSourceError(DaqError):
    """A recorded CSV cannot be read (missing file, missing required column)."""


class ComediUnavailable(DaqError):  # noqa: N818 (name used by the applicator)
    """libcomedi or the /dev/comedi* device node is not present on this machine."""


class ComediError(DaqError):
    """A libcomedi call failed; the message carries comedi_strerror() text."""
