"""Exceptions raised by the RoadWatch driver library (report §3.1)."""


class RoadWatchError(Exception):
    """Base class of every error raised by this package."""


class EncodeError(RoadWatchError, ValueError):
    """A value cannot be represented in the frame's hex digits."""


class ConfigError(RoadWatchError, ValueError):
    """A numeric setting (timeout, rate, ratio, baud rate...) is invalid."""


class SerialLinkError(RoadWatchError):
    """The serial port could not be opened."""


class PortNotFoundError(SerialLinkError):
    """The serial device node does not exist."""


class SimulatorError(RoadWatchError):
    """The RoadWatch simulator was used in a way it does not support."""
