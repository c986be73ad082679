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

"""
iscm-ride run as a user runs it: the installed console script in its own process.

Checks the contract of issue 20: the JSON keys, the CSV header and rows, the figures,
and bad input (exit 2, one ``iscm-ride: error:`` line with the rule, no traceback, no
CSV left behind); a run that leaves the travel range exits 1 naming time and travel.
Each run starts a Python with SciPy (about 1 s on a quiet core): the variants of a
check already made once are marked slow.
"""

import csv
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config', 'quarter_car.yaml')
BUMP = os.path.join(REPO, 'config', 'quarter_car_bump.yaml')
ISO = os.path.join(REPO, 'config', 'quarter_car_iso.yaml')
HEADER = ('time,road_height,body_heave,body_velocity,body_acceleration,wheel_travel,'
          'strut_length,strut_velocity,strut_force,spring_force,damper_force,tyre_force,'
          'camber_angle,half_track')


def command():
    """Return the iscm-ride executable next to this interpreter (the venv's), else on PATH."""
    script = os.path.join(os.path.dirname(sys.executable), 'iscm-ride')
    found = script if os.path.exists(script) else shutil.which('iscm-ride')
    assert found, 'iscm-ride is not installed (pip install . or colcon build)'
    return [found]


def ride(*argv, cwd=None):
    """Run iscm-ride; return (status, stdout, stderr)."""
    result = subprocess.run(command() + list(argv), cwd=cwd or REPO, capture_output=True,
                            text=True, timeout=120)
    return result.returncode, result.stdout, result.stderr


def test_json_summary_has_every_key_of_the_contract():
    status, out, err = ride('--params-file', BUMP, '--duration', '1.0', '--rate', '500',
                            '--json')
    assert status == 0, err
    summary = json.loads(out)
    assert set(summary) == {'static', 'modes', 'wheel_rate', 'ride_rate', 'metrics'}
    assert set(summary['static']) == {'body_heave', 'wheel_travel', 'strut_length',
                                      'spring_force', 'tyre_force'}
    assert [set(mode) for mode in summary['modes']] == [{'frequency', 'damping_ratio'}] * 2
    assert summary['modes'][0]['frequency'] < summary['modes'][1]['frequency']
    assert set(summary['metrics']) == {
        'body_acceleration_rms', 'weighted_acceleration_rms', 'tyre_load_rms_ratio',
        'wheel_travel_min', 'wheel_travel_max', 'lift_off_fraction'}
    assert summary['static']['body_heave'] == 0.0  # free_length omitted: design = rest
    assert summary['static']['tyre_force'] == pytest.approx(444.0 * 9.80665)
    assert 0.0 < summary['ride_rate'] < summary['wheel_rate']
    metrics = summary['metrics']
    assert metrics['wheel_travel_min'] < 0.0 < metrics['wheel_travel_max']
    assert 0.0 < metrics['weighted_acceleration_rms'] < metrics['body_acceleration_rms']
    assert all(math.isfinite(v) for v in metrics.values())


def test_csv_history_header_rows_and_figures(tmp_path):
    path, plot, response = tmp_path / 'run.csv', tmp_path / 'h.png', tmp_path / 'f.png'
    status, out, err = ride('--params-file', ISO, '--duration', '0.5', '--rate', '200',
                            '--csv', str(path), '--plot', str(plot),
                            '--frequency-response', str(response))
    assert status == 0, err
    assert 'mode 1:' in out and 'wheel_rate' in out
    with open(path, encoding='utf-8') as stream:
        rows = list(csv.reader(stream))
    assert ','.join(rows[0]) == HEADER
    assert len(rows) == 1 + 101  # t = k / rate, k = 0 ... 100
    times = [float(row[0]) for row in rows[1:]]
    assert times[:3] == [0.0, 0.005, 0.01] and times[-1] == pytest.approx(0.5)
    first = dict(zip(rows[0], map(float, rows[1])))
    assert first['road_height'] == 0.0 and first['body_velocity'] == 0.0
    assert first['tyre_force'] == pytest.approx(444.0 * 9.80665)
    for figure in (plot, response):
        assert figure.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert sorted(os.listdir(tmp_path)) == ['f.png', 'h.png', 'run.csv']  # no temporary left


def bad_file(tmp_path, old, new):
    text = open(CONFIG, encoding='utf-8').read()
    assert old in text
    path = tmp_path / 'bad.yaml'
    path.write_text(text.replace(old, new), encoding='utf-8')
    return str(path)


@pytest.mark.parametrize('change, start', [
    (('sprung_mass: 400.0', 'sprung_mass: 400'),
     'quarter_car.sprung_mass = 400 kg: must be a double, write 400.0'),
    pytest.param(('rate: 250000.0', 'rate: -250000.0'),
                 'tyre.rate = -250000.0 N/m: must be > 0.0', marks=pytest.mark.slow),
    pytest.param(('profile: flat', 'profile: gravel'),
                 "road.profile = 'gravel': must be one of flat", marks=pytest.mark.slow),
])
def test_bad_parameters_exit_2_with_the_rule_and_no_csv(tmp_path, change, start):
    path = tmp_path / 'out.csv'
    status, out, err = ride('--params-file', bad_file(tmp_path, *change), '--csv', str(path),
                            '--duration', '0.1')
    assert status == 2 and out == ''
    assert err.startswith(f'iscm-ride: error: {start}') and err.count('\n') == 1, err
    assert 'Traceback' not in err and not path.exists()


