"""Piezo film with load resistor and external capacitor (report eq. 4.8-4.11 and 7.1-7.3).

G(s) = V_L / V_S = s R_L C_0 / (1 + s R_L (C_0 + C_E)) (eq. 4.9 = eq. 7.2) and its inverse
G^-1(s) = (C_0 + C_E) / C_0 + 1 / (s R_L C_0) (eq. 7.3). Both are discretised with the
bilinear (trapezoidal) transform, so applying one after the other reproduces the input
exactly (up to rounding) from rest.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid
from scipy.signal import bilinear, lfilter


@dataclass(frozen=True)
class PiezoCircuit:
    """Component values of the measurement circuit; defaults are those of section 7.1."""

    c0_f: float = 2.6e-9
    """Capacitance of the piezo film C_0 [F]."""
    ce_f: float = 22e-9
    """External capacitance C_E [F]."""
    rl_ohm: float = 22e6
    """Load resistance R_L [ohm]."""

    def __post_init__(self) -> None:
        if min(self.c0_f, self.rl_ohm) <= 0.0 or self.ce_f < 0.0:
            raise ValueError(f"circuit components must be positive: {self}")

    @property
    def time_constant_s(self) -> float:
        """tau = R_L (C_0 + C_E), eq. 4.10."""
        return self.rl_ohm * (self.c0_f + self.ce_f)

    @property
    def cutoff_hz(self) -> float:
        """Cut-off frequency 1 / (2 pi R_L (C_0 + C_E)), eq. 4.11."""
        return 1.0 / (2.0 * np.pi * self.time_constant_s)

    @property
    def proportional_gain(self) -> float:
        """(C_0 + C_E) / C_0, the constant term of G^-1 in eq. 7.3."""
        return (self.c0_f + self.ce_f) / self.c0_f

    @property
    def integral_gain_per_s(self) -> float:
        """1 / (R_L C_0), the integrator gain of G^-1 in eq. 7.3."""
        return 1.0 / (self.rl_ohm * self.c0_f)

    def measured_from_developed(self, developed_v: ArrayLike,
                                sample_rate_hz: float) -> NDArray[np.float64]:
        """V_L = G V_S (eq. 4.9), bilinear discretisation, starting from rest."""
        numerator = [self.rl_ohm * self.c0_f, 0.0]
        denominator = [self.time_constant_s, 1.0]
        b, a = bilinear(numerator, denominator, fs=sample_rate_hz)
        return lfilter(b, a, np.asarray(developed_v, dtype=float))

    def developed_over_patch(self, time_s: ArrayLike,
                             measured_v: ArrayLike) -> NDArray[np.float64]:
        """V_S = G^-1 V_L over one contact patch (eq. 7.1 and 7.3).

        V_S(t) - V_S(t_1) = k (V_L(t) - V_L(t_1)) + (1 / R_L C_0) int_{t_1}^t V_L dt'
        (trapezoidal integral). The integration constant and the unknown DC bias of V_L
        (which the integrator turns into a ramp) are fixed by V_S(t_1) = V_S(t_2) = 0:
        outside the patch there is no stimulus (eq. 5.9 and 5.17-5.21 vanish at both
        ends). The first and last samples are t_1 and t_2.
        """
        t = np.asarray(time_s, dtype=float)
        v = np.asarray(measured_v, dtype=float)
        raw = (self.proportional_gain * (v - v[0])
               + self.integral_gain_per_s * cumulative_trapezoid(v, t, initial=0.0))
        span = t[-1] - t[0]
        return raw - raw[-1] * (t - t[0]) / span
