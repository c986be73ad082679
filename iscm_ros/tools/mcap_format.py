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
MCAP files as rosbag2 writes them, through the maintained ``mcap`` writer.

The ``ros2`` profile: one schema per message type, ``ros2msg`` encoded with the complete
message definition (the type's ``.msg`` text first, then every type it depends on,
recursively, each after a line of 80 ``=`` and ``MSG: pkg/msg/Type``: rosbag2's
docs/message_definition_encoding.md); one ``cdr`` channel per topic whose metadata
``offered_qos_profiles`` is the publishers' QoS in rosbag2's YAML; messages with their log
and publish time [ns]; zstd chunks with a message index, so a reader can seek and a file
cut short by a crash stays readable up to its last whole chunk.

:class:`McapWriter` takes serialised (CDR) messages: the recorder's raw subscriptions
hand them over as received, the offline tools serialise theirs with
:func:`cdr_serializer` (``mcap-ros2-support``, no rclpy).  The ``.msg`` files come from
the ament index (``share/<pkg>/msg`` under ``AMENT_PREFIX_PATH``), which the ROS wheels
install.
"""

from __future__ import annotations

from functools import lru_cache
import os
import re
from typing import Any, BinaryIO, Callable, Iterable, Mapping, Optional

#: The ``library`` field of the header.
LIBRARY = 'iscm_ros'
#: rosbag2's delimiter line before each dependency of a message definition.
SEPARATOR = '=' * 80
#: Chunk size [bytes] of rosbag2's MCAP writer defaults.
CHUNK_SIZE = 786_432
#: The primitive field types of the .msg format (no definition to embed).
PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'))


class McapError(ValueError):
    """A message type or MCAP file that cannot be used: one line naming it and why."""


def _msg_path(type_name: str) -> str:
    """
    Return the .msg file of ``type_name`` from the ament index, as ament_index_python finds it.

    The first prefix of ``AMENT_PREFIX_PATH`` that registers the package
    (``share/ament_index/resource_index/packages/<pkg>``) holds ``share/<pkg>/msg/<Type>.msg``;
    read here without ament_index_python, so the offline tools' ``--mcap`` stays ROS-free.
    """
    package, kind, name = _split(type_name)
    for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        marker = os.path.join(prefix, 'share', 'ament_index', 'resource_index', 'packages',
                              package)
        if os.path.isfile(marker):
            path = os.path.join(prefix, 'share', package, kind, name + '.' + kind)
            if not os.path.isfile(path):
                raise McapError(f'message type {type_name!r}: no {path}')
            return path
    raise McapError(f'message type {type_name!r}: package {package!r} is not in the ament '
                    'index (AMENT_PREFIX_PATH)')


def _split(type_name: str) -> tuple[str, str, str]:
    parts = type_name.split('/')
    if len(parts) == 2:
        parts.insert(1, 'msg')
    if len(parts) != 3 or not all(parts) or parts[1] != 'msg':
        raise McapError(f'message type {type_name!r}: must be pkg/msg/Type')
    return parts[0], parts[1], parts[2]


def _dependencies(package: str, text: str) -> list[str]:
    """Return the non-primitive field types of a .msg text, as pkg/msg/Type, in order."""
    found: list[str] = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        # 'type name', 'type name default' or 'type NAME=value' (constants are primitive).
        field_type = line.split()[0]
        base = re.sub(r'\[.*\]$', '', field_type)
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        if '/' not in base:
            base = f'{package}/{base}'
        full = '/'.join(_split(base))
        if full not in found:
            found.append(full)
    return found


@lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """
    Return the complete ``ros2msg`` definition of ``type_name`` (``pkg/msg/Type``).

    The type's .msg text, then each type it depends on (recursively, each once, in the order
    first met) after the delimiter ``====...`` / ``MSG: pkg/msg/Type``, as rosbag2 embeds it.
    """
    top = '/'.join(_split(type_name))
    order: list[str] = []
    texts: dict[str, str] = {}
    pending = [top]
    while pending:
        current = pending.pop(0)
        if current in texts:
            continue
        with open(_msg_path(current), encoding='utf-8') as stream:
            texts[current] = stream.read()
        order.append(current)
        pending.extend(_dependencies(current.split('/')[0], texts[current]))
    parts = [texts[top].rstrip('\n')]
    for name in order[1:]:
        parts.append(f'{SEPARATOR}\nMSG: {name}\n{texts[name].rstrip(chr(10))}')
    return '\n'.join(parts) + '\n'


def _duration(seconds: int, nanoseconds: int) -> str:
    return f'\n    sec: {seconds}\n    nsec: {nanoseconds}'


#: rosbag2's "unspecified" durations (RMW_DURATION_INFINITE as sec/nsec).
INFINITE = (9223372036, 854775807)


def qos_yaml(profiles: Iterable[Mapping[str, Any]]) -> str:
    """
    Return ``offered_qos_profiles`` as rosbag2 writes it: a YAML list, one entry a publisher.

    Each profile maps ``history``, ``reliability``, ``durability``, ``liveliness`` (names as
    rosbag2 spells them: keep_last, reliable, volatile, automatic ...) and ``depth``;
    deadline, lifespan and lease duration are rosbag2's infinite.
    """
    entries = []
    for profile in profiles:
        entries.append(
            f'- history: {profile["history"]}\n'
            f'  depth: {int(profile["depth"])}\n'
            f'  reliability: {profile["reliability"]}\n'
            f'  durability: {profile["durability"]}\n'
            f'  deadline:{_duration(*INFINITE)}\n'
            f'  lifespan:{_duration(*INFINITE)}\n'
            f'  liveliness: {profile.get("liveliness", "automatic")}\n'
            f'  liveliness_lease_duration:{_duration(*INFINITE)}\n'
            f'  avoid_ros_namespace_conventions: false')
    return '\n'.join(entries) if entries else '[]'


def profile_of(qos: Any) -> dict[str, Any]:
    """Return the :func:`qos_yaml` entry of an rclpy QoSProfile."""
    def name(policy: Any) -> str:
        return policy.name.lower()
    return {'history': name(qos.history), 'depth': qos.depth,
            'reliability': name(qos.reliability), 'durability': name(qos.durability),
            'liveliness': name(qos.liveliness)}


#: The QoS a node's state topics are offered with (interface.STATE_QOS_DEPTH).
def state_profile(depth: int = 10) -> dict[str, Any]:
    """Return the :func:`qos_yaml` entry of a reliable, volatile, keep-last ``depth`` topic."""
    return {'history': 'keep_last', 'depth': depth, 'reliability': 'reliable',
            'durability': 'volatile', 'liveliness': 'automatic'}


class McapWriter:
    """
    One MCAP file being written as rosbag2 writes it (a context manager).

    :meth:`add_channel` declares a topic (its schema once per type), :meth:`write` adds one
    serialised message, :meth:`close` writes the summary and the index.
    """

    def __init__(self, stream: BinaryIO, chunk_size: int = CHUNK_SIZE) -> None:
        from mcap.writer import CompressionType, Writer
        self._writer = Writer(stream, chunk_size=chunk_size,
                              compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        self.sequence: dict[int, int] = {}
        self.messages = 0
        self.bytes = 0
        self._closed = False

    def add_channel(self, topic: str, type_name: str,
                    profiles: Iterable[Mapping[str, Any]] = ()) -> int:
        """Declare ``topic`` of ``type_name`` offered with ``profiles``; return its id."""
        full = '/'.join(_split(type_name))
        if full not in self._schemas:
            self._schemas[full] = self._writer.register_schema(
                name=full, encoding='ros2msg',
                data=message_definition(full).encode('utf-8'))
        channel = self._writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=self._schemas[full],
            metadata={'offered_qos_profiles': qos_yaml(profiles)})
        self.channels[topic] = channel
        self.sequence[channel] = 0
        return channel

    def write(self, channel: int, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None, sequence: Optional[int] = None) -> None:
        """
        Add one CDR message on ``channel`` (log time: when received; publish: when sent).

        ``sequence``: the publisher's sequence number of the message (the DDS publication
        sequence number; a gap in it is a message lost); by default a count per channel.
        """
        self.sequence[channel] += 1
        self._writer.add_message(
            channel_id=channel, log_time=log_time_ns, data=data,
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=(self.sequence[channel] if sequence is None else sequence) & 0xFFFFFFFF)
        self.messages += 1
        self.bytes += len(data)

    def close(self) -> None:
        """Write the summary and the index (once)."""
        if not self._closed:
            self._closed = True
            self._writer.finish()

    def __enter__(self) -> 'McapWriter':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def cdr_serializer(type_name: str) -> Callable[[Any], bytes]:
    """
    Return a function that serialises a message of ``type_name`` to CDR, without rclpy.

    The message is a dict (or an object with the fields as attributes), nested as the
    definition; the encoder is ``mcap-ros2-support``'s, built from
    :func:`message_definition`.
    """
    from mcap_ros2._dynamic import serialize_dynamic

    full = '/'.join(_split(type_name))
    encoders = serialize_dynamic(full, message_definition(full))
    return encoders[full]
