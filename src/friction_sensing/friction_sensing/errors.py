"""Exceptions raised by the friction_sensing library."""


class FrictionSensingError(Exception):
    """Base class of every error raised by this package."""


class ConfigError(FrictionSensingError, ValueError):
    """A configuration value or a parameters file is invalid."""


class InputDataError(FrictionSensingError, ValueError):
    """Input arrays or an input file do not have the expected shape or columns."""
