"""Exceptions raised by the piezo analysis library."""


class PiezoAnalysisError(Exception):
    """Base class of every error raised by this package."""


class CalibrationError(PiezoAnalysisError):
    """A calibration (bk of eq. 5.24, slip map of section 8.1) cannot be computed."""


class ReferenceProfileError(PiezoAnalysisError):
    """The zero-slip profile f(x) of section 7.3.1 cannot be fitted."""


class TraceFormatError(PiezoAnalysisError):
    """A trace file or array does not have the documented layout."""


class ConfigurationError(PiezoAnalysisError):
    """A node parameter or stream setting cannot be used."""
