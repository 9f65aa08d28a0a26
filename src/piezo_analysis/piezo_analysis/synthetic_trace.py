"""Synthetic piezo traces from the tyre models of chapter 5, for tests and demos.

Developed voltage inside the contact patch (section 6.3: the sensor sees both forces):
V_S(x) = vertical_gain * p(x) + lateral_gain * d(x), with p the (skewed) parabolic pressure
of eq. 5.9 and d a lateral deflection profile (beam_deflection or the brush profiles of
tire_models). The sign of lateral_gain relative to vertical_gain chooses whether the two
stresses add or oppose (section 6.3). The measured voltage is V_L = G V_S (eq. 4.9) plus
a DC bias and white noise; the patch recurs once per tyre revolution.
"""

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from piezo_analysis.patch_analysis import REPORT_SPEED_M_S
from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.tire_models import parabolic_pressure

LateralProfile = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""Lateral deflection [m] as a function of position x [m] in the patch."""


@dataclass(frozen=True)
class SensorModel:
    """Sensitivity of the developed voltage to pressure and to lateral deflection."""

    vertical_gain_v_per_pa: float = -3.0e-4
    """Negative, as the zero-slip polynomials of chapter 8 are (about -17 V at the peak)."""
    lateral_gain_v_per_m: float = -700.0
    """Negative: the stresses add to the vertical one (alpha < 0, sections 8.1-8.2)."""
    half_width_m: float = 0.025
    """Tyre half-width b of eq. 5.8-5.9."""
    pressure_skew: float = 0.3
    """Leading-edge skew of the pressure distribution (section 7.3.1)."""


@dataclass(frozen=True)
class TraceTiming:
    """Sampling and wheel motion of a synthetic trace."""

    sample_rate_hz: float = 1000.0
    speed_m_s: float = REPORT_SPEED_M_S
    circumference_m: float = 0.6
    revolutions: int = 4
    first_entry_s: float = 0.4


@dataclass(frozen=True)
class SyntheticTrace:
    """Samples of a synthetic trace and the true patch entry times."""

    time_s: NDArray[np.float64]
    voltage_v: NDArray[np.float64]
    entry_times_s: NDArray[np.float64]
    patch_duration_s: float


@dataclass(frozen=True)
class PatchSpec:
    """What the tyre does in every contact patch of a synthetic trace."""

    contact_length_m: float
    fz_n: float
    lateral: LateralProfile | None = None
    """None: zero slip, no lateral deflection."""
    sensor: SensorModel = field(default_factory=SensorModel)


def developed_patch_voltage(x: NDArray[np.float64], spec: PatchSpec) -> NDArray[np.float64]:
    """V_S(x) inside the patch (zero outside [0, 2a])."""
    sensor = spec.sensor
    pressure = parabolic_pressure(x, spec.contact_length_m, spec.fz_n, sensor.half_width_m,
                                  sensor.pressure_skew)
    v = sensor.vertical_gain_v_per_pa * pressure
    if spec.lateral is not None:
        inside = (x >= 0.0) & (x <= spec.contact_length_m)
        v = v + sensor.lateral_gain_v_per_m * np.where(inside, spec.lateral(x), 0.0)
    return v


def synthetic_trace(spec: PatchSpec, timing: TraceTiming | None = None,
                    circuit: PiezoCircuit | None = None, noise_v: float = 0.0,
                    bias_v: float = 0.0,
                    rng: np.random.Generator | None = None) -> SyntheticTrace:
    """Measured voltage V_L over several revolutions: G V_S (eq. 4.9) + bias + noise."""
    timing = timing or TraceTiming()
    circuit = circuit or PiezoCircuit()
    period = timing.circumference_m / timing.speed_m_s
    duration = spec.contact_length_m / timing.speed_m_s
    if duration >= period:
        raise ValueError(f"patch ({duration:.3f} s) must be shorter than a revolution "
                         f"({period:.3f} s)")
    total = timing.first_entry_s + timing.revolutions * period
    t = np.arange(int(np.ceil(total * timing.sample_rate_hz))) / timing.sample_rate_hz
    entries = timing.first_entry_s + period * np.arange(timing.revolutions)
    phase = np.mod(t - timing.first_entry_s, period)
    phase[t < timing.first_entry_s] = -1.0
    developed = developed_patch_voltage(timing.speed_m_s * phase, spec)
    measured = circuit.measured_from_developed(developed, timing.sample_rate_hz) + bias_v
    if noise_v > 0.0:
        generator = rng if rng is not None else np.random.default_rng(0)
        measured = measured + generator.normal(0.0, noise_v, t.size)
    return SyntheticTrace(time_s=t, voltage_v=measured, entry_times_s=entries,
                          patch_duration_s=duration)
