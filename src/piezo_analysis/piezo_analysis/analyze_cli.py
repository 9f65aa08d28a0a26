"""Command line: analyse piezo traces (CSV or rosbag2), print a results table, write plots.

    python -m piezo_analysis.analyze_cli --reference zero_slip.csv --weight-lb 100 \\
        --slip-reference carpet_4deg.csv 4 --slip-reference carpet_8deg.csv 8 \\
        --bk-reference carpet_4deg.csv --bk-reference-slip-deg 4 -o plots run*.csv

Every trace argument is a CSV file in the layout of trace_csv (columns time_s and
voltage_v) or a rosbag2 bag (directory, .mcap or .db3 file) with a PiezoVoltage topic
(trace_bag: --topic, else the bag's only one); the table is the same for both. The
zero-slip run gives f(x) (section 7.3.1); the slip map is --slip-a/--slip-b or calibrated
on runs of known slip; bk (eq. 5.24) is given with --bk or calibrated on a reference run
of known slip and mu (section 8.1). One PNG per analysed patch goes to --output-dir.
"""

import argparse
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
import sys

import numpy as np

from piezo_analysis.errors import PiezoAnalysisError
from piezo_analysis.fit_plot import plot_patch_fit
from piezo_analysis.friction_estimation import SlipMap, calibrate_bk, calibrate_slip_map
from piezo_analysis.patch_analysis import (
    REPORT_SPEED_M_S,
    AnalysisParams,
    PatchResult,
    PatchStatus,
    SignalParams,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.trace_bag import read_trace
from piezo_analysis.vertical_load import pound_force_to_newtons, wheel_vertical_force_n

COLUMNS = ("file", "patch", "t1_s", "t2_s", "2a_m", "alpha_V/m", "beta", "x_s_m",
           "slip_deg", "mu", "sliding", "status", "message")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("traces", nargs="+", type=Path,
                        help="traces to analyse: CSV files or rosbag2 bags")
    parser.add_argument("--reference", required=True, type=Path,
                        help="zero-slip trace of the same setup (f(x), section 7.3.1)")
    parser.add_argument("--topic", help="PiezoVoltage topic of bag inputs "
                                        "(default: the bag's only PiezoVoltage topic)")
    load = parser.add_mutually_exclusive_group(required=True)
    load.add_argument("--fz-n", type=float, help="vertical force on the wheel [N]")
    load.add_argument("--weight-lb", type=float,
                      help="weight on the link [lb]; F_z from eq. 6.1")
    parser.add_argument("--speed", type=float, default=REPORT_SPEED_M_S,
                        help="ground speed [m/s] (default %(default)s)")
    parser.add_argument("--c0", type=float, default=PiezoCircuit.c0_f, help="C_0 [F]")
    parser.add_argument("--ce", type=float, default=PiezoCircuit.ce_f, help="C_E [F]")
    parser.add_argument("--rl", type=float, default=PiezoCircuit.rl_ohm, help="R_L [ohm]")
    parser.add_argument("--slip-a", type=float, default=SlipMap.a_deg_per_v_per_m,
                        help="slip map slope a [deg per V/m] (default %(default)s)")
    parser.add_argument("--slip-b", type=float, default=SlipMap.b_deg,
                        help="slip map offset b [deg] (default %(default)s)")
    parser.add_argument("--slip-reference", nargs=2, action="append", default=[],
                        metavar=("TRACE", "SLIP_DEG"),
                        help="run of known slip to calibrate the slip map on (section 8.1); "
                             "give it twice or more, it replaces --slip-a/--slip-b")
    friction = parser.add_mutually_exclusive_group()
    friction.add_argument("--bk", type=float, help="bk of eq. 5.24 [N/m^2]")
    friction.add_argument("--bk-reference", type=Path,
                          help="trace of known slip and mu to calibrate bk on")
    parser.add_argument("--bk-reference-slip-deg", type=float, default=4.0,
                        help="actual slip of --bk-reference [deg] (default %(default)s)")
    parser.add_argument("--bk-reference-mu", type=float, default=1.0,
                        help="mu of --bk-reference (default %(default)s)")
    parser.add_argument("-o", "--output-dir", type=Path, default=Path("piezo_fits"),
                        help="directory for the fit plots (default %(default)s)")
    return parser


def _ok_results(path: Path, params: AnalysisParams, topic: str | None) -> list[PatchResult]:
    results = [r for r in analyze_trace(*read_trace(path, topic), params)
               if r.status is PatchStatus.OK]
    if not results:
        raise PiezoAnalysisError(f"{path}: no contact patch could be analysed")
    return results


def _calibrated_slip_map(references: list[list[str]], params: AnalysisParams,
                         topic: str | None) -> SlipMap:
    alphas = [float(np.mean([r.alpha_v_per_m
                             for r in _ok_results(Path(path), params, topic)]))
              for path, _ in references]
    return calibrate_slip_map(alphas, [float(slip) for _, slip in references])


def _calibrated_bk(path: Path, params: AnalysisParams, slip_deg: float, mu: float,
                   topic: str | None) -> float:
    results = [r for r in _ok_results(path, params, topic) if not r.whole_patch_sliding]
    if not results:
        raise PiezoAnalysisError(f"{path}: no patch with a static region to calibrate bk on")
    return calibrate_bk(float(np.mean([r.sliding_start_m for r in results])),
                        float(np.mean([r.contact_length_m for r in results])),
                        float(np.radians(slip_deg)), params.fz_n, mu)


def _row(name: str, index: int, r: PatchResult) -> list[str]:
    return [name, str(index), f"{r.start_s:.4f}", f"{r.end_s:.4f}",
            f"{r.contact_length_m:.4f}", f"{r.alpha_v_per_m:.4g}", f"{r.beta:.4g}",
            f"{r.sliding_start_m:.4f}", f"{r.slip_angle_deg:.2f}", f"{r.mu:.3f}",
            "yes" if r.whole_patch_sliding else "no", r.status.value, r.message]


def _print_table(rows: list[list[str]]) -> None:
    table = [list(COLUMNS), *rows]
    widths = [max(len(row[i]) for row in table) for i in range(len(COLUMNS) - 1)]
    for row in table:
        cells = [cell.rjust(width) for cell, width in zip(row, widths, strict=False)]
        print("  ".join([*cells, row[-1]]).rstrip())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the analysis; returns 0 on success, 1 when an input cannot be used."""
    args = _parser().parse_args(argv)
    fz = args.fz_n if args.fz_n is not None else wheel_vertical_force_n(
        pound_force_to_newtons(args.weight_lb))
    signal = SignalParams(speed_m_s=args.speed,
                          circuit=PiezoCircuit(c0_f=args.c0, ce_f=args.ce, rl_ohm=args.rl))
    try:
        zero_slip = fit_reference_profile(*read_trace(args.reference, args.topic), signal)
        params = AnalysisParams(zero_slip=zero_slip, fz_n=fz, signal=signal,
                                slip_map=SlipMap(args.slip_a, args.slip_b), bk_n_per_m2=args.bk)
        if args.slip_reference:
            params = replace(params, slip_map=_calibrated_slip_map(args.slip_reference, params,
                                                                   args.topic))
        if args.bk_reference is not None:
            params = replace(params, bk_n_per_m2=_calibrated_bk(
                args.bk_reference, params, args.bk_reference_slip_deg, args.bk_reference_mu,
                args.topic))
        traces = [(path, read_trace(path, args.topic)) for path in args.traces]
    except (PiezoAnalysisError, OSError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    bk = params.bk_n_per_m2 if params.bk_n_per_m2 is not None else float("nan")
    slip_map = params.slip_map
    print(f"F_z = {fz:.2f} N, bk = {bk:.6g} N/m^2, slip map a = "
          f"{slip_map.a_deg_per_v_per_m:.4g} deg/(V/m), b = {slip_map.b_deg:.4g} deg, "
          f"zero-slip 2a = {zero_slip.contact_length_m:.4f} m")
    args.output_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for path, (time_s, voltage_v) in traces:
        for index, result in enumerate(analyze_trace(time_s, voltage_v, params), start=1):
            rows.append(_row(path.name, index, result))
            if result.curves is not None:
                plot_patch_fit(result, args.output_dir / f"{path.stem}_patch{index}.png",
                               f"{path.name}, patch {index}")
    _print_table(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
