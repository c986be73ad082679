# Copyright 2026 iscm_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Tests of the iscm-sweep command-line tool (iscm_ros.tools.sweep)."""

import csv
import dataclasses
import json
import math
import os
import subprocess
import sys

from iscm_ros.kinematics import crank_motion, Geometry, limit_positions, solve_states, STATE_FIELDS
from iscm_ros.kinematics import multibody  # noqa: F401, I100 (must exist: no skip)
from iscm_ros.tools.sweep import main
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HEADER = ('time,crank_angle,crank_velocity,crank_acceleration,slider_angle,'
          'slider_angular_velocity,slider_angular_acceleration,coupler_length,'
          'coupler_velocity,coupler_acceleration')
PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def _run(argv, capsys):
    """Run main(argv) in-process; return (status, stdout, stderr)."""
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _subprocess(*argv):
    """Run ``python -m iscm_ros.tools.sweep`` with ``argv``; return the CompletedProcess."""
    env = dict(os.environ)
    env['PYTHONPATH'] = REPO + os.pathsep + env.get('PYTHONPATH', '')
    return subprocess.run([sys.executable, '-m', 'iscm_ros.tools.sweep', *argv], cwd=REPO,
                          env=env, capture_output=True, text=True, timeout=120)


def _read_csv(path):
    """Return the header line and the rows of a CSV file as a float array."""
    with open(path, encoding='utf-8') as stream:
        header = stream.readline().rstrip('\n')
        rows = [[float(value) for value in row] for row in csv.reader(stream)]
    return header, np.array(rows)


def _write(tmp_path, name, text):
    """Write ``text`` to ``tmp_path / name`` and return the path as str."""
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return str(path)


def test_csv_header_and_values_equal_closed_form(tmp_path, capsys):
    path = str(tmp_path / 'sweep.csv')
    status, out, err = _run(['--csv', path, '--samples', '101'], capsys)
    assert status == 0, err
    assert 'limit positions' in out
    header, rows = _read_csv(path)
    assert header == HEADER
    assert rows.shape == (101, 10)
    times = np.array([i * 0.5 / 100 for i in range(101)])
    theta2, omega2, alpha2 = crank_motion(0.0, 15.0, 0.0, times)
    expected = solve_states(Geometry(), theta2, omega2, alpha2)
    np.testing.assert_array_equal(rows[:, 0], times)
    for column, name in enumerate(STATE_FIELDS, start=1):
        np.testing.assert_array_equal(rows[:, column], expected[name], err_msg=name)


def test_sample_times_spacing(tmp_path, capsys):
    path = str(tmp_path / 'sweep.csv')
    status, _, err = _run(['--csv', path, '--duration', '0.3', '--samples', '7'], capsys)
    assert status == 0, err
    _, rows = _read_csv(path)
    times = rows[:, 0]
    assert times.size == 7
    assert times[0] == 0.0
    assert times.tolist() == [i * 0.3 / 6 for i in range(7)]
    np.testing.assert_allclose(np.diff(times), 0.05, rtol=1e-12)
    assert times[-1] == pytest.approx(0.3, rel=1e-15)
    # Default: 501 samples over 0.5 s, t_i = i * 1 ms.
    status, _, err = _run(['--csv', path], capsys)
    assert status == 0, err
    _, rows = _read_csv(path)
    assert rows.shape[0] == 501
    np.testing.assert_allclose(rows[:, 0], np.arange(501) * 1e-3, rtol=1e-14, atol=0.0)


def test_crank_motion_from_parameter_file(tmp_path, capsys):
    params = _write(tmp_path, 'p.yaml', '/**:\n  ros__parameters:\n'
                    '    initial_crank_angle: 0.5\n    crank_velocity: -3.0\n'
                    '    crank_acceleration: 2.0\n')
    path = str(tmp_path / 'sweep.csv')
    status, _, err = _run(['--params-file', params, '--csv', path, '--samples', '11',
                           '--duration', '2.0'], capsys)
    assert status == 0, err
    _, rows = _read_csv(path)
    times = rows[:, 0]
    theta2 = 0.5 - 3.0 * times + 0.5 * 2.0 * times ** 2
    expected = solve_states(Geometry(), theta2, -3.0 + 2.0 * times, 2.0)
    for column, name in enumerate(STATE_FIELDS, start=1):
        np.testing.assert_allclose(rows[:, column], expected[name], rtol=1e-14,
                                   atol=1e-15, err_msg=name)


