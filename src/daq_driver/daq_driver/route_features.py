"""Features fixed to the road, evaluated at the wheel's position (vectorised).

Friction coefficient of the surface segments with gradual transitions (§2.3.2), path
curvature of curves with clothoid transitions (§2.2), and the slope of bumps.
"""

from __future__ import annotations

from collections.abc import Sequence
import itertools

import numpy as np

from daq_driver.scenario_model import Bump, Curve, SurfaceSegment


def surface_mu(position_m: np.ndarray, segments: Sequence[SurfaceSegment]) -> np.ndarray:
    """True friction coefficient: plateaus joined by linear blends over ``transition_m``."""
    xs = [0.0]
    mus = [segments[0].mu]
    for prev, seg in itertools.pairwise(segments):
        if seg.transition_m > 0:
            xs.append(seg.start_m)
            mus.append(prev.mu)
            xs.append(seg.start_m + seg.transition_m)
        else:
            # abrupt change: a blend over a millimetre keeps np.interp's x increasing
            xs.append(seg.start_m - 1e-3)
            mus.append(prev.mu)
            xs.append(seg.start_m)
        mus.append(seg.mu)
    return np.interp(position_m, xs, mus)


def _occurrence_offset(
    position_m: np.ndarray, start_m: float, every_m: float | None, count: int | None
) -> np.ndarray:
    """Distance into the active occurrence of a (possibly repeating) road feature."""
    s = position_m - start_m
    if every_m is None:
        return s
    k = np.floor(s / every_m)
    if count is not None:
        k = np.minimum(k, count - 1)
    return s - np.maximum(k, 0.0) * every_m


def curve_curvature(position_m: np.ndarray, curves: Sequence[Curve]) -> np.ndarray:
    """Signed path curvature (1/m): trapezoid in distance (clothoid in, arc, clothoid out)."""
    kappa = np.zeros_like(position_m)
    for curve in curves:
        s = _occurrence_offset(position_m, curve.start_m, curve.repeat_every_m, curve.count)
        t = curve.transition_m
        if t > 0:
            shape = np.clip(np.minimum(s, curve.extent_m - s) / t, 0.0, 1.0)
        else:
            shape = ((s >= 0) & (s < curve.length_m)).astype(float)
        kappa += shape / curve.radius_m
    return kappa


def bump_slope(position_m: np.ndarray, bumps: Sequence[Bump]) -> np.ndarray:
    """dz/dx of raised-cosine bumps z = h/2 (1 - cos(2 pi s / L)) for 0 <= s < L."""
    slope = np.zeros_like(position_m)
    for bump in bumps:
        s = _occurrence_offset(position_m, bump.start_m, bump.repeat_every_m, bump.count)
        inside = (s >= 0) & (s < bump.length_m)
        w = 2.0 * np.pi / bump.length_m
        slope += np.where(inside, 0.5 * bump.height_m * w * np.sin(w * s), 0.0)
    return slope
