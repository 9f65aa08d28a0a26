"""Values printed in chapter 8 of the report, and the same quantities recomputed from its
equations (sections 8.1-8.4, Table 8.2).

The recomputation takes the printed alpha and beta of each run and applies eq. 7.12, 7.13,
the slip map of section 8.1 and eq. 5.24 with bk recomputed from the carpet 4 deg run.
"""

from dataclasses import dataclass

import numpy as np

from piezo_analysis.friction_estimation import SlipMap, calibrate_bk, estimate_mu
from piezo_analysis.lateral_profile import peak_position, sliding_start_from_beta

REPORT_BK = 38234.26
"""bk printed in section 8.1 [N/m^2]."""

REPORT_FZ_N = {100: 173.25, 80: 138.6}
"""Vertical forces printed in chapter 8 for the 100 lb and 80 lb weights [N]."""

REPORT_REFERENCE_X_S_M = 0.0715
"""x_s of the carpet 4 deg run, used for the bk calibration of section 8.1 [m]."""

REPORT_REFERENCE_MU = 1.0
"""mu assumed for the carpet (section 8.1)."""


@dataclass(frozen=True)
class ReportRun:
    """One run of Table 8.1 with the numbers the report prints for it (None: not given)."""

    surface: str
    weight_lb: int
    slip_deg: float
    contact_length_m: float
    """Stated patch length ("about 0.09 m", "about 0.85 m" read as 0.085 m); the floor at
    100 lb has none stated and uses 0.09 m, as the report's mu values do."""
    alpha: float
    beta: float
    x_max_m: float | None
    x_s_m: float | None
    slip_estimate_deg: float | None
    mu_estimated_slip: float | None
    mu_actual_slip: float | None
    whole_patch_sliding: bool

    @property
    def setup(self) -> str:
        return f"{self.surface} {self.weight_lb} lb"


REPORT_RUNS: tuple[ReportRun, ...] = (
    ReportRun("carpet", 100, 4, 0.09, -60.4243, 11.3456, 0.0740, 0.0715, 4.4, 1.0, 1.0, False),
    ReportRun("carpet", 100, 8, 0.09, -84.3996, 4.5873, 0.0639, 0.0565, 7.76, 0.873, 0.9,
              False),
    ReportRun("carpet", 100, 12, 0.09, -119.37, 2.9731e-6, None, None, 12.8, None, None, True),
    ReportRun("floor", 100, 4, 0.09, -73.0574, 14.7835, 0.0676, 0.0660, 4.83, 0.755, 0.625,
              False),
    ReportRun("floor", 100, 8, 0.09, -119.9513, 8.1888e-7, None, None, None, None, None, True),
    ReportRun("floor", 100, 12, 0.09, -103.4426, 2.7639e-7, None, None, None, None, None, True),
    ReportRun("floor", 80, 4, 0.085, 64.4914, 2.8446, 0.0523, 0.0407, 4.27, 0.427, 0.38, False),
    ReportRun("floor", 80, 8, 0.085, 208.2912, 2.5943e-7, None, None, None, None, None, True),
    ReportRun("floor", 80, 12, 0.085, 257.5546, 0.1967, None, None, None, None, None, True),
)


@dataclass(frozen=True)
class EquationCheck:
    """A run's printed alpha and beta pushed through the report's equations."""

    run: ReportRun
    x_max_m: float
    x_s_m: float
    slip_estimate_deg: float
    """From the slip map of section 8.1 with the default constants."""
    mu_estimated_slip: float
    """mu with slip_estimate_deg."""
    mu_printed_slip: float
    """mu with the report's printed slip estimate."""
    mu_actual_slip: float


def report_bk_from_equations(fz_n: float = REPORT_FZ_N[100]) -> float:
    """bk of section 8.1 from its stated inputs: x_s = 0.0715 m, 2a = 0.09 m, 4 deg, mu = 1."""
    return calibrate_bk(REPORT_REFERENCE_X_S_M, 0.09, float(np.radians(4.0)), fz_n,
                        REPORT_REFERENCE_MU)


def _mu_unless_sliding(run: ReportRun, x_s: float, slip_deg: float | None, fz: float,
                       bk: float) -> float:
    if run.beta < 1.0 or slip_deg is None:
        return float("nan")
    return estimate_mu(x_s, run.contact_length_m, float(np.radians(slip_deg)), fz, bk)


def check_report_equations() -> list[EquationCheck]:
    """Recompute x_max, x_s, slip and mu of every run from its printed alpha and beta.

    mu uses the printed x_s where there is one (as the report does), the printed F_z and
    bk from report_bk_from_equations. F_z from eq. 6.1 instead would change no mu: bk
    scales with the reference F_z, and the 100 lb / 80 lb ratio is 1.25 either way.
    """
    slip_map = SlipMap()
    bk = report_bk_from_equations()
    checks = []
    for run in REPORT_RUNS:
        fz = REPORT_FZ_N[run.weight_lb]
        two_a = run.contact_length_m
        x_s = sliding_start_from_beta(run.beta, two_a)
        x_s_for_mu = run.x_s_m if run.x_s_m is not None else x_s
        slip = slip_map.slip_deg(run.alpha)
        checks.append(EquationCheck(
            run=run, x_max_m=peak_position(run.beta, two_a), x_s_m=x_s,
            slip_estimate_deg=slip,
            mu_estimated_slip=_mu_unless_sliding(run, x_s_for_mu, slip, fz, bk),
            mu_printed_slip=_mu_unless_sliding(run, x_s_for_mu, run.slip_estimate_deg, fz, bk),
            mu_actual_slip=_mu_unless_sliding(run, x_s_for_mu, run.slip_deg, fz, bk)))
    return checks