@pytest.mark.parametrize('branch', ['positive', 'negative'])
def test_numerical_solver_agrees_with_closed_form(tmp_path, capsys, branch):
    params = _write(tmp_path, 'p.yaml', '/**:\n  ros__parameters:\n'
                    f'    assembly_branch: {branch}\n    crank_acceleration: 40.0\n')
    closed, numerical = str(tmp_path / 'closed.csv'), str(tmp_path / 'numerical.csv')
    for solver, path in (('closed-form', closed), ('numerical', numerical)):
        status, out, err = _run(['--params-file', params, '--solver', solver,
                                 '--csv', path, '--json'], capsys)
        assert status == 0, err
        assert json.loads(out)['sweep']['solver'] == solver
    header_c, rows_c = _read_csv(closed)
    header_n, rows_n = _read_csv(numerical)
    assert header_c == header_n == HEADER
    assert rows_c.shape == rows_n.shape == (501, 10)
    for column, name in enumerate(HEADER.split(',')):
        expected, actual = rows_c[:, column], rows_n[:, column]
        scale = np.max(np.abs(expected))
        # Relative to the column's magnitude (velocities cross zero).
        np.testing.assert_allclose(actual, expected, rtol=1e-9, atol=1e-9 * scale,
                                   err_msg=name)


def test_json_summary_contains_limit_positions(capsys):
    status, out, err = _run(['--json'], capsys)
    assert status == 0, err
    assert err == ''
    summary = json.loads(out)
    expected = dataclasses.asdict(limit_positions(Geometry()))
    assert summary['limit_positions'] == expected
    assert summary['geometry'] == {'ground_length': 0.03, 'crank_length': 0.01,
                                   'slider_offset': 0.005, 'assembly_branch': 'positive'}
    assert summary['crank_motion']['crank_velocity'] == 15.0
    assert summary['sweep'] == {'duration': 0.5, 'samples': 501, 'solver': 'closed-form'}
    # Paper, Figs. 7 and 9: theta4 within about 80..120 deg, omega4 extremes
    # near t = 0.225 s and 0.425 s.
    ranges = summary['sweep_range']
    assert math.degrees(ranges['slider_angle']['min']) == pytest.approx(80.4, abs=0.1)
    assert math.degrees(ranges['slider_angle']['max']) == pytest.approx(120.0, abs=0.1)
    assert ranges['slider_angular_velocity']['max_time'] == pytest.approx(0.225, abs=0.005)
    assert ranges['slider_angular_velocity']['min_time'] == pytest.approx(0.425, abs=0.005)


def test_text_summary_has_si_and_display_units(capsys):
    status, out, _ = _run([], capsys)
    assert status == 0
    assert '0.03 m (30 mm)' in out
    assert '0.0193649 m (19.3649 mm) at theta2 = 0 rad (0 deg)' in out
    assert '0.0395804 m (39.5804 mm)' in out  # paper's L3max, Eq. 26
    assert '2.0944 rad (120 deg)' in out


@pytest.mark.parametrize('key', ['/**', 'iscm_node'])
def test_parameter_file_keys_load(tmp_path, capsys, key):
    params = _write(tmp_path, 'p.yaml', f'{key}:\n  ros__parameters:\n'
                    '    ground_length: 0.04\n    crank_length: 0.012\n'
                    '    slider_offset: 0.006\n    crank_velocity: 10.0\n'
                    '    publish_rate: 50.0\n    crank_lenght: 0.01\n')
    status, out, err = _run(['--params-file', params, '--json'], capsys)
    assert status == 0, err
    summary = json.loads(out)
    assert summary['geometry']['ground_length'] == 0.04
    assert summary['geometry']['crank_length'] == 0.012
    assert summary['geometry']['slider_offset'] == 0.006
    assert summary['crank_motion']['crank_velocity'] == 10.0
    expected = dataclasses.asdict(limit_positions(Geometry(0.04, 0.012, 0.006)))
    assert summary['limit_positions'] == expected
    assert err == "warning: unknown parameter 'crank_lenght' ignored; did you mean " \
                  "'crank_length'?\n"


def test_shipped_config_loads(capsys):
    status, out, err = _run(['--params-file', os.path.join(REPO, 'config', 'iscm.yaml'),
                             '--json'], capsys)
    assert status == 0, err
    assert err == ''
    assert json.loads(out)['geometry']['slider_offset'] == 0.005


BAD_YAML = '/**:\n  ros__parameters:\n    ground_length: [0.03\n'
INVALID_GEOMETRY = '/**:\n  ros__parameters:\n    slider_offset: 0.02\n'
INTEGER_DOUBLE = '/**:\n  ros__parameters:\n    crank_velocity: 15\n'
NO_SECTION = '/**:\n  ground_length: 0.03\n'


