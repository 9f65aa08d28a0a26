"""The report's printed chapter 8 numbers against its own equations."""

import numpy as np
import pytest

from piezo_analysis.report_chapter8 import REPORT_BK, check_report_equations

CHECKS = {(c.run.setup, c.run.slip_deg): c for c in check_report_equations()}


def test_floor_80_lb_numbers_follow_from_beta():
    c = CHECKS[("floor 80 lb", 4)]
    assert c.x_max_m == pytest.approx(0.0523, abs=1e-4)
    assert c.x_s_m == pytest.approx(0.0407, abs=1e-4)


def test_carpet_x_max_disagrees_with_beta_at_the_stated_patch_length():
    # beta = 11.3456 with 2a = 0.09 m gives x_max = 0.0716 m, printed 0.0740 m.
    c4 = CHECKS[("carpet 100 lb", 4)]
    assert c4.x_max_m == pytest.approx(0.0716, abs=1e-4)
    assert c4.run.x_max_m - c4.x_max_m > 0.002
    c8 = CHECKS[("carpet 100 lb", 8)]
    assert c8.x_max_m == pytest.approx(0.0613, abs=1e-4)
    # The printed x_max values are the cubic's root times 2a = 0.093-0.094 m.
    assert c4.run.x_max_m / (c4.x_max_m / 0.09) == pytest.approx(0.093, abs=5e-4)


def test_slip_map_reproduces_the_carpet_estimates_but_not_the_floor_ones():
    for slip in (4, 8, 12):
        c = CHECKS[("carpet 100 lb", slip)]
        assert c.slip_estimate_deg == pytest.approx(c.run.slip_estimate_deg, abs=0.1)
    floor = CHECKS[("floor 100 lb", 4)]
    assert floor.slip_estimate_deg == pytest.approx(6.23, abs=0.01)
    assert floor.slip_estimate_deg - floor.run.slip_estimate_deg > 1.3
    floor80 = CHECKS[("floor 80 lb", 4)]
    assert floor80.slip_estimate_deg == pytest.approx(5.03, abs=0.01)
    assert floor80.slip_estimate_deg - floor80.run.slip_estimate_deg > 0.7


def test_mu_from_the_equations_and_how_the_printed_mu_arise():
    assert CHECKS[("carpet 100 lb", 4)].mu_actual_slip == pytest.approx(1.0)
    assert CHECKS[("carpet 100 lb", 8)].mu_actual_slip == pytest.approx(1.110, abs=1e-3)
    assert CHECKS[("floor 100 lb", 4)].mu_actual_slip == pytest.approx(0.771, abs=1e-3)
    assert CHECKS[("floor 80 lb", 4)].mu_actual_slip == pytest.approx(0.440, abs=1e-3)
    # The printed mu follow from the printed bk with a = 0.09 m in 4 a^2 (and, for the
    # 80 lb "actual slip" value, 2a = 0.09 m instead of 0.085 m in x_s / 2a).
    def printed_formula(x_s, two_a, slip_deg, fz):
        theta = (1 - x_s / two_a) / np.tan(np.radians(slip_deg))
        return 4 * 0.09**2 * REPORT_BK / (3 * theta * fz)
    assert printed_formula(0.0565, 0.09, 8, 173.25) == pytest.approx(0.9, abs=5e-4)
    assert printed_formula(0.0565, 0.09, 7.76, 173.25) == pytest.approx(0.873, abs=5e-4)
    assert printed_formula(0.0660, 0.09, 4, 173.25) == pytest.approx(0.625, abs=5e-4)
    assert printed_formula(0.0660, 0.09, 4.83, 173.25) == pytest.approx(0.755, abs=5e-4)
    assert printed_formula(0.0407, 0.09, 4, 138.6) == pytest.approx(0.38, abs=5e-4)
    assert printed_formula(0.0407, 0.085, 4.27, 138.6) == pytest.approx(0.427, abs=5e-4)
    # ... which makes the reference run itself 0.81, not the assumed 1.
    assert printed_formula(0.0715, 0.09, 4, 173.25) == pytest.approx(0.81, abs=5e-3)


def test_sliding_runs_are_those_with_beta_below_one():
    for c in CHECKS.values():
        assert (c.run.beta < 1.0) == c.run.whole_patch_sliding
        assert np.isnan(c.x_s_m) == c.run.whole_patch_sliding
