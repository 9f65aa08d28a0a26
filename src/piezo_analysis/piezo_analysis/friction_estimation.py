"""Slip angle from alpha and friction coefficient from x_s (report sections 5.2.2, 5.3, 8.1).

Slip angle: the empirical linear map of section 8.1, slip [deg] = -a alpha - b with
alpha [V/m], a = 0.14 deg/(V/m) and b = 4 deg. The report calibrated it on the carpet runs,
where alpha < 0; SlipMap uses a |alpha| - b, which is the report's formula there and gives
the mirrored map for setups in which vertical and lateral stresses add (alpha > 0,
section 8.3), where the literal formula would return a negative angle.

Friction: x_s = 2a (1 - theta S) with theta = 4 a^2 b k / (3 mu F_z) and S = tan(slip)
(eq. 5.16 and 5.24), solved either for bk on a reference run of known mu (section 8.1
assumes mu = 1 on carpet) or for mu once bk is known.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from piezo_analysis.errors import CalibrationError
from piezo_analysis.tire_models import sliding_parameter_theta


@dataclass(frozen=True)
class SlipMap:
    """slip [deg] = a |alpha| - b (section 8.1); defaults are the report's constants."""

    a_deg_per_v_per_m: float = 0.14
    b_deg: float = 4.0

    def slip_deg(self, alpha_v_per_m: float) -> float:
        """Slip angle in degrees for a fitted alpha in V/m."""
        return self.a_deg_per_v_per_m * abs(alpha_v_per_m) - self.b_deg


def calibrate_slip_map(alphas_v_per_m: Sequence[float],
                       slips_deg: Sequence[float]) -> SlipMap:
    """Least-squares SlipMap through reference runs of known slip (section 8.1).

    Needs at least two runs with different |alpha|; raises CalibrationError otherwise.
    """
    magnitude = np.abs(np.asarray(alphas_v_per_m, dtype=float))
    slips = np.asarray(slips_deg, dtype=float)
    if magnitude.shape != slips.shape or magnitude.size < 2:
        raise CalibrationError("the slip map needs at least two (alpha, slip) pairs")
    if not np.all(np.isfinite(magnitude)) or not np.all(np.isfinite(slips)):
        raise CalibrationError("slip map calibration data must be finite")
    if np.ptp(magnitude) == 0.0:
        raise CalibrationError("the slip map needs two different values of |alpha|")
    slope, intercept = np.polyfit(magnitude, slips, 1)
    return SlipMap(a_deg_per_v_per_m=float(slope), b_deg=float(-intercept))


def theta_from_sliding_start(sliding_start_m: float, contact_length_m: float,
                             slip_rad: float) -> float:
    """theta = (1 - x_s / 2a) / S, eq. 5.24 solved for theta."""
    return (1.0 - sliding_start_m / contact_length_m) / float(np.tan(slip_rad))


def calibrate_bk(sliding_start_m: float, contact_length_m: float, slip_rad: float,
                 fz_n: float, mu: float = 1.0) -> float:
    """bk [N/m^2] from a reference patch of known mu: eq. 5.24 solved for bk (section 8.1).

    theta = (1 - x_s / 2a) / S and bk = 3 mu F_z theta / (4 a^2), a = 2a / 2.
    Raises CalibrationError unless 0 <= x_s < 2a, S > 0, F_z > 0 and mu > 0.
    """
    s = float(np.tan(slip_rad))
    values = (sliding_start_m, contact_length_m, slip_rad, fz_n, mu)
    if not all(np.isfinite(values)):
        raise CalibrationError(f"bk calibration inputs must be finite: {values}")
    if not 0.0 <= sliding_start_m < contact_length_m:
        raise CalibrationError(
            f"x_s = {sliding_start_m} m must lie in [0, 2a = {contact_length_m} m)")
    if s <= 0.0 or fz_n <= 0.0 or mu <= 0.0:
        raise CalibrationError(f"slip, F_z and mu must be positive: {s}, {fz_n}, {mu}")
    theta = theta_from_sliding_start(sliding_start_m, contact_length_m, slip_rad)
    return theta / sliding_parameter_theta(contact_length_m, 1.0, mu, fz_n)


def estimate_mu(sliding_start_m: float, contact_length_m: float, slip_rad: float,
                fz_n: float, bk: float) -> float:
    """mu from eq. 5.24: mu = 4 a^2 bk / (3 theta F_z), theta = (1 - x_s / 2a) / S.

    Returns NaN where the equation has no positive solution (x_s outside [0, 2a),
    slip <= 0 or non-finite inputs).
    """
    s = float(np.tan(slip_rad))
    values = (sliding_start_m, contact_length_m, s, fz_n, bk)
    if not all(np.isfinite(values)) or s <= 0.0 or fz_n <= 0.0:
        return float("nan")
    if not 0.0 <= sliding_start_m < contact_length_m:
        return float("nan")
    theta = theta_from_sliding_start(sliding_start_m, contact_length_m, slip_rad)
    return sliding_parameter_theta(contact_length_m, bk, 1.0, fz_n) / theta
