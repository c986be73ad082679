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
Pre-serialised JointState and Float64 messages (XCDR1, little endian), both ways.

Publishing bytes skips rclpy's per-publish conversion of the Python message
into a C struct and its serialisation: one ``struct.pack`` per message
instead.  The layout is fixed by the ROS 2 IDL of the two types: for
JointState the stamp, the (constant) frame id and joint names, then
position and velocity as one double per joint each and an empty effort.
:func:`packers_agree` checks the bytes against rclpy's own deserialisation,
so a middleware with another encoding falls back to typed publishing.

Taking a JointState raw and reading it with :func:`unpack_joint_state` skips
rclpy's conversion into a Python message (its generated setters check every
field), which iscm-bench measured at a fifth of a driven node's CPU;
:func:`unpacker_agrees` checks it against rclpy's serialisation, and bytes it
cannot read (another encoding) go to rclpy's deserialisation instead.
"""

from __future__ import annotations

import struct
from typing import Callable, NamedTuple, Sequence

#: Encapsulation header: plain CDR, little endian (rmw_fastrtps and rmw_cyclonedds).
CDR_LE = b'\x00\x01\x00\x00'
_FLOAT64 = struct.Struct('<4sd')
_UINT32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
#: Bytes before the data: offsets in the data are aligned relative to its start.
_ENCAPSULATION = len(CDR_LE)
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


class JointStateFields(NamedTuple):
    """The fields of a JointState a drive reads."""

    stamp_ns: int
    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]


def _aligned(offset: int, alignment: int) -> int:
    return offset + (-(offset - _ENCAPSULATION) % alignment)


def _read_count(data: bytes, offset: int) -> tuple[int, int]:
    """Return a sequence length at ``offset`` (4-aligned) and the offset after it."""
    offset = _aligned(offset, 4)
    (count,) = _UINT32.unpack_from(data, offset)
    if count > len(data):
        raise ValueError(f'sequence length {count} beyond a {len(data)}-byte message')
    return count, offset + 4


def _read_string(data: bytes, offset: int) -> tuple[str, int]:
    length, offset = _read_count(data, offset)
    end = offset + length
    if length == 0 or end > len(data) or data[end - 1] != 0:
        raise ValueError(f'string of {length} bytes at {offset} is not NUL-terminated data')
    return data[offset:end - 1].decode(), end


def _read_doubles(data: bytes, offset: int) -> tuple[tuple[float, ...], int]:
    count, offset = _read_count(data, offset)
    if count == 0:
        return (), offset  # an empty sequence has no alignment for its elements
    offset = _aligned(offset, 8)
    return struct.unpack_from(f'<{count}d', data, offset), offset + 8 * count


def unpack_joint_state(data: bytes) -> JointStateFields:
    """
    Read the stamp, names, positions and velocities of a serialised JointState.

    Raises ValueError for bytes that are not a little-endian XCDR1 JointState (another
    encoding, truncated or corrupt data).  Effort is not read, so a message cut short
    inside it still reads (a drive uses no effort).
    """
    if data[:2] != CDR_LE[:2]:
        raise ValueError(f'encapsulation {bytes(data[:2]).hex()} is not CDR little endian')
    try:
        sec, nanosec = _STAMP.unpack_from(data, _ENCAPSULATION)
        _, offset = _read_string(data, _ENCAPSULATION + _STAMP.size)  # frame_id
        count, offset = _read_count(data, offset)
        names = []
        for _ in range(count):
            name, offset = _read_string(data, offset)
            names.append(name)
        positions, offset = _read_doubles(data, offset)
        velocities, _ = _read_doubles(data, offset)
    except struct.error as error:  # not a ValueError
        raise ValueError(f'truncated JointState ({len(data)} bytes): {error}') from None
    return JointStateFields(sec * 1_000_000_000 + nanosec, tuple(names), positions, velocities)


def unpacker_agrees() -> bool:
    """Return True when :func:`unpack_joint_state` reads what rclpy serialises."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    message = JointState(name=['a', 'joint_b', ''], position=[1.5, -2.0, 3.0],
                         velocity=[0.25, 0.0, -1.0], effort=[7.0])
    message.header.stamp.sec, message.header.stamp.nanosec = 12, 345
    message.header.frame_id = 'frame'
    try:
        fields = unpack_joint_state(serialize_message(message))
    except Exception:  # noqa: B902 - any failure means: take typed messages
        return False
    return fields == JointStateFields(12_000_000_345, ('a', 'joint_b', ''), (1.5, -2.0, 3.0),
                                      (0.25, 0.0, -1.0))
