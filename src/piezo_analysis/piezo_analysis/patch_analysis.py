"""Slip angle and friction from a piezo voltage trace, one result per contact patch.

Chain (report chapters 7-8): contact-patch interval (section 7.1, patch_extraction) ->
developed voltage V_S = G^-1 V_L (eq. 7.1-7.3, piezo_circuit) -> position x = v (t - t_1),
patch length 2a = v (t_2 - t_1) -> V_S - f(x) with the zero-slip profile f (section 7.3.1)
-> least-squares g(x) of eq. 7.5 for alpha and beta -> x_max (eq. 7.12), x_s (eq. 7.13),
slip angle (linear map, section 8.1) and mu (eq. 5.24).
"""

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezo_analysis.errors import ReferenceProfileError
from piezo_analysis.friction_estimation import SlipMap, estimate_mu
from piezo_analysis.lateral_profile import (
    DEFAULT_BETA_BOUNDS,
    fit_lateral_profile,
    lateral_fit_function,
    peak_position,
    sliding_start_from_beta,
)
from piezo_analysis.patch_extraction import (
    ExtractionParams,
    PatchInterval,
    find_contact_patches,
    validate_trace,
)
from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.vertical_profile import (
    DEFAULT_ORDER,
    ProfileSamples,
    ZeroSlipProfile,
    fit_zero_slip_profile,
)

REPORT_SPEED_M_S = 0.375
"""Speed of the scooter in all experiments of chapter 8."""


class PatchStatus(StrEnum):
    """Outcome of the analysis of one contact patch."""

    OK = "ok"
    NO_CONTACT_PATCH = "no_contact_patch"
    FIT_FAILED = "fit_failed"


@dataclass(frozen=True)
class SignalParams:
    """How voltage samples become developed voltage against position."""

    speed_m_s: float = REPORT_SPEED_M_S
    """Ground speed of the wheel; x = speed (t - t_1)."""
    circuit: PiezoCircuit = field(default_factory=PiezoCircuit)
    extraction: ExtractionParams = field(default_factory=ExtractionParams)


@dataclass(frozen=True)
class AnalysisParams:
    """Everything analyze_trace needs besides the samples."""

    zero_slip: ZeroSlipProfile
    """f(x) fitted on a zero-slip run of the same setup (fit_reference_profile)."""
    fz_n: float
    """Vertical force on the wheel [N] (eq. 6.1 for the report's rig)."""
    signal: SignalParams = field(default_factory=SignalParams)
    slip_map: SlipMap = field(default_factory=SlipMap)
    bk_n_per_m2: float | None = None
    """bk of eq. 5.24 from calibrate_bk; None leaves mu undetermined."""
    beta_bounds: tuple[float, float] = DEFAULT_BETA_BOUNDS
    max_relative_residual: float = 0.05
    """Fits whose RMS residual exceeds this fraction of max |V_S| count as failed."""
    min_patch_samples: int = 2 * DEFAULT_ORDER + 4


@dataclass(frozen=True)
class PatchCurves:
    """Curves of one analysed patch, for plots in the style of Fig. 8.3."""

    x_m: NDArray[np.float64]
    developed_v: NDArray[np.float64]
    vertical_v: NDArray[np.float64]
    fitted_v: NDArray[np.float64]


@dataclass(frozen=True)
class PatchResult:
    """Slip angle, friction and fit of one contact patch; NaN where not determined."""

    status: PatchStatus
    message: str
    start_s: float = float("nan")
    end_s: float = float("nan")
    contact_length_m: float = float("nan")
    alpha_v_per_m: float = float("nan")
    beta: float = float("nan")
    x_max_m: float = float("nan")
    sliding_start_m: float = float("nan")
    slip_angle_deg: float = float("nan")
    slip_angle_rad: float = float("nan")
    mu: float = float("nan")
    whole_patch_sliding: bool = False
    fit_residual_v: float = float("nan")
    curves: PatchCurves | None = None


@dataclass(frozen=True)
class DevelopedPatch:
    """One contact patch as developed voltage against position (NaN if samples were bad)."""

    interval: PatchInterval
    samples: ProfileSamples
    finite: bool


def developed_patches(time_s: ArrayLike, voltage_v: ArrayLike,
                      signal: SignalParams) -> tuple[list[DevelopedPatch], str]:
    """Contact patches of a trace with their developed voltage (sections 7.1 and eq. 7.3).

    Returns the patches and the message of the patch search (why none, or what was dropped).
    """
    t, v = validate_trace(time_s, voltage_v)
    search = find_contact_patches(t, v, signal.extraction)
    patches = []
    for interval in search.intervals:
        tp = t[interval.start_index: interval.end_index + 1]
        vp = v[interval.start_index: interval.end_index + 1]
        finite = bool(np.all(np.isfinite(vp)))
        developed = (signal.circuit.developed_over_patch(tp, vp) if finite
                     else np.full(tp.size, np.nan))
        samples = ProfileSamples(x_m=signal.speed_m_s * (tp - tp[0]), developed_v=developed,
                                 contact_length_m=signal.speed_m_s * (tp[-1] - tp[0]))
        patches.append(DevelopedPatch(interval=interval, samples=samples, finite=finite))
    return patches, search.message


