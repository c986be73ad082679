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
A recorded joint from an MCAP file, for ``iscm-replay`` (as from a CSV).

:func:`load_recording` reads a CSV (:func:`iscm_ros.tools.recording.read_recording`) or,
for a file that starts with the MCAP magic, the joint from its channels:

1. a ``sensor_msgs/msg/JointState`` channel whose messages name the joint (the
   ``drive_joint_states`` channel first, then ``joint_states``, then any other): each such
   message is a row, time = ``header.stamp``, position = the joint's entry;
2. else, for the strut joint, a ``std_msgs/msg/Float64`` channel ``.../strut_length``
   (what macpherson_node and ``iscm-suspension --mcap`` write): time = the message's
   publish time.

Decoded by ``mcap-ros2-support`` from the file's own schemas (no rclpy).  Times are the
stamps in seconds from the first row's (taken in integer nanoseconds, so a replay of a
replay's recording is exact to the nanosecond); they must increase strictly, as in a CSV.
"""

from __future__ import annotations

from typing import Any, Optional

from iscm_ros.interface import DRIVE_TOPIC, JOINT_STATES_TOPIC, MACPHERSON_JOINT_NAMES
from iscm_ros.tools.recording import read_recording, Recording, RecordingError
import numpy as np

#: The first bytes of every MCAP file.
MAGIC = b'\x89MCAP0\r\n'
JOINT_STATE = 'sensor_msgs/msg/JointState'
FLOAT64 = 'std_msgs/msg/Float64'
STRUT_JOINT = MACPHERSON_JOINT_NAMES[2]
STRUT_LENGTH_TOPIC = 'strut_length'


def is_mcap(path: str) -> bool:
    """Return whether ``path`` starts with the MCAP magic (False if it cannot be read)."""
    try:
        with open(path, 'rb') as stream:
            return stream.read(len(MAGIC)) == MAGIC
    except OSError:
        return False


def load_recording(path: str, joint: str = STRUT_JOINT) -> Recording:
    """Return the recording of ``joint`` in ``path`` (CSV or MCAP); raise RecordingError."""
    return read_mcap_recording(path, joint) if is_mcap(path) else read_recording(path)


def _rank(topic: str) -> int:
    name = topic.rsplit('/', 1)[-1]
    return {DRIVE_TOPIC: 0, JOINT_STATES_TOPIC: 1}.get(name, 2)


def joint_state_channels(channels: list[Any]) -> list[Any]:
    """Return JointState channels in the order a joint is looked for: drive, state, others."""
    return sorted(channels, key=lambda c: (_rank(c.topic), c.topic))


def _joint_rows(reader: Any, channels: list[Any], joint: str) -> list[tuple[int, float]]:
    for channel in joint_state_channels(channels):
        rows = []
        for _, _, _, message in reader.iter_decoded_messages(topics=[channel.topic]):
            if joint in message.name:
                index = list(message.name).index(joint)
                stamp = message.header.stamp
                rows.append((stamp.sec * 1_000_000_000 + stamp.nanosec,
                             float(message.position[index])))
        if rows:
            return rows
    return []


def read_mcap_recording(path: str, joint: str = STRUT_JOINT) -> Recording:
    """Read ``joint`` from the MCAP file ``path`` (see the module); raise RecordingError."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    try:
        with open(path, 'rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            if summary is None:
                raise RecordingError(f'{path}: MCAP file without a summary (not closed?): '
                                     'recover it first')
            schemas = summary.schemas
            channels = list(summary.channels.values())

            def of_type(name: str) -> list[Any]:
                return [c for c in channels if schemas[c.schema_id].name == name]

            rows = _joint_rows(reader, of_type(JOINT_STATE), joint)
            source = f'the JointState entries of {joint!r}'
            if not rows and joint == STRUT_JOINT:
                strut = [c for c in of_type(FLOAT64)
                         if c.topic.rsplit('/', 1)[-1] == STRUT_LENGTH_TOPIC]
                rows = _float_rows(reader, strut)
                source = f'the Float64 channel {STRUT_LENGTH_TOPIC}'
    except OSError as error:
        raise RecordingError(f'{path}: cannot read ({error.strerror})') from None
    except (McapError, ValueError, KeyError) as error:
        if isinstance(error, RecordingError):
            raise
        raise RecordingError(f'{path}: not a readable MCAP file ({error})') from None
    if not rows:
        topics = ', '.join(sorted(f'{c.topic} ({schemas[c.schema_id].name})'
                                  for c in channels)) or 'none'
        raise RecordingError(f'{path}: no JointState channel names {joint!r}'
                             + (f' and no Float64 {STRUT_LENGTH_TOPIC} channel'
                                if joint == STRUT_JOINT else '') + f'; channels: {topics}')
    return _checked(path, source, rows, joint)


def _float_rows(reader: Any, channels: list[Any]) -> list[tuple[int, float]]:
    if not channels:
        return []
    topic = sorted(channels, key=lambda c: c.topic)[0].topic
    return [(message.publish_time, float(decoded.data))
            for _, _, message, decoded in reader.iter_decoded_messages(topics=[topic])]


def _checked(path: str, source: str, rows: list[tuple[int, float]],
             column: Optional[str]) -> Recording:
    # Times [ns] from the first row's, exact as integers, then seconds: a wall-clock stamp
    # (1.7e9 s) as a float would round the spacing to 0.24 us.
    times = np.array([stamp - rows[0][0] for stamp, _ in rows], dtype=np.float64) * 1e-9
    positions = np.array([position for _, position in rows], dtype=np.float64)
    if times.size < 2:
        raise RecordingError(f'{path}: {times.size} row(s) in {source}: a recording needs '
                             'at least 2')
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(positions))):
        raise RecordingError(f'{path}: {source}: a value is not finite')
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        k = int(np.argmax(steps <= 0.0)) + 1
        raise RecordingError(f'{path}: {source}: message {k + 1} at {times[k]!r} s is not '
                             f'after {times[k - 1]!r} s: times must increase')
    return Recording(column or 'position', times, positions)
