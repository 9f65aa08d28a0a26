"""Command line over CSV files: results table and Fig. 8.3-style plots."""

import numpy as np
import pytest

from piezo_analysis.analyze_cli import main
from piezo_analysis.errors import PiezoAnalysisError
from piezo_analysis.fit_plot import plot_patch_fit
from piezo_analysis.patch_analysis import PatchResult, PatchStatus
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import beam_deflection
from piezo_analysis.trace_csv import write_trace_csv

FZ_N = 174.75


def write_run(path, slip_deg: float, x_s: float, rng):
    lateral = None
    if slip_deg:
        def lateral(x):
            return beam_deflection(x, 0.09, np.radians(slip_deg), x_s)
    trace = synthetic_trace(PatchSpec(0.09, FZ_N, lateral), TraceTiming(revolutions=2),
                            noise_v=0.001, bias_v=0.01, rng=rng)
    write_trace_csv(path, trace.time_s, trace.voltage_v)
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs")
    rng = np.random.default_rng(7)
    runs = {
        "zero": write_run(folder / "zero.csv", 0.0, 0.0, rng),
        "four": write_run(folder / "four.csv", 4.0, 0.07, rng),
        "eight": write_run(folder / "eight.csv", 8.0, 0.055, rng),
    }
    runs["flat"] = folder / "flat.csv"
    write_trace_csv(runs["flat"], np.arange(3000) * 1e-3, np.zeros(3000))
    return runs


def table_rows(output: str) -> list[list[str]]:
    lines = output.strip().splitlines()
    header = lines[1].split()
    assert header[:3] == ["file", "patch", "t1_s"]
    return [line.split() for line in lines[2:]]


def test_table_and_plots(runs, tmp_path, capsys):
    out_dir = tmp_path / "plots"
    code = main(["--reference", str(runs["zero"]), "--weight-lb", "100",
                 "--slip-reference", str(runs["four"]), "4",
                 "--slip-reference", str(runs["eight"]), "8",
                 "--bk-reference", str(runs["four"]), "--bk-reference-slip-deg", "4",
                 "-o", str(out_dir), str(runs["four"]), str(runs["eight"]), str(runs["flat"])])
    assert code == 0
    output = capsys.readouterr().out
    assert output.startswith("F_z = 174.75 N")
    rows = table_rows(output)
    assert [r[0] for r in rows] == ["four.csv"] * 2 + ["eight.csv"] * 2 + ["flat.csv"]
    for row, slip in zip(rows[:4], (4.0, 4.0, 8.0, 8.0), strict=True):
        assert float(row[8]) == pytest.approx(slip, abs=0.3)
        assert row[11] == "ok"
    assert [float(r[9]) for r in rows[:2]] == pytest.approx([1.0, 1.0], abs=0.05)
    assert rows[4][11] == "no_contact_patch"
    plots = sorted(p.name for p in out_dir.iterdir())
    assert plots == ["eight_patch1.png", "eight_patch2.png", "four_patch1.png",
                     "four_patch2.png"]
    for name in plots:
        data = (out_dir / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_bad_reference_returns_error_code(runs, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,v\n0,0\n")
    assert main(["--reference", str(bad), "--fz-n", "170", str(runs["four"])]) == 1
    assert "missing column" in capsys.readouterr().err
    assert main(["--reference", str(runs["flat"]), "--fz-n", "170",
                 str(runs["four"])]) == 1
    assert "no usable contact patch" in capsys.readouterr().err


def test_failed_patch_has_nothing_to_plot(tmp_path):
    failed = PatchResult(status=PatchStatus.FIT_FAILED, message="x")
    with pytest.raises(PiezoAnalysisError, match="no fitted curves"):
        plot_patch_fit(failed, tmp_path / "none.png")
