"""Table 8.2: the report's values, the same runs recomputed from its equations, and the
runs reproduced from synthetic traces.

Usage: python bench/table_8_2.py [noise_v] [seed]   (run from the package root)
"""

import sys

import numpy as np

from piezo_analysis.report_chapter8 import (
    REPORT_BK,
    check_report_equations,
    report_bk_from_equations,
)
from piezo_analysis.table_8_2_reproduction import reproduce_table_8_2


def _f(value: float | None, digits: int = 2) -> str:
    if value is None or not np.isfinite(value):
        return "-"
    return f"{value:.{digits}f}"


def main(noise_v: float = 0.002, seed: int = 0) -> None:
    print("1. Printed alpha, beta of each run through the report's equations "
          "(slip map 0.14 |alpha| - 4)")
    print(f"   bk printed {REPORT_BK:.2f}, from the stated inputs "
          f"{report_bk_from_equations():.2f} N/m^2")
    print(f"{'run':>16} {'x_max rep/eq':>14} {'x_s rep/eq':>14} {'slip rep/eq':>12} "
          f"{'mu(est) rep/eq':>15} {'mu(act) rep/eq':>15}")
    for c in check_report_equations():
        r = c.run
        print(f"{r.setup:>13} {r.slip_deg:2.0f} {_f(r.x_max_m, 4):>7}/{_f(c.x_max_m, 4):<6} "
              f"{_f(r.x_s_m, 4):>7}/{_f(c.x_s_m, 4):<6} "
              f"{_f(r.slip_estimate_deg):>5}/{_f(c.slip_estimate_deg):<6} "
              f"{_f(r.mu_estimated_slip, 3):>7}/{_f(c.mu_estimated_slip, 3):<7} "
              f"{_f(r.mu_actual_slip, 3):>7}/{_f(c.mu_actual_slip, 3):<7}")
    table = reproduce_table_8_2(noise_v=noise_v, seed=seed)
    tyre = table.tyre
    print(f"\n2. Synthetic traces (brush tyre, bk = {tyre.bk_n_per_m2:.0f} N/m^2, mu carpet "
          f"{tyre.mu_carpet}, floor {tyre.mu_floor}; noise {1e3 * noise_v:g} mV, seed {seed})")
    print(f"   slip map calibrated on the carpet runs: a = "
          f"{table.slip_map.a_deg_per_v_per_m:.4f} deg/(V/m), b = {table.slip_map.b_deg:.3f} "
          f"deg; bk from carpet 4 deg: {table.bk_n_per_m2:.0f} N/m^2")
    print(f"{'run':>16} {'F_z N':>7} {'alpha':>8} {'beta':>7} {'x_s true/est':>13} "
          f"{'slip rep/ours':>14} {'sliding rep/ours':>17} {'mu(est) rep/ours':>17} "
          f"{'mu(act) rep/ours':>17} {'mu true':>7}")
    for row in table.rows:
        r = row.run
        flags = f"{'yes' if r.whole_patch_sliding else 'no'}/" \
                f"{'yes' if row.whole_patch_sliding else 'no'}"
        print(f"{r.setup:>13} {r.slip_deg:2.0f} {row.fz_n:7.2f} {row.alpha_v_per_m:8.2f} "
              f"{row.beta:7.3f} {row.true_sliding_start_m:6.4f}/{_f(row.sliding_start_m, 4):<6} "
              f"{_f(r.slip_estimate_deg):>6}/{_f(row.slip_estimate_deg):<7} {flags:>17} "
              f"{_f(r.mu_estimated_slip, 3):>8}/{_f(row.mu_estimated_slip, 3):<8} "
              f"{_f(r.mu_actual_slip, 3):>8}/{_f(row.mu_actual_slip, 3):<8} "
              f"{row.true_mu:7.2f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.002,
         int(sys.argv[2]) if len(sys.argv) > 2 else 0)
