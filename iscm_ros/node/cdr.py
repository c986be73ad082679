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
Pre-serialised JointState and Float64 messages (XCDR1, little endian).

Publishing bytes skips rclpy's per-publish conversion of the Python message
into a C struct and its serialisation: one ``struct.pack`` per message
instead.  The layout is fixed by the ROS 2 IDL of the two types: for
JointState the stamp, the (constant) frame id and joint names, then
position and velocity as one double per joint each and an empty effort.
:func:`packers_agree` checks the bytes against rclpy's own deserialisation,
so a middleware with another encoding falls back to typed publishing.
"""

from __future__ import annotations

import struct
from typing import Callable, Sequence

#: Encapsulation header: plain CDR, little endian (rmw_fastrtps and rmw_cyclonedds).
CDR_LE = b'\x00\x01\x00\x00'
_FLOAT64 = struct.Struct('<4sd')
#: ``pack(sec, nanosec, positions, velocities) -> bytes``, one position and velocity per joint.
JointStatePacker = Callable[[int, int, Sequence[float], Sequence[float]], bytes]


def pack_float64(value: float) -> bytes:
    """Return a std_msgs/Float64 with ``data = value``, serialised."""
    return _FLOAT64.pack(CDR_LE, value)


def _string(text: str) -> bytes:
    data = text.encode() + b'\0'
    return struct.pack('<I', len(data)) + data


def _padding(offset: int, alignment: int) -> bytes:
    """Zero bytes that align ``offset`` (counted from the data start) to ``alignment``."""
    return bytes(-offset % alignment)


def joint_state_packer(frame_id: str, names: Sequence[str]) -> JointStatePacker:
    """
    Return the :data:`JointStatePacker` of a JointState with these joint ``names``.

    Offsets are counted from the start of the data, after the 4-byte encapsulation.
    """
    count = len(names)
    if count == 0:
        raise ValueError('a JointState packer needs at least one joint name')
    body = bytearray(_string(frame_id))  # after the 8 bytes of the stamp
    body += _padding(8 + len(body), 4)
    body += struct.pack('<I', count)
    for name in names:
        body += _string(name)
        body += _padding(8 + len(body), 4)
    body += struct.pack('<I', count)  # length of position
    # position (8-aligned), length of velocity, velocity (8-aligned), empty effort.
    layout = struct.Struct(f'<4siI{len(body)}s{-(8 + len(body)) % 8}x{count}dI4x{count}dI')
    constant = bytes(body)

    def pack(sec: int, nanosec: int, positions: Sequence[float],
             velocities: Sequence[float]) -> bytes:
        return layout.pack(CDR_LE, sec, nanosec, constant, *positions, count, *velocities, 0)
    return pack


def packers_agree(pack_joint_state: JointStatePacker, names: Sequence[str]) -> bool:
    """Return True when rclpy deserialises our bytes into the intended messages."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    positions = [float(k) for k in range(1, len(names) + 1)]
    velocities = [-value for value in positions]
    try:
        joint_state = deserialize_message(pack_joint_state(5, 7, positions, velocities),
                                          JointState)
        number = deserialize_message(pack_float64(-2.5), Float64)
    except Exception:  # noqa: B902 - any failure means: publish typed messages
        return False
    return ((joint_state.header.stamp.sec, joint_state.header.stamp.nanosec,
             joint_state.header.frame_id) == (5, 7, '')
            and list(joint_state.name) == list(names)
            and list(joint_state.position) == positions
            and list(joint_state.velocity) == velocities
            and len(joint_state.effort) == 0 and number.data == -2.5)
