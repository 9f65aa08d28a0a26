"""The offline command: CSV and bag input, plot, and one-line errors for bad input."""

from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import yaml

from daq_driver import scenario_export
from daq_driver.scenario import parse_scenario
from daq_driver.wheel_simulator import WheelSimulator
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.offline import main, read_input_csv, write_output_csv
from friction_sensing.pipeline import FrictionPipeline, PipelineOutput

from node_processes import executable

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
    params.write_text('change_detector_node: {ros__parameters: {mu_on_below: 2.0}}')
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
    assert 'mu_on_below' in capsys.readouterr().err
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


HEADER = 'time_s,lateral_force_n,lateral_accel_mps2,vertical_accel_mps2,speed_mps'
GOOD_ROW = '0.0025,1200.0,0.0,9.81,12.0'


def run_installed(params, source, target) -> subprocess.CompletedProcess:
    """The installed ``offline`` executable, as ``ros2 run friction_sensing offline``."""
    path = executable('friction_sensing', 'offline')
    assert path.is_file(), f'{path} is not installed: run scripts/setup.sh'
    args = ['--params-file', str(params), '--input', str(source), '--output', str(target)]
    return subprocess.run(
        [str(path), *args], capture_output=True, text=True, timeout=120, check=False
    )


def run_main(capsys, params, source, target) -> tuple[int, str]:
    code = main(['--params-file', str(params), '--input', str(source), '--output', str(target)])
    return code, capsys.readouterr().err


def rows(count: int, row: str = GOOD_ROW) -> str:
    return ''.join(f'{row}\n' for _ in range(count))


def test_binary_file_is_a_one_line_error_of_the_installed_command(tmp_path):
    source, target = tmp_path / 'run.csv', tmp_path / 'out.csv'
    source.write_bytes(b'\x89PNG\r\n\x1a\n' + bytes(range(256)) * 64)
    result = run_installed(PARAMS, source, target)
    assert result.returncode == 2
    assert result.stderr == (
        f'offline: error: input file {source} is not a UTF-8 text CSV file '
        '(byte 0x89 at offset 0)\n'
    )
    assert not target.exists()


def test_rows_with_a_missing_field_name_the_first_bad_line_in_one_line(tmp_path):
    source, target = tmp_path / 'run.csv', tmp_path / 'out.csv'
    source.write_text(HEADER + '\n' + rows(3) + rows(2000, '0.0025,1200.0,0.0,9.81'))
    result = run_installed(PARAMS, source, target)
    assert result.returncode == 2
    assert result.stderr == (
        f'offline: error: input file {source}: line 5 has 4 fields, the header has 5\n'
    )
    assert not target.exists()


def test_header_only_csv_is_an_error_without_numpy_warnings(tmp_path):
    source, target = tmp_path / 'run.csv', tmp_path / 'out.csv'
    source.write_text(HEADER + '\n')
    result = run_installed(PARAMS, source, target)
    assert result.returncode == 2
    assert result.stderr == f'offline: error: input file {source} has a header but no samples\n'
    assert not target.exists()


def test_parameters_file_naming_no_pipeline_node_is_an_error(tmp_path):
    params, source, target = tmp_path / 'p.yaml', tmp_path / 'run.csv', tmp_path / 'out.csv'
    params.write_text('fiter_node:\n  ros__parameters:\n    filter_type: butterworth\n')
    write_run(source, seconds=1.0)
    result = run_installed(params, source, target)
    assert result.returncode == 2
    assert result.stderr == (
        f'offline: error: parameters file {params} has no section of the friction pipeline '
        '(found: fiter_node; known: /**, filter_node, steering_compensation_node, '
        'change_detector_node)\n'
    )
    assert not target.exists()


def test_unknown_sections_beside_known_ones_are_one_warning_naming_them(tmp_path, capsys):
    params, source, target = tmp_path / 'p.yaml', tmp_path / 'run.csv', tmp_path / 'out.csv'
    params.write_text(
        PARAMS.read_text(encoding='utf-8')
        + 'change_detectr_node:\n  ros__parameters:\n    mu_on_below: 0.5\n'
        + '/plow/daq_node:\n  ros__parameters:\n    source: csv\n'
    )
    write_run(source, seconds=1.0)
    code, err = run_main(capsys, params, source, target)
    assert code == 0
    assert err == (
        f'offline: warning: parameters file {params}: ignored section(s) '
        'change_detectr_node, /plow/daq_node: not nodes of the friction pipeline '
        '(/**, filter_node, steering_compensation_node, change_detector_node)\n'
    )
    assert target.exists()


