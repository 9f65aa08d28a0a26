"""Lateral deflection fit function g(x) and its peak (report sections 7.3.2 and 7.4).

g(x) = (2a) alpha / sin(atan(-beta)) * sin(atan(x / 2a)) * sin(atan(beta (x / 2a - 1)))
(eq. 7.5). Its slope at x = 0 is alpha (eq. 7.9), and beta fixes the position of its peak
through the cubic of eq. 7.12.

Fitting method: g is linear in alpha, so for a fixed beta the best alpha has the closed
form alpha = <h, r> / <h, h> with h = g(x; alpha = 1, beta) (variable projection). What
remains is a one-dimensional bounded search over beta: a log-spaced grid finds the basin,
and a bounded Brent search (scipy.optimize.minimize_scalar) refines it. Unlike the
report's Nelder-Mead (Matlab fminsearch) over (alpha, beta) this needs no starting point,
cannot stall on the alpha-beta ridge and keeps beta inside explicit bounds; beta at its
lower bound is the report's "beta << 1" case (e.g. beta = 2.97e-6 in section 8.1).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, minimize_scalar

from piezo_analysis.tire_models import beam_sliding_start_from_peak

DEFAULT_BETA_BOUNDS = (1.0e-6, 1.0e3)
"""Search interval of beta; 1e-6 keeps sin(atan(-beta)) well away from zero."""

_GRID_POINTS = 161


def lateral_fit_function(x: ArrayLike, two_a: float, alpha: float,
                         beta: float) -> NDArray[np.float64]:
    """g(x) of eq. 7.5 (= eq. 7.6); alpha is the slope at x = 0 (eq. 7.9)."""
    u = np.asarray(x, dtype=float) / two_a
    scale = two_a * alpha / np.sin(np.arctan(-beta))
    return scale * np.sin(np.arctan(u)) * np.sin(np.arctan(beta * (u - 1.0)))


def peak_fraction(beta: float) -> float:
    """Root y = x_max / 2a in (0, 1) of the cubic of eq. 7.12.

    (beta^2 + 1) y^3 - 3 beta^2 y^2 + (3 beta^2 + 2) y - (beta^2 + 1) = 0. The cubic is
    increasing (its derivative has a negative discriminant) and changes sign on (0, 1),
    so the root is unique. beta = 1 gives y = 1/2, the centre of the patch.
    """
    b2 = beta * beta

    def cubic(y: float) -> float:
        return ((b2 + 1.0) * y - 3.0 * b2) * y * y + (3.0 * b2 + 2.0) * y - (b2 + 1.0)

    return float(brentq(cubic, 0.0, 1.0, xtol=1e-15, rtol=1e-15))


def peak_position(beta: float, two_a: float) -> float:
    """x_max of g, eq. 7.12 solved for x = y (2a)."""
    return peak_fraction(beta) * two_a


def sliding_start_from_beta(beta: float, two_a: float) -> float:
    """x_s from the peak of g: eq. 7.12 then eq. 7.13 (NaN when beta < 1)."""
    return beam_sliding_start_from_peak(two_a, peak_position(beta, two_a))


@dataclass(frozen=True)
class LateralFit:
    """Least-squares fit of g (eq. 7.5) to a lateral voltage profile."""

    alpha: float
    """Slope of the fitted profile at x = 0 in the data's units per metre (eq. 7.9)."""
    beta: float
    """Peak-position parameter of eq. 7.5."""
    rms_residual: float
    """Root mean square of data - g over the fitted samples."""


def fit_lateral_profile(
    x: ArrayLike,
    lateral: ArrayLike,
    two_a: float,
    beta_bounds: tuple[float, float] = DEFAULT_BETA_BOUNDS,
) -> LateralFit:
    """Least-squares fit of alpha and beta of eq. 7.5 to lateral = V_S - f(x) (section 7.3).

    Variable projection over alpha, bounded grid plus Brent search over log(beta); see the
    module docstring. x and lateral must be finite arrays of equal length.
    """
    x = np.asarray(x, dtype=float)
    r = np.asarray(lateral, dtype=float)
    energy = float(r @ r)

    def projected(log_beta: float) -> tuple[float, float]:
        h = lateral_fit_function(x, two_a, 1.0, 10.0**log_beta)
        hh = float(h @ h)
        hr = float(h @ r)
        alpha = hr / hh if hh > 0.0 else 0.0
        return alpha, energy - alpha * hr

    lo, hi = np.log10(beta_bounds[0]), np.log10(beta_bounds[1])
    grid = np.linspace(lo, hi, _GRID_POINTS)
    sse = np.array([projected(g)[1] for g in grid])
    best = int(np.argmin(sse))
    left, right = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    refined = minimize_scalar(lambda g: projected(g)[1], bounds=(left, right),
                              method="bounded", options={"xatol": 1e-10})
    log_beta = float(refined.x) if refined.fun <= sse[best] else float(grid[best])
    alpha, residual_sse = projected(log_beta)
    rms = float(np.sqrt(max(residual_sse, 0.0) / max(x.size, 1)))
    return LateralFit(alpha=alpha, beta=10.0**log_beta, rms_residual=rms)
