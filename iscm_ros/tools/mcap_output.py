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
``--mcap PATH`` of the offline tools: their samples as the topics a node would publish.

:func:`write_state_mcap` writes, for each sample k, what a node's tick publishes: one
``sensor_msgs/msg/JointState`` on ``joint_states`` (names, positions, velocities from the
named state fields) and one ``std_msgs/msg/Float64`` per float topic, every message with
log and publish time = the sample's simulated stamp, the JointState's ``header.stamp``
too; QoS metadata as the node offers them (reliable, volatile, depth 10).  Serialised by
``mcap-ros2-support`` (no rclpy), written by :class:`~iscm_ros.tools.mcap_format.McapWriter`.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from iscm_ros.interface import JOINT_STATES_TOPIC, STATE_QOS_DEPTH
from iscm_ros.tools.cli import ToolFailure
from iscm_ros.tools.mcap_format import cdr_serializer, McapError, McapWriter, state_profile
import numpy as np
from numpy.typing import NDArray

JOINT_STATE = 'sensor_msgs/msg/JointState'
FLOAT64 = 'std_msgs/msg/Float64'


def topic_name(namespace: str, topic: str) -> str:
    """Return ``topic`` under ``namespace`` as an absolute name."""
    return '/' + '/'.join(part for part in (namespace.strip('/'), topic) if part)


def stamps_ns(times: NDArray[np.float64]) -> list[int]:
    """Return the times [s] as stamps [ns], rounded to the nanosecond."""
    return [round(t * 1e9) for t in np.asarray(times, dtype=np.float64).tolist()]


def write_state_mcap(path: str, times: NDArray[np.float64],
                     states: Mapping[str, NDArray[np.float64]],
                     float_topics: Sequence[str], joint_names: Sequence[str] = (),
                     position_fields: Sequence[str] = (),
                     velocity_fields: Sequence[str] = (), namespace: str = '') -> int:
    """
    Write the samples as a node's ticks to the MCAP file ``path``; return the messages.

    ``float_topics`` name both the topic and its state field; with ``joint_names`` a
    JointState per sample comes first (positions from ``position_fields``, velocities from
    ``velocity_fields``, which may be empty).  ``namespace`` prefixes every topic.  A
    message type not found (no ament index: ``AMENT_PREFIX_PATH``) is a
    :class:`~iscm_ros.tools.cli.ToolFailure`, one line.
    """
    try:
        return _write_state_mcap(path, times, states, float_topics, joint_names,
                                 position_fields, velocity_fields, namespace)
    except McapError as error:
        raise ToolFailure(f'--mcap: {error}') from None


def _write_state_mcap(path: str, times: NDArray[np.float64],
                      states: Mapping[str, NDArray[np.float64]], float_topics: Sequence[str],
                      joint_names: Sequence[str], position_fields: Sequence[str],
                      velocity_fields: Sequence[str], namespace: str) -> int:
    stamps = stamps_ns(times)
    qos = [state_profile(STATE_QOS_DEPTH)]
    float_columns = [np.asarray(states[name], dtype=np.float64).tolist()
                     for name in float_topics]
    with open(path, 'wb') as stream, McapWriter(stream) as writer:
        channels = []
        if joint_names:
            joint_channel = writer.add_channel(topic_name(namespace, JOINT_STATES_TOPIC),
                                               JOINT_STATE, qos)
            encode_joints = cdr_serializer(JOINT_STATE)
            positions = np.column_stack([states[name] for name in position_fields]).tolist()
            velocities = (np.column_stack([states[name] for name in velocity_fields]).tolist()
                          if velocity_fields else [[] for _ in stamps])
        for topic in float_topics:
            channels.append(writer.add_channel(topic_name(namespace, topic), FLOAT64, qos))
        encode_float = cdr_serializer(FLOAT64)
        for k, stamp in enumerate(stamps):
            if joint_names:
                sec, nanosec = divmod(stamp, 1_000_000_000)
                writer.write(joint_channel, encode_joints({
                    'header': {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': ''},
                    'name': list(joint_names), 'position': positions[k],
                    'velocity': velocities[k], 'effort': []}), stamp)
            for channel, column in zip(channels, float_columns):
                writer.write(channel, encode_float({'data': column[k]}), stamp)
        return writer.messages