@pytest.mark.parametrize(
    ('content', 'message'),
    [
        (b'', 'input file {source} is empty'),
        (b'\n \n', 'input file {source} is empty'),
        (
            f'{HEADER}\n{GOOD_ROW}\n0.005,1200.0,0.0,9.81,fast\n'.encode(),
            "input file {source}: line 3, column speed_mps: 'fast' is not a number",
        ),
        (
            f'{HEADER}\n{GOOD_ROW}\n{GOOD_ROW},7\n'.encode(),
            'input file {source}: line 3 has 6 fields, the header has 5',
        ),
        (
            f'{HEADER},flags\n{GOOD_ROW},0\n{GOOD_ROW},2.5\n'.encode(),
            'input file {source}: sample 2: flags 2.5 is not an integer 0-255',
        ),
        (
            f'{HEADER}\n{GOOD_ROW}\x00\n'.encode(),
            'input file {source} is not a text CSV file (it holds NUL bytes)',
        ),
    ],
    ids=['empty', 'blank', 'non-numeric', 'extra-field', 'bad-flags', 'nul'],
)
def test_bad_input_gives_one_line_and_exit_code_2(tmp_path, capsys, content, message):
    source, target = tmp_path / 'run.csv', tmp_path / 'out.csv'
    source.write_bytes(content)
    code, err = run_main(capsys, PARAMS, source, target)
    assert (code, err) == (2, f'offline: error: {message.format(source=source)}\n')
    assert not target.exists()


def test_empty_parameters_file_is_an_error(tmp_path, capsys):
    params, source = tmp_path / 'empty.yaml', tmp_path / 'run.csv'
    params.write_bytes(b'')
    write_run(source, seconds=1.0)
    code, err = run_main(capsys, params, source, tmp_path / 'out.csv')
    assert (code, err) == (
        2,
        'offline: error: parameters file must map node names to {ros__parameters: ...}\n',
    )


def test_crlf_line_ends_and_a_byte_order_mark_give_the_same_output(tmp_path, capsys):
    plain = tmp_path / 'plain.csv'
    write_run(plain, seconds=3.0)
    text = plain.read_bytes()
    outputs = []
    for name, content in (
        ('plain', text),
        ('crlf', text.replace(b'\n', b'\r\n')),
        ('bom', b'\xef\xbb\xbf' + text),
    ):
        source, target = tmp_path / f'{name}.csv', tmp_path / f'{name}.out.csv'
        source.write_bytes(content)
        assert run_main(capsys, PARAMS, source, target) == (0, '')
        outputs.append(target.read_bytes())
    assert outputs[0].count(b'\n') == 1 + int(3.0 * FS)
    assert outputs[1] == outputs[0] and outputs[2] == outputs[0]


def test_exponents_spaces_and_blank_lines_read_as_float_does(tmp_path, capsys):
    source, target, reference = tmp_path / 'odd.csv', tmp_path / 'o.csv', tmp_path / 'r.csv'
    write_run(reference, seconds=2.0, extra=False)
    lines = reference.read_text().splitlines()
    odd = [lines[0]]
    for i, line in enumerate(lines[1:]):
        fields = line.split(',')
        if i % 7 == 0:
            fields[1] = f'{float(fields[1]):e}'
        if i % 11 == 0:
            fields[2] = f' {fields[2]} '
        odd.append(','.join(fields))
        if i % 100 == 0:
            odd.append('')
    source.write_text('\n'.join(odd) + '\n')
    assert run_main(capsys, PARAMS, source, target) == (0, '')
    expected = tmp_path / 'expected.csv'
    rows_ = [lines[0]] + [
        ','.join(f'{float(x):.17g}' for x in line.split(',')) for line in odd[1:] if line
    ]
    expected.write_text('\n'.join(rows_) + '\n')
    assert run_main(capsys, PARAMS, expected, tmp_path / 'e.csv') == (0, '')
    assert target.read_bytes() == (tmp_path / 'e.csv').read_bytes()


def test_output_rows_are_printf_formatted(tmp_path):
    time_s = np.array([0.0, 1.0000005, 123456.25, -0.0])
    output = PipelineOutput(
        np.zeros(4),
        np.array([0.5, np.inf, np.nan, -1e-9]),
        np.zeros(4),
        np.array([0, 1, 1, 0], np.uint8),
        np.array([True, True, False, True]),
        [],
    )
    target = tmp_path / 'out.csv'
    write_output_csv(target, time_s, output)
    assert target.read_text() == (
        'time_s,mu,low_friction\n'
        f'{0.0:.6f},0.500000,0\n{1.0000005:.6f},inf,1\n123456.250000,nan,1\n-0.000000,-0.000000,0\n'
    )


