"""Table 8.2 reproduced procedurally from synthetic traces of the Table 8.1 setups."""

import numpy as np
import pytest

from piezo_analysis.table_8_2_reproduction import reproduce_table_8_2
from piezo_analysis.vertical_load import pound_force_to_newtons, wheel_vertical_force_n


@pytest.fixture(scope="module")
def table():
    return reproduce_table_8_2(noise_v=0.002, seed=0, revolutions=4)


def test_every_run_is_analysed_with_f_z_from_eq_6_1(table):
    assert len(table.rows) == 9
    for row in table.rows:
        assert row.patches == 4
        assert row.fz_n == pytest.approx(
            wheel_vertical_force_n(pound_force_to_newtons(row.run.weight_lb)))
        assert row.contact_length_m == pytest.approx(
            table.tyre.contact_length_m[row.run.weight_lb], abs=1e-3)


def test_slip_within_half_a_degree_wherever_the_report_has_an_estimate(table):
    estimated = [row for row in table.rows if row.run.slip_estimate_deg is not None]
    assert len(estimated) == 5
    for row in estimated:
        assert abs(row.slip_estimate_deg - row.run.slip_deg) < 0.5, row.run


def test_sliding_flagged_exactly_where_the_report_flags_it(table):
    for row in table.rows:
        assert row.whole_patch_sliding == row.run.whole_patch_sliding, row.run
        assert np.isnan(row.mu_actual_slip) == row.run.whole_patch_sliding
        assert (row.beta < 1.0) == row.run.whole_patch_sliding


def test_mu_reference_is_one_and_floor_mu_is_below_carpet(table):
    rows = {(r.run.setup, r.run.slip_deg): r for r in table.rows}
    assert rows[("carpet 100 lb", 4)].mu_actual_slip == pytest.approx(1.0, abs=1e-12)
    for key in (("floor 100 lb", 4), ("floor 80 lb", 4)):
        row = rows[key]
        # The brush-model tyre against the beam-model analysis biases mu upwards.
        assert row.true_mu <= row.mu_actual_slip < row.true_mu + 0.15
        assert row.mu_actual_slip < rows[("carpet 100 lb", 8)].mu_actual_slip


def test_same_direction_setup_has_positive_alpha(table):
    for row in table.rows:
        assert np.sign(row.alpha_v_per_m) == np.sign(row.run.alpha)
