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

"""Tests of the iscm-suspension command-line tool (iscm_ros.tools.suspension_sweep)."""

import csv
import json
import os
import subprocess
import sys

from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.tools.suspension_sweep import main
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config', 'macpherson.yaml')
HEADER = ('wheel_travel,lower_arm_angle,strut_length,motion_ratio,camber_angle,camber_gain,'
          'half_track,track_change,instant_center_y,instant_center_z,roll_center_height,'
          'kingpin_inclination,scrub_radius')
TABLE_HEADER = 'strut_length,wheel_travel,lower_arm_angle,camber_angle,motion_ratio'
CORNER = load_corner_file(CONFIG)[0].corner


def _run(argv, capsys):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _read_csv(path):
    with open(path, encoding='utf-8') as stream:
        header = stream.readline().rstrip('\n')
        rows = [[float(value) for value in row] for row in csv.reader(stream)]
    return header, np.array(rows)


def test_csv_header_and_rows_are_the_library_at_evenly_spaced_travel(tmp_path, capsys):
    path = str(tmp_path / 'sweep.csv')
    status, out, err = _run(['--params-file', CONFIG, '--csv', path, '--samples', '17'],
                            capsys)
    assert status == 0, err
    assert 'mean motion ratio' in out
    header, rows = _read_csv(path)
    assert header == HEADER
    assert rows.shape == (17, 13)
    np.testing.assert_allclose(rows[:, 0], np.linspace(-0.08, 0.08, 17), atol=1e-15)
    for row in rows[::4]:
        state = CORNER.state_at_wheel_travel(float(row[0]))
        np.testing.assert_allclose(row, list(state), rtol=0, atol=1e-13)


def test_table_is_evenly_spaced_in_strut_length_and_inverts_it(tmp_path, capsys):
    path = str(tmp_path / 'table.csv')
    status, _, err = _run(['--params-file', CONFIG, '--table', path, '--samples', '11'],
                          capsys)
    assert status == 0, err
    header, rows = _read_csv(path)
    assert header == TABLE_HEADER
    shortest, longest = CORNER.strut_length_range
    np.testing.assert_allclose(rows[:, 0], np.linspace(shortest, longest, 11), atol=1e-15)
    assert np.all(np.diff(rows[:, 1]) < 0.0)  # longer strut, lower wheel
    for strut, travel, angle, camber, ratio in rows:
        state = CORNER.state_at_wheel_travel(travel)
        assert state.strut_length == pytest.approx(strut, abs=1e-12)
        assert (state.lower_arm_angle, state.camber_angle, state.motion_ratio) == \
            pytest.approx((angle, camber, ratio), abs=1e-10)


def test_json_summary(capsys):
    status, out, err = _run(['--params-file', CONFIG, '--json', '--travel-min', '-0.05',
                             '--travel-max', '0.03', '--samples', '81'], capsys)
    assert status == 0, err
    summary = json.loads(out)
    assert summary['design'] == CORNER.state(0.0)._asdict()
    assert summary['sweep'] == {'travel_min': -0.05, 'travel_max': 0.03, 'samples': 81}
    low, high = CORNER.state_at_wheel_travel(-0.05), CORNER.state_at_wheel_travel(0.03)
    assert summary['mean_motion_ratio'] == pytest.approx(
        (low.strut_length - high.strut_length) / 0.08, rel=1e-12)
    assert summary['ranges']['strut_length']['min'] == pytest.approx(high.strut_length)
    assert summary['ranges']['strut_length']['min_wheel_travel'] == pytest.approx(0.03)
    assert summary['iscm']['slider_offset'] == CORNER.slider_offset
    assert summary['side'] == 'left'


def test_plot_writes_a_png(tmp_path, capsys):
    path = tmp_path / 'sheet.png'
    status, _, err = _run(['--params-file', CONFIG, '--plot', str(path), '--samples', '21'],
                          capsys)
    assert status == 0, err
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_a_sweep_beyond_the_configured_travel_is_checked_and_solved(capsys):
    status, out, err = _run(['--params-file', CONFIG, '--json', '--travel-max', '0.1'], capsys)
    assert status == 0, err
    assert json.loads(out)['sweep']['travel_max'] == 0.1


@pytest.mark.parametrize('argv, start', [
    (['--travel-max', '0.9'], '--travel-max = 0.9 m: the corner reaches at most'),
    (['--travel-min', '-0.9'], '--travel-min = -0.9 m: the corner reaches at most'),
    (['--travel-min', '0.02', '--travel-max', '0.01'], '--travel-min = 0.02 m, --travel-max'),
    (['--travel-max', 'nan'], '--travel-max = nan m: must be finite'),
    (['--samples', '1'], '--samples = 1: must be within'),
    (['--samples', 'x'], "argument --samples: invalid int value: 'x'"),
])
def test_bad_options_exit_2_with_one_line(argv, start, capsys):
    status, out, err = _run(['--params-file', CONFIG, *argv], capsys)
    assert status == 2 and out == ''
    assert err.startswith(f'iscm-suspension: error: {start}') and err.count('\n') == 1


def test_bad_hardpoints_exit_2_naming_the_hardpoint(tmp_path, capsys):
    text = open(CONFIG, encoding='utf-8').read().replace(
        'strut_bottom: [0.596, 0.405]', 'strut_bottom: [0.530, 0.820]')
    path = tmp_path / 'bad.yaml'
    path.write_text(text, encoding='utf-8')
    status, _, err = _run(['--params-file', str(path)], capsys)
    assert status == 2
    assert err.startswith('iscm-suspension: error: hardpoints.strut_bottom = [0.53, 0.82] '
                          'coincides with hardpoints.strut_top')
    assert 'strut axis has zero length' in err and err.count('\n') == 1


def test_missing_file_and_missing_option(tmp_path, capsys):
    status, _, err = _run(['--params-file', str(tmp_path / 'none.yaml')], capsys)
    assert status == 2 and 'none.yaml' in err and err.count('\n') == 1
    status, _, err = _run([], capsys)
    assert status == 2 and '--params-file' in err


def test_the_console_script_module_runs(tmp_path):
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get('PYTHONPATH', ''))
    result = subprocess.run([sys.executable, '-m', 'iscm_ros.tools.suspension_sweep',
                             '--params-file', CONFIG, '--samples', '5'], cwd=REPO, env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert 'roll_center_height' in result.stdout
