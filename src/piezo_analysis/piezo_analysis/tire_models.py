"""Contact-patch pressure and lateral deflection profiles of the tyre models (report chapter 5).

Coordinates: x runs along the contact patch from the leading edge (x = 0, where a tread
element enters) to the trailing edge (x = 2a). Every profile is zero outside [0, 2a].
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _inside(x: NDArray[np.float64], two_a: float) -> NDArray[np.bool_]:
    return (x >= 0.0) & (x <= two_a)


def uniform_pressure(fz: float, two_a: float, half_width: float) -> float:
    """Uniform contact pressure p = F_z / ((2a)(2b)) in Pa, eq. 5.1."""
    return fz / (two_a * 2.0 * half_width)


def parabolic_pressure(
    x: ArrayLike, two_a: float, fz: float, half_width: float, skew: float = 0.0
) -> NDArray[np.float64]:
    """Parabolic contact pressure p(x) in Pa, eq. 5.7-5.9, optionally skewed.

    p(x) = 3 F_z / (8ab) * [1 - (a - x)^2 / a^2], eq. 5.9. With skew s (|s| <= 1) the
    parabola is weighted by 1 + s (1 - x/a), which moves the peak towards the leading edge
    for s > 0 as in the measured distribution of section 7.3.1 (Fig. 7.7); the weight is odd
    about x = a, so the load integral 2b * int p dx stays F_z for any s.
    """
    if abs(skew) > 1.0:
        raise ValueError(f"pressure skew must be within [-1, 1], got {skew}")
    x = np.asarray(x, dtype=float)
    a = two_a / 2.0
    p0 = 3.0 * fz / (8.0 * a * half_width)
    shape = (1.0 - (a - x) ** 2 / a**2) * (1.0 + skew * (1.0 - x / a))
    return np.where(_inside(x, two_a), p0 * shape, 0.0)


def uniform_brush_max_deflection(mu: float, fz: float, lateral_stiffness: float,
                                 two_a: float) -> float:
    """Largest deflection without sliding d_max = mu F_z / (c (2a)), eq. 5.3 (printed 3.3).

    lateral_stiffness is c, the lateral stiffness per unit length in N/m^2.
    """
    return mu * fz / (lateral_stiffness * two_a)


def uniform_brush_deflection(
    x: ArrayLike, two_a: float, slip_rad: float, max_deflection: float
) -> NDArray[np.float64]:
    """Brush model under uniform pressure, eq. 5.2-5.5: d = min(S x, d_max), S = tan(alpha).

    Sliding starts at x_s = d_max / S (eq. 5.5); the deflection stays at d_max up to 2a.
    """
    x = np.asarray(x, dtype=float)
    d = np.minimum(np.tan(slip_rad) * x, max_deflection)
    return np.where(_inside(x, two_a), d, 0.0)


def sliding_parameter_theta(two_a: float, bk: float, mu: float, fz: float) -> float:
    """theta = 4 a^2 b k / (3 mu F_z), defined after eq. 5.11 and with eq. 5.24 (dimensionless).

    bk is the product of the tyre half-width b [m] and the tread stiffness k [N/m^3].
    """
    a = two_a / 2.0
    return 4.0 * a**2 * bk / (3.0 * mu * fz)


def sliding_start(two_a: float, theta: float, slip_rad: float) -> float:
    """Point of initiation of sliding x_s = 2a (1 - theta S), eq. 5.16 and 5.24.

    The raw value is returned: x_s <= 0 means the whole contact patch slides.
    """
    return two_a * (1.0 - theta * np.tan(slip_rad))


def parabolic_brush_deflection(
    x: ArrayLike, two_a: float, slip_rad: float, theta: float, pressure_skew: float = 0.0
) -> NDArray[np.float64]:
    """Brush model under parabolic pressure, eq. 5.10-5.16.

    Static region d = S x; sliding region k d = mu p(x) (eq. 5.10), i.e.
    d_sliding = x (2a - x) / (2a theta) (eq. 5.12), weighted by the skew of
    parabolic_pressure when pressure_skew is not zero. The element sticks until the
    static deflection reaches the sliding curve, so d = min(S x, d_sliding).
    """
    x = np.asarray(x, dtype=float)
    a = two_a / 2.0
    sliding = x * (two_a - x) / (two_a * theta) * (1.0 + pressure_skew * (1.0 - x / a))
    d = np.minimum(np.tan(slip_rad) * x, sliding)
    return np.where(_inside(x, two_a), d, 0.0)


def beam_parabola_coefficients(
    two_a: float, x_s: float, slip_rad: float
) -> tuple[float, float, float]:
    """Coefficients (a1, a2, a3) of the sliding-region parabola y2, eq. 5.18-5.21."""
    s = np.tan(slip_rad)
    denominator = (x_s - two_a) ** 2
    a1 = -s * two_a / denominator
    a2 = (x_s**2 + two_a**2) * s / denominator
    a3 = -s * two_a * x_s**2 / denominator
    return float(a1), float(a2), float(a3)


def beam_deflection(
    x: ArrayLike, two_a: float, slip_rad: float, x_s: float, sliding_skew: float = 0.0
) -> NDArray[np.float64]:
    """Simplified beam-on-elastic-foundation deflection (Fig. 5.7), eq. 5.17-5.21.

    y1 = tan(alpha) x for x < x_s (eq. 5.17) and the parabola y2 of eq. 5.18-5.21 from x_s
    to 2a, with continuous value and slope at x_s. For x_s <= 0 (the whole patch slides,
    eq. 5.24) the x_s -> 0 limit tan(alpha) x (2a - x) / (2a) is used, weighted by
    (1 + s (1 - x/a)) / (1 + s) with s = sliding_skew: the leading-edge slope stays
    tan(alpha) and, for s > 0, the peak moves ahead of x = a, as the measured pressure
    distribution of section 7.3.1 does. sliding_skew has no effect when x_s > 0.
    """
    x = np.asarray(x, dtype=float)
    if x_s >= two_a:
        raise ValueError(f"x_s = {x_s} must be below the patch length 2a = {two_a}")
    s = np.tan(slip_rad)
    if x_s <= 0.0:
        a = two_a / 2.0
        weight = (1.0 + sliding_skew * (1.0 - x / a)) / (1.0 + sliding_skew)
        y = s * x * (two_a - x) / two_a * weight
    else:
        a1, a2, a3 = beam_parabola_coefficients(two_a, x_s, slip_rad)
        y = np.where(x < x_s, s * x, a1 * x**2 + a2 * x + a3)
    return np.where(_inside(x, two_a), y, 0.0)


def beam_peak_position(two_a: float, x_s: float) -> float:
    """Position of the peak deflection x_max = (x_s^2 + (2a)^2) / (2 (2a)), after eq. 5.21."""
    return (x_s**2 + two_a**2) / (2.0 * two_a)


def beam_sliding_start_from_peak(two_a: float, x_max: float) -> float:
    """x_s = sqrt(2 (2a) x_max - (2a)^2), eq. 5.22 (= eq. 7.13).

    Returns NaN when x_max < a: the beam model then has no static region.
    """
    radicand = 2.0 * two_a * x_max - two_a**2
    return float(np.sqrt(radicand)) if radicand >= 0.0 else float("nan")
