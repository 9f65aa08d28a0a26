"""Spot-treatment control law of report §3.2 (Figures 3.1 and 3.2).

Spot treatment is used only below 15 °F pavement temperature, so the applicator is switched on
where the pavement is colder than 15 °F AND the friction coefficient is below 0.6 (both
thresholds are parameters; the report calls 0.6 arbitrary). Each threshold has hysteresis: the
"cold" latch sets below ``temp_on_c`` and clears at or above ``temp_off_c``; the "low friction"
latch sets below ``mu_on`` and clears at or above ``mu_off``. Once on, the output stays on for
at least ``min_on_s``. A missing, NaN or stale temperature, or an invalid friction input, switches
the output off at once (overriding the minimum on-time), clears the affected latch and gives an
alert reason: the control law never applies material on information it does not have.

The low-friction condition comes from the change detector's decision when one is given
(``low_friction``), otherwise from the μ estimate with the hysteresis above.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
import math

from applicator_control.errors import (
    ConfigurationError,
    InvalidInputError,
    RateUnavailableError,
)
from applicator_control.rate_table import (
    Condition,
    Material,
    RateEntry,
    RateTable,
    Trend,
    coerce_name,
    default_table,
)
from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW
from snowplow_runtime.units import fahrenheit_to_celsius


class Reason(StrEnum):
    """Why the control law decided as it did."""

    APPLY = 'apply'
    MIN_ON_TIME = 'min_on_time'
    PAVEMENT_NOT_COLD = 'pavement_not_cold'
    FRICTION_OK = 'friction_ok'
    TEMPERATURE_MISSING = 'temperature_missing'
    TEMPERATURE_STALE = 'temperature_stale'
    FRICTION_INVALID = 'friction_invalid'


ALERT_REASONS = frozenset(
    {Reason.TEMPERATURE_MISSING, Reason.TEMPERATURE_STALE, Reason.FRICTION_INVALID}
)
"""Reasons that mean automatic application is impossible and the operator should be told."""


@dataclass(frozen=True)
class ControlLawConfig:
    """Thresholds of §3.2 with hysteresis, plus the table column used for the rate."""

    temp_on_c: float = fahrenheit_to_celsius(15.0)
    temp_off_c: float = fahrenheit_to_celsius(16.0)
    mu_on: float = MU_ON_BELOW
    mu_off: float = MU_OFF_AT
    min_on_s: float = 1.0
    max_temp_age_s: float = 5.0
    material: Material = Material.WINTER_SAND
    condition: Condition = Condition.SNOW
    trend: Trend = Trend.FALLING

    def __post_init__(self) -> None:
        object.__setattr__(self, 'material', coerce_name(Material, self.material))
        object.__setattr__(self, 'condition', coerce_name(Condition, self.condition))
        object.__setattr__(self, 'trend', coerce_name(Trend, self.trend))
        values = (self.temp_on_c, self.temp_off_c, self.mu_on, self.mu_off, self.min_on_s)
        if not all(math.isfinite(value) for value in values):
            raise ConfigurationError('control law thresholds must be finite')
        if self.temp_off_c < self.temp_on_c:
            raise ConfigurationError('temp_off_c must be >= temp_on_c (hysteresis)')
        if not 0.0 < self.mu_on <= self.mu_off:
            raise ConfigurationError('need 0 < mu_on <= mu_off (hysteresis)')
        if self.min_on_s < 0.0:
            raise ConfigurationError('min_on_s must be >= 0')
        if not self.max_temp_age_s > 0.0:
            raise ConfigurationError('max_temp_age_s must be > 0')


@dataclass(frozen=True)
class ControlInputs:
    """One evaluation of the control law.

    ``temp_age_s`` is the age of ``pavement_temp_c`` at time ``t`` (NaN counts as stale).
    ``low_friction`` is the change detector's decision; None means "use ``mu``".
    ``invalid_detail`` says why the friction input is invalid when ``mu_valid`` is False.
    """

    t: float
    mu: float
    mu_valid: bool
    pavement_temp_c: float | None
    temp_age_s: float
    low_friction: bool | None = None
    invalid_detail: str = 'friction estimate invalid'


@dataclass(frozen=True)
class ControlDecision:
    """Output of the control law; ``rate`` is set only while applying."""

    t: float
    apply: bool
    reason: Reason
    detail: str
    cold: bool
    low_friction: bool
    rate: RateEntry | None
    rate_unavailable: str

    @property
    def alert(self) -> bool:
        return self.reason in ALERT_REASONS


def _hysteresis(latched: bool, value: float, on_below: float, off_at: float) -> bool:
    """Latch set by ``value < on_below`` and cleared by ``value >= off_at``."""
    return value < off_at if latched else value < on_below


class SpotTreatmentControlLaw:
    """Stateful §3.2 decision: call :meth:`step` with non-decreasing times."""

    def __init__(
        self, config: ControlLawConfig | None = None, table: RateTable | None = None
    ) -> None:
        self._config = config if config is not None else ControlLawConfig()
        self._table = table if table is not None else default_table()
        try:
            self._table.require_rates_below(
                self._config.temp_on_c, self._config.condition, self._config.material
            )
        except RateUnavailableError as error:
            raise ConfigurationError(
                f'{self._config.material.value} for {self._config.condition.value} cannot be '
                f'spot-treated below the temperature threshold: {error}'
            ) from error
        self.reset()

    @property
    def config(self) -> ControlLawConfig:
        return self._config

    def reset(self) -> None:
        self._cold = False
        self._slippery = False
        self._on_since: float | None = None
        self._last_t: float | None = None

    def step(self, inputs: ControlInputs) -> ControlDecision:
        cfg = self._config
        if math.isnan(inputs.t) or (self._last_t is not None and inputs.t < self._last_t):
            raise InvalidInputError(f'time {inputs.t} is NaN or earlier than {self._last_t}')
        self._last_t = inputs.t

        temperature_fault = self._update_cold(inputs)
        friction_fault = self._update_slippery(inputs)
        fault = temperature_fault or friction_fault
        if fault is not None:
            self._on_since = None
            return self._decision(inputs, False, fault[0], fault[1])

        if self._cold and self._slippery:
            if self._on_since is None:
                self._on_since = inputs.t
            source = 'detector' if inputs.low_friction is not None else f'mu {inputs.mu:.2f}'
            detail = f'low friction ({source}) and pavement {inputs.pavement_temp_c:.1f} °C'
            return self._decision(inputs, True, Reason.APPLY, detail)
        if self._on_since is not None and inputs.t - self._on_since < cfg.min_on_s:
            held = inputs.t - self._on_since
            detail = f'on for {held:.3f} s < minimum {cfg.min_on_s:.3f} s'
            return self._decision(inputs, True, Reason.MIN_ON_TIME, detail)
        self._on_since = None
        if not self._cold:
            detail = f'pavement {inputs.pavement_temp_c:.1f} °C not below threshold'
            return self._decision(inputs, False, Reason.PAVEMENT_NOT_COLD, detail)
        return self._decision(inputs, False, Reason.FRICTION_OK, 'friction not low')

    def _update_cold(self, inputs: ControlInputs) -> tuple[Reason, str] | None:
        cfg = self._config
        temp = inputs.pavement_temp_c
        if temp is None or math.isnan(temp):
            self._cold = False
            return Reason.TEMPERATURE_MISSING, 'no pavement temperature'
        if not inputs.temp_age_s <= cfg.max_temp_age_s:
            self._cold = False
            return (
                Reason.TEMPERATURE_STALE,
                f'pavement temperature {inputs.temp_age_s:.3f} s old > {cfg.max_temp_age_s} s',
            )
        self._cold = _hysteresis(self._cold, temp, cfg.temp_on_c, cfg.temp_off_c)
        return None

    def _update_slippery(self, inputs: ControlInputs) -> tuple[Reason, str] | None:
        if not inputs.mu_valid or (inputs.low_friction is None and math.isnan(inputs.mu)):
            self._slippery = False
            return Reason.FRICTION_INVALID, inputs.invalid_detail
        if inputs.low_friction is not None:
            self._slippery = inputs.low_friction
        else:
            cfg = self._config
            self._slippery = _hysteresis(self._slippery, inputs.mu, cfg.mu_on, cfg.mu_off)
        return None

    def _decision(
        self, inputs: ControlInputs, apply: bool, reason: Reason, detail: str
    ) -> ControlDecision:
        rate: RateEntry | None = None
        unavailable = ''
        if apply and inputs.pavement_temp_c is not None:
            cfg = self._config
            try:
                rate = self._table.lookup(
                    inputs.pavement_temp_c, cfg.condition, cfg.material, cfg.trend
                )
            except RateUnavailableError as error:
                unavailable = str(error)
        return ControlDecision(
            t=inputs.t,
            apply=apply,
            reason=reason,
            detail=detail,
            cold=self._cold,
            low_friction=self._slippery,
            rate=rate,
            rate_unavailable=unavailable,
        )
