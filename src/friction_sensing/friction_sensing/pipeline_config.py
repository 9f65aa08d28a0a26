"""Configuration dataclasses of the whole friction pipeline (validated on creation)."""

from dataclasses import dataclass, field, fields, is_dataclass

from friction_sensing.accel_aided import AccelAidedConfig
from friction_sensing.butterworth import ButterworthConfig
from friction_sensing.change_detector import ChangeDetectorConfig
from friction_sensing.errors import ConfigError
from friction_sensing.friction import FrictionConfig
from friction_sensing.fused import FusedConfig
from friction_sensing.hann_mean import HannMeanConfig
from friction_sensing.low_speed import LowSpeedSmoothingConfig
from friction_sensing.quadratic_mean import BiasedQmfConfig
from friction_sensing.steering_compensation import SteeringCompensationConfig
from friction_sensing.validation import (
    require_choice,
    require_in_range,
    require_non_negative,
    require_positive,
)

FILTER_TYPES = ('butterworth', 'hann_mean', 'biased_qmf', 'accel_aided', 'fused')


def _check_sections(config: object) -> None:
    """Reject a nested section that is not an instance of its declared dataclass."""
    for item in fields(config):  # type: ignore[arg-type]
        value = getattr(config, item.name)
        expected = item.type
        if isinstance(expected, type) and is_dataclass(expected):
            if not isinstance(value, expected):
                raise ConfigError(
                    f'{item.name} must be a {expected.__name__}, got {type(value).__name__}'
                )


@dataclass(frozen=True)
class FilterConfig:
    """Which force filter runs (section 1.4) and the parameters of each."""

    filter_type: str = 'fused'
    butterworth: ButterworthConfig = field(default_factory=ButterworthConfig)
    hann_mean: HannMeanConfig = field(default_factory=HannMeanConfig)
    biased_qmf: BiasedQmfConfig = field(default_factory=BiasedQmfConfig)
    accel_aided: AccelAidedConfig = field(default_factory=AccelAidedConfig)
    fused: FusedConfig = field(default_factory=FusedConfig)

    def __post_init__(self) -> None:
        require_choice('filter_type', self.filter_type, FILTER_TYPES)
        _check_sections(self)


@dataclass(frozen=True)
class ValidityConfig:
    """When the friction estimate counts as valid.

    A sample is valid when the speed is at least ``min_speed_mps`` and at least
    ``min_coverage`` of the force samples in the last ``window_s`` were good.
    """

    min_speed_mps: float = 2.0
    window_s: float = 0.2
    min_coverage: float = 0.95

    def __post_init__(self) -> None:
        require_non_negative('validity.min_speed_mps', self.min_speed_mps)
        require_positive('validity.window_s', self.window_s)
        require_in_range('validity.min_coverage', self.min_coverage, 0.0, 1.0)


@dataclass(frozen=True)
class PipelineConfig:
    """Configuration of ``pipeline.FrictionPipeline``; all values in SI units."""

    sample_rate_hz: float = 400.0
    steering: SteeringCompensationConfig = field(default_factory=SteeringCompensationConfig)
    filter: FilterConfig = field(default_factory=FilterConfig)
    friction: FrictionConfig = field(default_factory=FrictionConfig)
    validity: ValidityConfig = field(default_factory=ValidityConfig)
    low_speed_smoothing: LowSpeedSmoothingConfig = field(
        default_factory=LowSpeedSmoothingConfig
    )
    detector: ChangeDetectorConfig = field(default_factory=ChangeDetectorConfig)

    def __post_init__(self) -> None:
        require_positive('sample_rate_hz', self.sample_rate_hz)
        _check_sections(self)