def fit_reference_profile(time_s: ArrayLike, voltage_v: ArrayLike,
                          signal: SignalParams | None = None,
                          order: int = DEFAULT_ORDER) -> ZeroSlipProfile:
    """f(x) of section 7.3.1 from every complete patch of a zero-slip trace.

    Raises ReferenceProfileError when the trace has no usable patch.
    """
    patches, message = developed_patches(time_s, voltage_v, signal or SignalParams())
    usable = [p.samples for p in patches if p.finite]
    if not usable:
        raise ReferenceProfileError(f"zero-slip trace has no usable contact patch: {message}")
    return fit_zero_slip_profile(usable, order)


def _failed(interval: PatchInterval, length: float, message: str,
            residual: float = float("nan")) -> PatchResult:
    return PatchResult(status=PatchStatus.FIT_FAILED, message=message,
                       start_s=interval.start_s, end_s=interval.end_s, contact_length_m=length,
                       fit_residual_v=residual)


def analyze_patch(patch: DevelopedPatch, params: AnalysisParams) -> PatchResult:
    """Fit f(x) + g(x) (section 7.3) to one patch and derive slip angle, x_s and mu."""
    interval, samples = patch.interval, patch.samples
    two_a = samples.contact_length_m
    if not patch.finite:
        return _failed(interval, two_a, "non-finite voltage samples in the contact patch")
    if samples.x_m.size < params.min_patch_samples:
        return _failed(interval, two_a, f"{samples.x_m.size} samples in the patch, "
                                        f"{params.min_patch_samples} needed")
    vertical = params.zero_slip(samples.x_m, two_a)
    fit = fit_lateral_profile(samples.x_m, samples.developed_v - vertical, two_a,
                              params.beta_bounds)
    fitted = vertical + lateral_fit_function(samples.x_m, two_a, fit.alpha, fit.beta)
    scale = float(np.max(np.abs(samples.developed_v)))
    if not (np.isfinite(fit.alpha) and np.isfinite(fit.rms_residual)):
        return _failed(interval, two_a, "least-squares fit of eq. 7.5 is not finite")
    if fit.rms_residual > params.max_relative_residual * scale:
        return _failed(interval, two_a,
                       f"fit residual {fit.rms_residual:.3g} V exceeds "
                       f"{params.max_relative_residual:g} x max |V_S| = {scale:.3g} V",
                       fit.rms_residual)
    slip_deg = params.slip_map.slip_deg(fit.alpha)
    slip_rad = float(np.radians(slip_deg))
    sliding = fit.beta < 1.0
    x_s = sliding_start_from_beta(fit.beta, two_a)
    if sliding:
        mu, message = float("nan"), "beta < 1: sliding along the whole contact patch, mu unknown"
    elif params.bk_n_per_m2 is None:
        mu, message = float("nan"), "no bk calibration, mu not estimated"
    else:
        mu = estimate_mu(x_s, two_a, slip_rad, params.fz_n, params.bk_n_per_m2)
        message = "" if np.isfinite(mu) else "eq. 5.24 has no positive mu for this patch"
    return PatchResult(
        status=PatchStatus.OK, message=message, start_s=interval.start_s,
        end_s=interval.end_s, contact_length_m=two_a, alpha_v_per_m=fit.alpha,
        beta=fit.beta, x_max_m=peak_position(fit.beta, two_a), sliding_start_m=x_s,
        slip_angle_deg=slip_deg, slip_angle_rad=slip_rad, mu=mu, whole_patch_sliding=sliding,
        fit_residual_v=fit.rms_residual,
        curves=PatchCurves(x_m=samples.x_m, developed_v=samples.developed_v,
                           vertical_v=vertical, fitted_v=fitted))


def analyze_trace(time_s: ArrayLike, voltage_v: ArrayLike,
                  params: AnalysisParams) -> list[PatchResult]:
    """Analyse every contact patch of a trace; one PatchResult per patch.

    A trace without a complete patch (flat, pure noise, truncated, too short) gives a single
    result with status NO_CONTACT_PATCH; content never raises. Only arrays of different
    shapes raise (TraceFormatError).
    """
    patches, message = developed_patches(time_s, voltage_v, params.signal)
    if not patches:
        return [PatchResult(status=PatchStatus.NO_CONTACT_PATCH, message=message)]
    return [analyze_patch(p, params) for p in patches]
