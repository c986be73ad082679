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
The recording figure (docs/images/recording_replay.png) of an MCAP file, ROS-free.

An ``iscm-ride --mcap`` file holds macpherson_node's road-mode topics, each sample's
messages at its stamp: the strut joint of its ``joint_states`` (header.stamp) and the
``strut_length`` Float64 (publish time) land on the same times with the same values, the
outputs equal the CSV of the same run, and the figure is written.  A file without the
corner's channels is refused in one line naming them, and no figure is left behind.  In a
file of two corners the outputs come from the input's namespace, and a JointState naming
the strut joint without its position is skipped.
"""

import csv
import os
import subprocess
import sys

from iscm_ros.tools.mcap_format import cdr_serializer, McapWriter
from iscm_ros.tools.recording_figure import read_replay_recording, STRUT_JOINT
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.dirname(sys.executable)
PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def _figure(*args):
    return subprocess.run([sys.executable, '-m', 'iscm_ros.tools.recording_figure', *args],
                          cwd=REPO, capture_output=True, text=True, timeout=60)


def test_a_ride_recording_is_read_on_one_time_axis_and_plotted(tmp_path):
    mcap, table, png = tmp_path / 'ride.mcap', tmp_path / 'ride.csv', tmp_path / 'ride.png'
    made = subprocess.run([os.path.join(BIN, 'iscm-ride'), '--params-file',
                           os.path.join(REPO, 'config', 'quarter_car_bump.yaml'),
                           '--duration', '0.5', '--rate', '200', '--csv', str(table),
                           '--mcap', str(mcap)], capture_output=True, text=True, timeout=60)
    assert made.returncode == 0, made.stderr
    with open(table, newline='', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    recording = read_replay_recording(str(mcap))
    fed, strut = recording.strut_input, recording.outputs['strut_length']
    assert (fed.topic, strut.topic) == ('/joint_states', '/strut_length')
    np.testing.assert_array_equal(fed.times, strut.times)
    np.testing.assert_allclose(fed.values, strut.values, rtol=0.0, atol=1e-12)
    times = np.array([float(row['time']) for row in rows])
    np.testing.assert_allclose(strut.times, times - times[0], rtol=0.0, atol=1e-9)
    for name, series in recording.outputs.items():
        assert series.topic == f'/{name}'
        np.testing.assert_allclose(series.values, [float(row[name]) for row in rows],
                                   rtol=0.0, atol=1e-9)
    result = _figure(str(mcap), str(png))
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f'{mcap}: {len(rows)} inputs, {len(rows)} outputs -> {png}'
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_a_recording_without_the_corner_is_refused_naming_its_channels(tmp_path):
    mcap, png = tmp_path / 'sweep.mcap', tmp_path / 'sweep.png'
    made = subprocess.run([os.path.join(BIN, 'iscm-sweep'), '--samples', '20', '--mcap',
                           str(mcap)], capture_output=True, text=True, timeout=60)
    assert made.returncode == 0, made.stderr
    result = _figure(str(mcap), str(png))
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(
        f'python -m iscm_ros.tools.recording_figure: error: {mcap}: no JointState channel '
        f'naming {STRUT_JOINT!r}, no Float64 channel strut_length, no Float64 channel '
        'wheel_travel, no Float64 channel camber_angle; channels: /coupler_acceleration '
        '(std_msgs/msg/Float64), '), lines[0]
    assert not png.exists() and os.listdir(tmp_path) == ['sweep.mcap']


def _stamped_joint_state(ns, names, positions):
    sec, nanosec = divmod(ns, 1_000_000_000)
    return {'header': {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': ''},
            'name': names, 'position': positions, 'velocity': [], 'effort': []}


def test_outputs_are_read_from_the_input_namespace_and_short_joint_states_skipped(tmp_path):
    """Two corners in one file: the outputs beside the input's channel, whatever sorts first."""
    mcap = tmp_path / 'two.mcap'
    joint, value = cdr_serializer('sensor_msgs/msg/JointState'), cdr_serializer(
        'std_msgs/msg/Float64')
    with open(mcap, 'wb') as stream, McapWriter(stream) as writer:
        channels = {topic: writer.add_channel(topic, kind) for topic, kind in (
            ('/b/drive_joint_states', 'sensor_msgs/msg/JointState'),
            *((f'/{ns}/{name}', 'std_msgs/msg/Float64') for ns in 'ab'
              for name in ('strut_length', 'wheel_travel', 'camber_angle')))}
        for k in range(5):
            ns = 1_000_000_000 + k * 10_000_000
            # The first sample names the strut joint but carries no position: skipped.
            positions = [] if k == 0 else [0.5 + 0.001 * k]
            writer.write(channels['/b/drive_joint_states'],
                         joint(_stamped_joint_state(ns, [STRUT_JOINT], positions)), ns)
            for corner, offset in (('a', 10.0), ('b', 0.0)):
                for name in ('strut_length', 'wheel_travel', 'camber_angle'):
                    writer.write(channels[f'/{corner}/{name}'],
                                 value({'data': offset + 0.5 + 0.001 * k}), ns)
    recording = read_replay_recording(str(mcap))
    assert recording.strut_input.topic == '/b/drive_joint_states'
    np.testing.assert_allclose(recording.strut_input.values, [0.501, 0.502, 0.503, 0.504])
    for name, series in recording.outputs.items():
        assert series.topic == f'/b/{name}'
        assert np.all(series.values < 1.0)
