"""CSV trace files and the zero-slip polynomial f(x) (section 7.3.1)."""

import numpy as np
import pytest

from piezo_analysis.errors import ReferenceProfileError, TraceFormatError
from piezo_analysis.trace_csv import read_trace_csv, write_trace_csv
from piezo_analysis.vertical_profile import ProfileSamples, fit_zero_slip_profile


def test_csv_round_trip_with_comments_extra_columns_and_missing_samples(tmp_path):
    path = tmp_path / "trace.csv"
    write_trace_csv(path, [0.0, 0.001, 0.002], [0.5, -0.25, 1e-7])
    assert read_trace_csv(path)[1] == pytest.approx([0.5, -0.25, 1e-7])
    other = tmp_path / "other.csv"
    other.write_text("# rig 2\nvoltage_v,channel,time_s\n1.5,a,0.0\n,b,0.001\nnan,c,0.002\n")
    t, v = read_trace_csv(other)
    assert t == pytest.approx([0.0, 0.001, 0.002])
    assert v[0] == 1.5 and np.isnan(v[1]) and np.isnan(v[2])


@pytest.mark.parametrize(("text", "match"), [
    ("", "no header"),
    ("time_s,volts\n0,1\n", "voltage_v"),
    ("time_s,voltage_v\n0,abc\n", "not a number"),
    ("time_s,voltage_v\n0\n", "columns"),
])
def test_csv_layout_errors(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TraceFormatError, match=match):
        read_trace_csv(path)


def test_zero_slip_fit_is_in_normalised_position():
    def profile(u):
        return -17.0 * (1 - (1 - 2 * u) ** 2) * (1 + 0.3 * (1 - 2 * u))
    patches = []
    for two_a in (0.088, 0.09, 0.092):
        x = np.linspace(0.0, two_a, 240)
        patches.append(ProfileSamples(x, profile(x / two_a), two_a))
    f = fit_zero_slip_profile(patches)
    assert f.polynomial.degree() == 10
    assert f.contact_length_m == pytest.approx(0.09)
    x = np.linspace(0.0, 0.1, 57)
    assert f(x, 0.1) == pytest.approx(profile(x / 0.1), abs=1e-9)


def test_zero_slip_fit_needs_data():
    with pytest.raises(ReferenceProfileError):
        fit_zero_slip_profile([])
    with pytest.raises(ReferenceProfileError, match="too few"):
        fit_zero_slip_profile([ProfileSamples(np.linspace(0, 0.09, 12), np.zeros(12), 0.09)])
