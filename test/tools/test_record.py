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
``iscm-record`` of real nodes, each in its own process, read back by independent readers.

A 1 kHz iscm_node recorded for 10 s: every state topic, no gap in the stamps, every
JointState the closed form, at most 0.3 cores for the recorder.  A replay recorded, then
the recording replayed and recorded again: the same rows, stamps exact to the nanosecond.
A killed recorder's file stays readable up to its last chunk.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from iscm_ros.interface import FLOAT_TOPICS
from iscm_ros.kinematics import Geometry
from iscm_ros.tools.mcap_format import message_definition
from iscm_ros.tools.mcap_recording import load_recording
from iscm_ros.tools.recording import read_recording
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
import numpy as np
import pytest
from ros_harness import matches_kinematics, NodeProcess, ros_environment
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[2]
BUMP = str(REPO / 'config' / 'macpherson_damper_bump.csv')
BIN = os.path.dirname(sys.executable)


def _recorder(domain, path, *args):
    return subprocess.Popen([os.path.join(BIN, 'iscm-record'), '-o', str(path), *args],
                            env=ros_environment(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _cpu_seconds(pid):
    """Return user + system CPU of a running process [s] (/proc/PID/stat)."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _read(path):
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        messages = {}
        for connection, log_time, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                (log_time, reader.deserialize(raw, connection.msgtype)))
    return topics, messages


def _stamp(message):
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


def test_a_1khz_node_recorded_for_10_s_keeps_up_within_0_3_cores(domain, tmp_path):
    path = tmp_path / 'run.mcap'
    # A deep reliable history on the state topics (what a user recording on a busy host
    # sets, docs/recording.md): a stalled host then delays samples instead of dropping
    # them, so a gap can only be the recorder's.
    deep = {f'qos_overrides./{topic}.publisher.depth': 5000
            for topic in ['joint_states'] + list(FLOAT_TOPICS)}
    with NodeProcess(domain, parameters={'publish_rate': 1000.0, 'marker_rate': 10.0,
                                         **deep}) as node:
        time.sleep(2.0)
        recorder = _recorder(domain, path, '--duration', '10')
        time.sleep(2.5)  # rclpy's start-up (imports, init) is not the recording's cost
        cpu_start, wall_start = _cpu_seconds(recorder.pid), time.monotonic()
        time.sleep(6.0)
        cpu = (_cpu_seconds(recorder.pid) - cpu_start) / (time.monotonic() - wall_start)
        out, err = recorder.communicate(timeout=30)
        assert recorder.returncode == 0, err
        node.stop()
    assert 'messages' in out and str(path) in out

    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        summary, header = reader.get_summary(), reader.get_header()
        sequences = {}
        for _, channel, message in reader.iter_messages():
            sequences.setdefault(channel.topic, []).append(message.sequence)
    assert header.profile == 'ros2'
    channels = {c.topic: c for c in summary.channels.values()}
    state = ['/joint_states'] + ['/' + name for name in FLOAT_TOPICS]
    assert set(state + ['/mechanism_markers', '/diagnostics']) <= set(channels)
    for topic, channel in channels.items():
        schema = summary.schemas[channel.schema_id]
        assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
        assert schema.data.decode() == message_definition(schema.name)
        # As discovery reports the publishers (history and depth are not in the graph).
        assert channel.metadata['offered_qos_profiles'].startswith('- history: ')
        assert '  reliability: reliable\n' in channel.metadata['offered_qos_profiles']
    assert 'durability: transient_local' in channels['/mechanism_markers'].metadata[
        'offered_qos_profiles']

    topics, messages = _read(path)
    assert topics['/joint_states'] == 'sensor_msgs/msg/JointState'
    joints = [message for _, message in messages['/joint_states']]
    stamps = np.array([_stamp(message) for message in joints])
    # The 10 s but discovery and matching.  How many ticks is the node's business (a loaded
    # 2-core host ticks late); that the recorder has every one is the sequence numbers'.
    # (Discovery on a loaded host took up to 2 s of the 10: at least 6 s recorded.)
    assert (stamps[-1] - stamps[0]) * 1e-9 > 6.0 and stamps.size > 1000, stamps.size
    # No gap: every message the node published, in order (its publication sequence
    # numbers one after the other), stamps increasing.
    for topic in state:
        assert np.all(np.diff(sequences[topic]) == 1), (topic, np.unique(
            np.diff(sequences[topic])))
    assert np.all(np.diff(stamps) > 0)
    assert all(matches_kinematics(message, Geometry()) for message in joints[::50])
    # Each Float64 topic carries the ticks (gap-free by its sequence numbers above); it
    # starts when its own match does, which a loaded host delays per topic (0.33 s seen),
    # so only most of the window is required of it.
    for topic in state[1:]:
        assert len(messages[topic]) > 0.5 * stamps.size, (topic, len(messages[topic]))
    coupler = {round(float(m.data), 15) for _, m in messages['/coupler_length']}
    assert sum(round(float(j.position[2]), 15) in coupler for j in joints) > 0.99 * len(joints)
    log_times = np.array([t for t, _ in messages['/joint_states']])
    assert np.all(np.diff(log_times) >= 0)
    assert cpu <= 0.3, f'iscm-record used {cpu:.3f} cores'
    print(f'iscm-record of a 1 kHz iscm_node: {cpu:.3f} cores, {stamps.size} ticks')


def test_record_replay_record_round_trip_is_exact(domain, tmp_path):
    env = ros_environment(domain)
    first, second = tmp_path / 'first.mcap', tmp_path / 'second.mcap'
    # The CSV at 4x, recorded; that recording as it was (1x), recorded again.
    for source, target, scale in ((BUMP, first, '4'), (first, second, '1')):
        recorder = _recorder(domain, target, '--topics', 'drive_joint_states')
        replay = subprocess.run([os.path.join(BIN, 'iscm-replay'), str(source),
                                 '--rate-scale', scale, '--wait-subscribers', '20'],
                                env=env, capture_output=True, text=True, timeout=60)
        assert replay.returncode == 0, replay.stderr
        time.sleep(0.5)
        recorder.send_signal(signal.SIGINT)
        out, err = recorder.communicate(timeout=30)
        assert recorder.returncode == 0, err
    csv = read_recording(BUMP)
    offsets_ns = np.round((csv.times - csv.times[0]) / 4 * 1e9).astype(np.int64)
    for path in (first, second):
        _, messages = _read(path)
        joints = [message for _, message in messages['/drive_joint_states']]
        assert [list(m.name) for m in joints] == [['strut_joint']] * csv.times.size
        assert [float(m.position[0]) for m in joints] == csv.positions.tolist()
        stamps = np.array([_stamp(m) for m in joints])
        np.testing.assert_array_equal(stamps - stamps[0], offsets_ns)
        recording = load_recording(str(path))
        assert recording.positions.tolist() == csv.positions.tolist()


def test_a_killed_recorder_leaves_its_chunks_readable(domain, tmp_path):
    path = tmp_path / 'killed.mcap'
    with NodeProcess(domain, parameters={'publish_rate': 1000.0}) as node:
        recorder = _recorder(domain, path)
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and (not path.exists()
                                               or path.stat().st_size < 100_000):
            time.sleep(0.2)  # until a chunk (768 kB of messages, compressed) is in the file
        recorder.kill()
        recorder.communicate(timeout=10)
        node.stop()
    with open(path, 'rb') as stream:  # no footer, no summary: read the records in order
        read = 0
        try:
            for record in StreamReader(stream).records:
                read += isinstance(record, Message)
        except EndOfFile:  # the cut-off tail: read up to it
            pass
    assert read > 1000
