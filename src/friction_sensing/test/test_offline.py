"""The offline command: CSV round trip, plot and input errors."""

from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from friction_sensing.offline import main

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
PARAMS = PACKAGE_ROOT / 'config' / 'friction.yaml'
FS = 400.0


def write_run(path, seconds=12.0, step_s=6.0, drop=(), extra=True):
    rng = np.random.default_rng(0)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    force = np.where(t < step_s, 1200.0, 450.0) + 40 * rng.standard_normal(n)
    columns = {
        'time_s': t,
        'lateral_force_n': force,
        'lateral_accel_mps2': 0.05 * rng.standard_normal(n),
        'vertical_accel_mps2': 9.81 + 0.5 * rng.standard_normal(n),
        'speed_mps': np.full(n, 12.0),
    }
    if extra:
        columns['notes'] = np.zeros(n)
    for name in drop:
        del columns[name]
    names = list(columns)
    np.savetxt(
        path,
        np.column_stack([columns[c] for c in names]),
        delimiter=',',
        header=','.join(names),
        comments='',
        fmt='%.6f',
    )
    return n


def test_round_trip_writes_one_row_per_sample_and_a_plot(tmp_path):
    source, target, plot = tmp_path / 'run.csv', tmp_path / 'out.csv', tmp_path / 'out.png'
    n = write_run(source)
    code = main(
        [
            '--params-file',
            str(PARAMS),
            '--input',
            str(source),
            '--output',
            str(target),
            '--plot',
            str(plot),
            '--batch-size',
            '333',
        ]
    )
    assert code == 0
    header = target.read_text(encoding='utf-8').splitlines()[0]
    assert header == 'time_s,mu,low_friction'
    out = np.genfromtxt(target, delimiter=',', skip_header=1)
    assert out.shape == (n, 3)
    np.testing.assert_allclose(out[:, 0], np.arange(n) / FS, atol=1e-6)
    assert np.nanmedian(out[int(2 * FS) : int(5.9 * FS), 1]) == pytest.approx(0.8, abs=0.02)
    assert np.nanmedian(out[int(8 * FS) :, 1]) == pytest.approx(0.3, abs=0.02)
    assert set(np.unique(out[:, 2])) == {0.0, 1.0}
    assert np.all(out[int(7 * FS) :, 2] == 1.0) and np.all(out[: int(6 * FS), 2] == 0.0)
    assert np.isnan(out[0, 1])  # not valid at start-up
    assert plot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_flags_column_and_empty_fields_mark_bad_samples(tmp_path):
    source, target = tmp_path / 'run.csv', tmp_path / 'out.csv'
    lines = ['time_s,lateral_force_n,lateral_accel_mps2,vertical_accel_mps2,speed_mps,flags']
    for i in range(2000):
        force = '' if 900 <= i < 1200 else '1200.0'
        lines.append(f'{i / FS},{force},0.0,9.81,12.0,{1 if 1500 <= i < 1800 else 0}')
    source.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    assert (
        main(['--params-file', str(PARAMS), '--input', str(source), '--output', str(target)]) == 0
    )
    mu = np.genfromtxt(target, delimiter=',', skip_header=1)[:, 1]
    assert np.isnan(mu[1150:1200]).all() and np.isnan(mu[1750:1800]).all()
    assert mu[800] == pytest.approx(0.8, abs=1e-6)


def test_missing_column_exits_with_code_2_and_a_clear_message(tmp_path):
    source = tmp_path / 'run.csv'
    write_run(source, seconds=1.0, drop=('speed_mps', 'vertical_accel_mps2'))
    result = subprocess.run(
        [
            sys.executable,
            '-c',
            'import sys; from friction_sensing.offline import main; sys.exit(main(sys.argv[1:]))',
            '--params-file',
            str(PARAMS),
            '--input',
            str(source),
            '--output',
            str(tmp_path / 'out.csv'),
        ],
        cwd=PACKAGE_ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2
    assert 'lacks column(s): vertical_accel_mps2, speed_mps' in result.stderr
    assert 'Traceback' not in result.stderr
    assert not (tmp_path / 'out.csv').exists()


def test_bad_parameters_file_and_missing_input_exit_with_code_2(tmp_path, capsys):
    params = tmp_path / 'params.yaml'
    params.write_text('change_detector_node: {ros__parameters: {mu_threshold: 2.0}}')
    source = tmp_path / 'run.csv'
    write_run(source, seconds=1.0)
    assert (
        main(
            [
                '--params-file',
                str(params),
                '--input',
                str(source),
                '--output',
                str(tmp_path / 'o.csv'),
            ]
        )
        == 2
    )
    assert 'mu_threshold' in capsys.readouterr().err
    assert (
        main(
            [
                '--params-file',
                str(PARAMS),
                '--input',
                str(tmp_path / 'none.csv'),
                '--output',
                str(tmp_path / 'o.csv'),
            ]
        )
        == 2
    )
    assert 'cannot read input file' in capsys.readouterr().err