@pytest.mark.parametrize('argv, start', [
    (['--duration', '0'], '--duration = 0.0 s: must be > 0'),
    pytest.param(['--rate', 'nan'], '--rate = nan Hz: must be > 0', marks=pytest.mark.slow),
    pytest.param(['--rate', 'x'], "argument --rate: invalid float value: 'x'",
                 marks=pytest.mark.slow),
])
def test_bad_options_exit_2_with_one_line(tmp_path, argv, start):
    path = tmp_path / 'out.csv'
    status, out, err = ride('--params-file', CONFIG, '--csv', str(path), *argv)
    assert status == 2 and out == '' and not path.exists()
    assert err.startswith(f'iscm-ride: error: {start}') and err.count('\n') == 1, err


def test_leaving_the_travel_range_exits_1_naming_time_and_travel(tmp_path):
    config = bad_file(tmp_path, 'profile: flat', 'profile: bump\n      height: 0.15\n'
                      '      length: 1.0\n      speed: 5.0\n      start: 0.0')
    path = tmp_path / 'out.csv'
    status, out, err = ride('--params-file', config, '--csv', str(path), '--duration', '1.0')
    assert status == 1 and out == '' and not path.exists()
    assert err.startswith('iscm-ride: error: at t = 0.') and 'travel.bump = 0.08 m' in err
    assert err.count('\n') == 1


@pytest.mark.slow
def test_csv_road_longer_run_than_the_file_is_refused(tmp_path):
    road = tmp_path / 'road.csv'
    road.write_text('time,height\n0.0,0.0\n0.5,0.01\n1.0,0.0\n', encoding='utf-8')
    config = bad_file(tmp_path, 'profile: flat', f'profile: csv\n      file: {road}')
    status, _, err = ride('--params-file', config, '--duration', '2.0')
    assert status == 2
    assert err.startswith('iscm-ride: error: --duration = 2.0 s: the road ends at t = 1.0 s')


def test_mcap_holds_the_road_mode_topics_of_the_csv_history(tmp_path):
    """--mcap: read back by rosbags (its own CDR reader, the file's own definitions)."""
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores

    status, _, err = ride('--params-file', BUMP, '--duration', '0.5', '--rate', '200',
                          '--csv', str(tmp_path / 'ride.csv'), '--mcap',
                          str(tmp_path / 'ride.mcap'))
    assert status == 0, err
    with open(tmp_path / 'ride.csv', newline='') as stream:
        rows = list(csv.DictReader(stream))
    with AnyReader([Path(tmp_path / 'ride.mcap')],
                   default_typestore=get_typestore(Stores.EMPTY)) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        values = {}
        for connection, log_time, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            values.setdefault(connection.topic, []).append((log_time, message))
    assert topics['/joint_states'] == 'sensor_msgs/msg/JointState'
    for topic in ('strut_length', 'strut_velocity', 'wheel_travel', 'camber_angle',
                  'half_track', 'body_heave', 'body_velocity', 'body_acceleration',
                  'tyre_force', 'strut_force', 'road_height'):
        assert topics[f'/{topic}'] == 'std_msgs/msg/Float64'
        got = values[f'/{topic}']
        assert len(got) == len(rows), topic
        for (log_time, message), row in zip(got, rows):
            assert log_time == round(float(row['time']) * 1e9)
            assert message.data == pytest.approx(float(row[topic]), abs=1e-9), topic
    for (_, joints), row in zip(values['/joint_states'], rows):
        assert list(joints.name) == ['lower_arm_joint', 'strut_top_joint', 'strut_joint']
        assert joints.position[2] == pytest.approx(float(row['strut_length']), abs=1e-12)
        assert joints.velocity[2] == pytest.approx(float(row['strut_velocity']), abs=1e-12)


def test_mcap_without_the_message_definitions_is_one_line_and_no_file(tmp_path):
    # Without the ament index (AMENT_PREFIX_PATH) the types' definitions cannot be read.
    out = tmp_path / 'run.mcap'
    env = {k: v for k, v in os.environ.items() if k != 'AMENT_PREFIX_PATH'}
    result = subprocess.run([*command(), '--params-file', BUMP, '--duration', '0.1', '--mcap',
                             str(out)], capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 1
    assert result.stderr.splitlines() == [
        "iscm-ride: error: --mcap: message type 'sensor_msgs/msg/JointState': package "
        "'sensor_msgs' is not in the ament index (AMENT_PREFIX_PATH)"], result.stderr
    assert os.listdir(tmp_path) == []