@pytest.fixture(scope='module')
def simulated_drive(tmp_path_factory):
    """25 s of the dry-ice-dry drive at 30 mph, as CSV and as MCAP, from ``simulate``."""
    folder = tmp_path_factory.mktemp('drive')
    csv_path, bag_path = folder / 'drive.csv', folder / 'drive_bag'
    assert (
        scenario_export.main(
            [
                '--scenario',
                'dry_ice_dry_30mph',
                '--duration',
                '25',
                '--output-csv',
                str(csv_path),
                '--output-bag',
                str(bag_path),
            ]
        )
        == 0
    )
    return csv_path, bag_path


def test_bag_and_csv_of_one_drive_give_the_same_output(simulated_drive, tmp_path, capsys):
    csv_path, bag_path = simulated_drive
    outputs = {}
    for name, source in (
        ('csv', csv_path),
        ('dir', bag_path),
        ('mcap', next(bag_path.glob('*.mcap'))),
    ):
        target = tmp_path / f'{name}.out.csv'
        assert run_main(capsys, PARAMS, source, target) == (0, '')
        outputs[name] = np.genfromtxt(target, delimiter=',', skip_header=1)
    assert outputs['csv'].shape == (int(25 * FS), 3)
    np.testing.assert_array_equal(outputs['dir'], outputs['mcap'])
    # the CSV holds 9 significant digits, the bag the doubles: mu agrees to the 6th decimal
    np.testing.assert_allclose(outputs['dir'][:, :2], outputs['csv'][:, :2], atol=2e-6)
    np.testing.assert_array_equal(outputs['dir'][:, 2], outputs['csv'][:, 2])
    assert set(outputs['dir'][:, 2]) == {0.0, 1.0}  # the drive crosses the ice and back


def test_bag_without_wheel_samples_topic_is_a_one_line_error(simulated_drive, tmp_path, capsys):
    _, bag_path = simulated_drive
    code, err = (
        main(
            [
                '--params-file',
                str(PARAMS),
                '--input',
                str(bag_path),
                '--topic',
                '/nothing',
                '--output',
                str(tmp_path / 'o.csv'),
            ]
        ),
        capsys.readouterr().err,
    )
    assert code == 2
    assert err == (
        f"offline: error: bag {bag_path} has no topic '/nothing'; "
        "WheelSamples topics: ['/friction_wheel/samples']\n"
    )


def source_params(path: Path, source: str) -> Path:
    """friction.yaml with ``steering.curvature_source: <source>``."""
    document = yaml.safe_load(PARAMS.read_text(encoding='utf-8'))
    document['steering_compensation_node']['ros__parameters']['curvature_source'] = source
    path.write_text(yaml.safe_dump(document), encoding='utf-8')
    return path


@pytest.mark.parametrize(('source', 'column'), [('yaw_rate', 'yaw_rate_radps'),
                                                ('steering_angle', 'steering_wheel_angle_rad')])
def test_a_source_column_takes_that_path_of_the_pipeline(tmp_path, capsys, source, column):
    scenario = parse_scenario({
        'duration_s': 20, 'seed': 4, 'speed_unit': 'mph', 'speed': {'constant': 20},
        'surfaces': [{'surface': 'dry_asphalt'}],
        'manoeuvres': [{'type': 'lane_change', 'at_time_s': 5, 'duration_s': 4,
                        'offset_m': 3.6, 'repeat_every_s': 6}],
        'truck': {'roll_gradient_rad_per_mps2': 0.009}})
    source_csv = tmp_path / 'run.csv'
    writer = scenario_export.CsvBatchWriter(source_csv)
    scenario_export.export(WheelSimulator(scenario), [writer])
    columns = read_input_csv(source_csv)
    assert column in columns
    params = source_params(tmp_path / 'source.yaml', source)
    outputs = {}
    for name, params_file in (('source', params), ('accel', PARAMS)):
        target = tmp_path / f'{name}.csv'
        assert main(['--params-file', str(params_file), '--input', str(source_csv),
                     '--output', str(target)]) == 0
        outputs[name] = np.genfromtxt(target, delimiter=',', skip_header=1)[:, 1]
    config = load_pipeline_config(params)
    direct = FrictionPipeline(config).process(
        columns['lateral_force_n'], columns['lateral_accel_mps2'],
        columns['vertical_accel_mps2'], columns['speed_mps'],
        **{'yaw_rate_radps' if source == 'yaw_rate' else 'steering_angle_rad': columns[column]})
    mu = np.where(direct.valid, direct.mu, np.nan)
    np.testing.assert_allclose(outputs['source'], mu, atol=1e-6, equal_nan=True)
    assert not np.allclose(outputs['source'], outputs['accel'], atol=1e-3, equal_nan=True)
    assert capsys.readouterr().err == ''

    without = tmp_path / 'no_source.csv'
    write_run(without)
    assert main(['--params-file', str(params), '--input', str(without),
                 '--output', str(tmp_path / 'out.csv')]) == 0
    assert f'no {column} column: the lateral accelerometer is used' \
        in capsys.readouterr().err
