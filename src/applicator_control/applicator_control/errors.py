"""Exceptions raised by the applicator control library."""


class ApplicatorControlError(Exception):
    """Base class of every error raised by this package."""


class ConfigurationError(ApplicatorControlError, ValueError):
    """A parameter value is out of range or inconsistent with another one."""


class UnknownNameError(ApplicatorControlError, ValueError):
    """A material, weather condition, trend or relay backend name is not known."""


class RateUnavailableError(ApplicatorControlError, LookupError):
    """The MnDOT rate table gives no rate for the requested combination."""


class NotRecommendedError(RateUnavailableError):
    """The table cell reads "Not recommended" for this material."""


class NoGuidelineError(RateUnavailableError):
    """No table row or cell covers this temperature, condition and material."""


class RelayError(ApplicatorControlError):
    """The relay output could not be driven, or was used while closed."""


class RelayUnavailable(RelayError):  # noqa: N818 - name of the interface contract
    """The relay hardware or its driver library is not present on this machine."""


class InvalidInputError(ApplicatorControlError, ValueError):
    """An input value (time, speed, temperature) is NaN, negative or out of order."""


class RecordError(ApplicatorControlError):
    """A treatment record file is not a GeoPackage of this logger, or is damaged."""
