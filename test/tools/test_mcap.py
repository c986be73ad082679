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
The offline tools' ``--mcap`` files, read back by independent readers.

The ``mcap`` reader checks the container (ros2 profile, ros2msg schemas, cdr channels with
QoS metadata, chunk index, counts); ``rosbags`` deserialises every message from the file's
own schemas (an empty type store: a definition missing a dependency fails), and the values
and stamps are compared with the tool's CSV of the same run, exactly.
"""

import csv
import os
from pathlib import Path
import subprocess
import sys

from iscm_ros.interface import (DEFAULT_JOINT_NAMES, FLOAT_TOPICS, JOINT_POSITION_FIELDS,
                                JOINT_VELOCITY_FIELDS, MACPHERSON_FLOAT_TOPICS)
from iscm_ros.tools.mcap_format import message_definition, SEPARATOR
from iscm_ros.tools.mcap_recording import load_recording
from iscm_ros.tools.recording import RecordingError
from mcap.reader import make_reader
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores

REPO = Path(__file__).resolve().parents[2]
MACPHERSON = str(REPO / 'config' / 'macpherson.yaml')


def _tool(name, *args):
    bin_dir = os.path.dirname(sys.executable)
    return subprocess.run([os.path.join(bin_dir, name), *args], capture_output=True, text=True,
                          timeout=120, check=True)


def _csv(path):
    with open(path, encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    return {name: [float(row[name]) for row in rows] for name in rows[0]}


def _independent_read(path):
    """Return {topic: [(log_time, publish_time, message)]} read by rosbags from the schemas."""
    messages = {}
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        for connection, _, raw in reader.messages():
            messages.setdefault(connection.topic, [])
        for connection, log_time, raw in reader.messages():
            messages[connection.topic].append((log_time,
                                               reader.deserialize(raw, connection.msgtype)))
    return messages


def _container(path):
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        publish = {}
        for _, channel, message in reader.iter_messages():
            publish.setdefault(channel.topic, []).append((message.log_time,
                                                          message.publish_time))
    return header, summary, publish


def test_a_definition_embeds_every_dependency_once_as_rosbag2_does():
    text = message_definition('sensor_msgs/msg/JointState')
    blocks = text.split(SEPARATOR + '\n')
    assert 'std_msgs/Header header' in blocks[0]
    assert [block.splitlines()[0] for block in blocks[1:]] == [
        'MSG: std_msgs/msg/Header', 'MSG: builtin_interfaces/msg/Time']
    markers = message_definition('visualization_msgs/msg/MarkerArray')
    names = [line for line in markers.splitlines() if line.startswith('MSG: ')]
    assert len(names) == len(set(names)) and 'MSG: geometry_msgs/msg/Pose' in names


def test_sweep_mcap_is_what_iscm_node_publishes_read_by_independent_readers(tmp_path):
    mcap_path, csv_path = tmp_path / 'sweep.mcap', tmp_path / 'sweep.csv'
    _tool('iscm-sweep', '--samples', '301', '--duration', '0.3', '--csv', str(csv_path),
          '--mcap', str(mcap_path))
    expected = _csv(csv_path)
    stamps = [round(t * 1e9) for t in expected['time']]

    header, summary, times = _container(mcap_path)
    assert (header.profile, header.library) == ('ros2', 'iscm_ros')
    assert summary.chunk_indexes and all(index.message_index_length > 0
                                         for index in summary.chunk_indexes)
    topics = {channel.topic: channel for channel in summary.channels.values()}
    assert set(topics) == {'/joint_states'} | {'/' + name for name in FLOAT_TOPICS}
    for channel in topics.values():
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == 'cdr' and schema.encoding == 'ros2msg'
        assert schema.name == ('sensor_msgs/msg/JointState' if channel.topic == '/joint_states'
                               else 'std_msgs/msg/Float64')
        assert schema.data.decode() == message_definition(schema.name)
        assert 'reliability: reliable' in channel.metadata['offered_qos_profiles']
        assert summary.statistics.channel_message_counts[channel.id] == 301
    assert all(pairs == [(stamp, stamp) for stamp in stamps] for pairs in times.values())

    messages = _independent_read(mcap_path)
    joints = [message for _, message in messages['/joint_states']]
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in joints] == stamps
    assert all(list(m.name) == list(DEFAULT_JOINT_NAMES) for m in joints)
    for k, field in enumerate(JOINT_POSITION_FIELDS):
        assert [float(m.position[k]) for m in joints] == expected[field]
    for k, field in enumerate(JOINT_VELOCITY_FIELDS):
        assert [float(m.velocity[k]) for m in joints] == expected[field]
    for name in FLOAT_TOPICS:
        assert [float(m.data) for _, m in messages['/' + name]] == expected[name]


def test_suspension_mcap_carries_the_corner_outputs_and_replays_as_its_strut(tmp_path):
    mcap_path, csv_path = tmp_path / 'corner.mcap', tmp_path / 'corner.csv'
    _tool('iscm-suspension', '--params-file', MACPHERSON, '--samples', '41',
          '--csv', str(csv_path), '--mcap', str(mcap_path))
    expected = _csv(csv_path)
    messages = _independent_read(mcap_path)
    written = [name for name in MACPHERSON_FLOAT_TOPICS if name in expected]
    assert sorted(messages) == sorted('/' + name for name in written)
    assert 'strut_velocity' not in written  # a sweep over travel has no time
    for name in written:
        assert [float(m.data) for _, m in messages['/' + name]] == expected[name]
        assert [t for t, _ in messages['/' + name]] == [k * 10_000_000 for k in range(41)]
    recording = load_recording(str(mcap_path))
    assert recording.positions.tolist() == expected['strut_length']
    assert recording.times.tolist() == [k * 10_000_000 * 1e-9 for k in range(41)]


def test_an_mcap_without_the_joint_is_refused_naming_its_channels(tmp_path):
    mcap_path = tmp_path / 'sweep.mcap'
    _tool('iscm-sweep', '--samples', '11', '--mcap', str(mcap_path))
    with pytest.raises(RecordingError, match=r"no JointState channel names 'strut_joint'"
                       r'.*/joint_states \(sensor_msgs/msg/JointState\)'):
        load_recording(str(mcap_path))
    recording = load_recording(str(mcap_path), 'coupler_joint')
    assert recording.times.size == 11 and recording.column == 'coupler_joint'


def test_replay_of_an_unreadable_mcap_is_one_line_exit_2(tmp_path):
    mcap_path = tmp_path / 'cut.mcap'
    _tool('iscm-sweep', '--samples', '11', '--mcap', str(mcap_path))
    mcap_path.write_bytes(mcap_path.read_bytes()[:40])
    result = subprocess.run([os.path.join(os.path.dirname(sys.executable), 'iscm-replay'),
                             str(mcap_path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr.startswith(f'iscm-replay: error: {mcap_path}: ')
    assert len(result.stderr.strip().splitlines()) == 1