def _bad_cases(tmp_path):
    """Bad command lines with a fragment of the message each must produce."""
    binary = tmp_path / 'binary.yaml'
    binary.write_bytes(b'/**:\n  ros__parameters:\n    frame_id: \xff\xfe\n')
    return [
        (['--params-file', str(tmp_path / 'missing.yaml')], 'No such file'),
        (['--params-file', str(tmp_path)], 'directory'),
        (['--params-file', _write(tmp_path, 'bad.yaml', BAD_YAML)], 'not valid YAML'),
        (['--params-file', _write(tmp_path, 'geo.yaml', INVALID_GEOMETRY)],
         'slider_offset'),
        (['--params-file', _write(tmp_path, 'int.yaml', INTEGER_DOUBLE)], 'double'),
        (['--params-file', _write(tmp_path, 'sec.yaml', NO_SECTION)], 'ros__parameters'),
        (['--params-file', _write(tmp_path, 'list.yaml', '- 1\n')], 'mapping'),
        (['--params-file', str(binary)], 'UTF-8'),
        (['--samples', '1'], '--samples'),
        (['--samples', '0'], '--samples'),
        (['--samples', '-5'], '--samples'),
        (['--samples', 'ten'], 'invalid int'),
        (['--duration', '0'], '--duration'),
        (['--duration', '-0.5'], '--duration'),
        (['--duration', 'nan'], '--duration'),
        (['--duration', 'inf'], '--duration'),
        (['--duration', 'soon'], 'invalid float'),
        (['--solver', 'adams'], 'invalid choice'),
        (['--bogus'], 'unrecognized arguments'),
        (['--csv', str(tmp_path / 'no' / 'such' / 'dir.csv')], 'cannot write'),
    ]


def _check_error(status, out, err, fragment):
    """Exit 2, nothing on stdout, one 'iscm-sweep: error:' line, no traceback."""
    assert status == 2, err
    assert out == ''
    assert 'Traceback' not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith('iscm-sweep: error: '), err
    assert fragment in lines[0], err


def test_bad_input_exits_2_with_one_line(tmp_path, capsys):
    for argv, fragment in _bad_cases(tmp_path):
        status, out, err = _run(argv, capsys)
        _check_error(status, out, err, fragment)


@pytest.mark.parametrize('index', [0, 2, 3, 8, 14])
def test_bad_input_via_python_m(tmp_path, index):
    argv, fragment = _bad_cases(tmp_path)[index]
    result = _subprocess(*argv)
    _check_error(result.returncode, result.stdout, result.stderr, fragment)


def test_python_m_runs_without_matplotlib_import(tmp_path):
    code = ('import sys; from iscm_ros.tools.sweep import main; '
            "status = main(['--json', '--csv', sys.argv[1]]); "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'; "
            'sys.exit(status)')
    env = dict(os.environ)
    env['PYTHONPATH'] = REPO + os.pathsep + env.get('PYTHONPATH', '')
    result = subprocess.run([sys.executable, '-c', code, str(tmp_path / 'a.csv')],
                            cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)['sweep']['samples'] == 501
    result = _subprocess('--samples', '3')
    assert result.returncode == 0, result.stderr
    assert 'limit positions' in result.stdout


def test_plot_writes_png(tmp_path, capsys):
    path = tmp_path / 'sweep.png'
    status, _, err = _run(['--plot', str(path), '--samples', '201'], capsys)
    assert status == 0, err
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert 20_000 < len(data) < 3_000_000
    # IHDR: width and height (big-endian) of a 3 x 2 grid figure.
    width, height = int.from_bytes(data[16:20], 'big'), int.from_bytes(data[20:24], 'big')
    assert width > 600 and height > 600


def test_animate_writes_gif(tmp_path, capsys):
    path = tmp_path / 'revolution.gif'
    status, _, err = _run(['--animate', str(path), '--samples', '2'], capsys)
    assert status == 0, err
    data = path.read_bytes()
    assert data[:6] in (b'GIF89a', b'GIF87a')
    assert 10_000 < len(data) < 1_500_000
    from PIL import Image
    with Image.open(path) as image:
        assert 36 <= image.n_frames <= 60


def test_mechanism_figure_writes_png(tmp_path):
    from iscm_ros.tools.figures import save_mechanism_figure
    path = tmp_path / 'mechanism.png'
    save_mechanism_figure(str(path), Geometry(assembly_branch='negative'))
    assert path.read_bytes()[:8] == PNG_MAGIC
