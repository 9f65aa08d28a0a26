"""Small checks used by the configuration dataclasses; each raises ConfigError."""

from collections.abc import Iterable
import math

from friction_sensing.errors import ConfigError


def require_number(name: str, value: object) -> float:
    """Return ``value`` as float if it is a finite real number (bool is rejected)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f'{name} must be a number, got {value!r}')
    if not math.isfinite(value):
        raise ConfigError(f'{name} must be finite, got {value!r}')
    return float(value)


def require_int(name: str, value: object, minimum: int | None = None) -> int:
    """Return ``value`` if it is an int (bool rejected), optionally at least ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f'{name} must be an integer, got {value!r}')
    if minimum is not None and value < minimum:
        raise ConfigError(f'{name} must be >= {minimum}, got {value}')
    return value


def require_positive(name: str, value: object) -> float:
    """Return ``value`` if it is a finite number > 0."""
    number = require_number(name, value)
    if number <= 0.0:
        raise ConfigError(f'{name} must be > 0, got {value!r}')
    return number


def require_non_negative(name: str, value: object) -> float:
    """Return ``value`` if it is a finite number >= 0."""
    number = require_number(name, value)
    if number < 0.0:
        raise ConfigError(f'{name} must be >= 0, got {value!r}')
    return number


def require_in_range(name: str, value: object, low: float, high: float) -> float:
    """Return ``value`` if it is a finite number in the closed interval [low, high]."""
    number = require_number(name, value)
    if not low <= number <= high:
        raise ConfigError(f'{name} must be in [{low}, {high}], got {value!r}')
    return number


def require_not_below(name: str, value: float, low_name: str, low: float) -> float:
    """Return ``value`` if it is at least ``low``, the value of parameter ``low_name``."""
    if value < low:
        raise ConfigError(f'{name} = {value} must be >= {low_name} = {low}')
    return value


def require_below_nyquist(name: str, cutoff_hz: float, sample_rate_hz: float) -> float:
    """Return ``cutoff_hz`` if it is below the Nyquist frequency of ``sample_rate_hz``."""
    nyquist = 0.5 * sample_rate_hz
    if cutoff_hz >= nyquist:
        raise ConfigError(f'{name} = {cutoff_hz} must be below the Nyquist frequency {nyquist} Hz')
    return cutoff_hz


def require_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``."""
    allowed = tuple(choices)
    if value not in allowed:
        raise ConfigError(f'unknown {name} {value!r}; expected one of {", ".join(allowed)}')
    return str(value)


def seconds_to_samples(name: str, seconds: float, sample_rate_hz: float, minimum: int = 1) -> int:
    """Convert a duration to a whole number of samples (rounded), at least ``minimum``."""
    samples = round(seconds * sample_rate_hz)
    if samples < minimum:
        raise ConfigError(
            f'{name} = {seconds} s is {samples} samples at {sample_rate_hz} Hz; '
            f'at least {minimum} needed'
        )
    return samples
