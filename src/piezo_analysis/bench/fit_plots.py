"""Fit plots in the style of Fig. 8.3 from the analyze command, on synthetic carpet runs.

Writes the 100 lb carpet runs of Table 8.1 (0, 4, 8 and 12 deg, the synthetic tyre of
table_8_2_reproduction) as CSV traces, then runs `analyze` on them with the chapter 8
procedure: f(x) from the 0 deg run, the slip map calibrated on 4 and 8 deg, bk on 4 deg
with mu = 1. It prints the command's table and leaves one PNG per patch.

Usage: python bench/fit_plots.py [output_dir]   (run from the package root;
default ../../results/piezo)
"""

from pathlib import Path
import sys

import numpy as np

from piezo_analysis.analyze_cli import main as analyze
from piezo_analysis.report_chapter8 import REPORT_RUNS
from piezo_analysis.synthetic_trace import TraceTiming
from piezo_analysis.table_8_2_reproduction import SyntheticTyre, synthetic_run_trace
from piezo_analysis.trace_csv import write_trace_csv

WEIGHT_LB = 100


def main(out_dir: Path) -> int:
    out_dir.mkdir(parents=True, exist_ok=True)
    tyre, rng, timing = SyntheticTyre(), np.random.default_rng(0), TraceTiming(revolutions=2)
    runs = {0.0: None} | {r.slip_deg: r for r in REPORT_RUNS
                          if r.surface == "carpet" and r.weight_lb == WEIGHT_LB}
    paths = {}
    for slip_deg, run in runs.items():
        paths[slip_deg] = out_dir / f"carpet_{WEIGHT_LB}lb_{slip_deg:g}deg.csv"
        time_s, voltage_v = synthetic_run_trace(tyre, run, "carpet", WEIGHT_LB, slip_deg,
                                                timing, 0.002, rng)
        write_trace_csv(paths[slip_deg], time_s, voltage_v)
    return analyze([
        "--reference", str(paths[0.0]), "--weight-lb", str(WEIGHT_LB),
        "--slip-reference", str(paths[4.0]), "4", "--slip-reference", str(paths[8.0]), "8",
        "--bk-reference", str(paths[4.0]), "--bk-reference-slip-deg", "4",
        "--bk-reference-mu", "1", "-o", str(out_dir),
        *(str(paths[s]) for s in (4.0, 8.0, 12.0)),
    ])


if __name__ == "__main__":
    default = Path(__file__).resolve().parents[3] / "results" / "piezo"
    raise SystemExit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else default))
