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
The ``drive_joint_states`` input of a driven node, and QoS overrides the ROS 2 way.

:class:`DriveInput` owns the subscription (``sensor_msgs/JointState``, relative name,
KEEP_LAST depth 1, best effort, overridable through ``qos_overrides.<topic>.subscription.*``)
-- taken raw and read by :func:`~iscm_ros.node.cdr.unpack_joint_state` when the start-up
self-check (:func:`~iscm_ros.node.cdr.unpacker_agrees`) passes, typed otherwise --
and hands every message to a pure drive (:class:`~iscm_ros.drives.CrankDrive` or any
object with the same ``offer``/``age``/``gate``): an accepted sample goes to the node's
callback, a refused one is counted by the drive's gate and logged as one WARN line per
:data:`WARNING_PERIOD` at most, naming the reason and how many were held back.
:meth:`DriveInput.health` is the drive's part of the node's diagnostics.

:data:`QOS_OVERRIDES` is rclpy's ``QoSOverridingOptions`` (history, depth, reliability)
for every publisher and subscription of the package's nodes; :func:`qos_overrides_checked`
turns a bad override into one ``ConfigError`` line.
"""

from __future__ import annotations

from contextlib import contextmanager
from copy import copy
import time
from typing import Any, Callable, Iterator, Optional, Protocol, Sequence

from iscm_ros.drives.sample_gate import SampleGate, WarningThrottle
from iscm_ros.drives.timeout import InputAge
from iscm_ros.interface import DRIVE_QOS_DEPTH, DRIVE_TOPIC
from iscm_ros.node.cdr import unpack_joint_state, unpacker_agrees
from iscm_ros.node.diagnostics import drive_health, DriveHealth
from iscm_ros.parameters import ConfigError
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

#: Depth 1: under a flood the middleware overwrites the waiting sample (docs/drives.md).
#: Best effort also matches reliable publishers.
DRIVE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DRIVE_QOS_DEPTH,
                       reliability=ReliabilityPolicy.BEST_EFFORT)
#: ``qos_overrides.<resolved topic>.<publisher|subscription>.{history,depth,reliability}``.
QOS_OVERRIDES = QoSOverridingOptions.with_default_policies()
#: Parameter names of rclpy's QoS overrides start with this.
QOS_OVERRIDES_PREFIX = 'qos_overrides.'
#: At most one WARN line about refused samples per this many seconds.
WARNING_PERIOD = 1.0


def is_qos_override(name: str) -> bool:
    """Return True for a ``qos_overrides.*`` parameter (rclpy's, not the node's table)."""
    return name.startswith(QOS_OVERRIDES_PREFIX)


@contextmanager
def qos_overrides_checked(what: str) -> Iterator[None]:
    """Turn a bad ``qos_overrides.*`` value met while creating ``what`` into a ConfigError."""
    try:
        yield
    except (InvalidQosOverridesError, ParameterException) as error:
        raise ConfigError(f'qos_overrides of {what}: {error}') from None
    except RuntimeError as error:  # rclpy: 'Unexpected QoS override for policy ...'
        if 'QoS' not in str(error):
            raise
        raise ConfigError(f'qos_overrides of {what}: {error}') from None


class Drive(Protocol):
    """What :class:`DriveInput` needs of a pure drive (CrankDrive has it)."""

    gate: SampleGate

    def offer(self, stamp_ns: int, names: Sequence[str], positions: Sequence[float],
              velocities: Sequence[float], receipt_ns: int) -> Any:
        """Judge one sample; the result has ``verdict`` (a sample_gate.Verdict)."""

    def age(self, now_ns: int) -> InputAge:
        """Return the age and level of the last accepted input."""


class DriveInput:
    """
    The ``drive_joint_states`` subscription of ``node``, feeding ``drive``.

    ``on_accepted(result, receipt_ns)`` is called for every accepted sample with the
    drive's result and the node-clock receipt time; refused samples never reach it.
    Create it when the node starts following (unmanaged start, activate), :meth:`destroy`
    it when it stops (deactivate, cleanup).  ``raw``: whether messages are taken as bytes
    (the self-check passed).
    """

    def __init__(self, node: Node, drive: Drive, on_accepted: Callable[[Any, int], None],
                 topic: str = DRIVE_TOPIC, qos: QoSProfile = DRIVE_QOS) -> None:
        self.drive = drive
        self._node = node
        self._on_accepted = on_accepted
        self._clock = node.get_clock().handle
        self._logger = node.get_logger()
        self._throttle = WarningThrottle(int(WARNING_PERIOD * 1e9))
        self.raw = unpacker_agrees()
        with qos_overrides_checked(f'the {topic} subscription'):
            self.subscription = node.create_subscription(
                JointState, topic, self._receive_raw if self.raw else self._receive,
                copy(qos),  # rclpy writes the overrides in
                qos_overriding_options=QOS_OVERRIDES, raw=self.raw)

    def _receive_raw(self, data: bytes) -> None:
        receipt_ns = self._clock.get_now().nanoseconds
        try:
            fields = unpack_joint_state(data)
        except ValueError:
            # Not little-endian XCDR1: rclpy reads any encoding its middleware writes.
            try:
                message = deserialize_message(data, JointState)
            except Exception as error:  # noqa: B902 - a malformed message is dropped, not fatal
                self._warn(f'dropped an unreadable {len(data)}-byte message ({error})')
                return
            self._receive(message, receipt_ns)
            return
        self._offer(fields.stamp_ns, fields.names, fields.positions, fields.velocities,
                    receipt_ns)

    def _receive(self, message: JointState, receipt_ns: Optional[int] = None) -> None:
        if receipt_ns is None:
            receipt_ns = self._clock.get_now().nanoseconds
        stamp = message.header.stamp
        self._offer(stamp.sec * 1_000_000_000 + stamp.nanosec, message.name,
                    message.position, message.velocity, receipt_ns)

    def _offer(self, stamp_ns: int, names: Sequence[str], positions: Sequence[float],
               velocities: Sequence[float], receipt_ns: int) -> None:
        result = self.drive.offer(stamp_ns, names, positions, velocities, receipt_ns)
        verdict = result.verdict
        if verdict.sample is not None:
            self._on_accepted(result, receipt_ns)
            return
        self._warn(f'refused a sample, {verdict.detail}')

    def _warn(self, what: str) -> None:
        """Log ``what`` unless a line went out less than WARNING_PERIOD ago."""
        held_back = self._throttle.due(time.monotonic_ns())
        if held_back is not None:
            more = f'; {held_back} more refused since the last warning' if held_back else ''
            self._logger.warning(f'{self.subscription.topic_name}: {what}{more}')

    def health(self, now_ns: int) -> DriveHealth:
        """Return the drive's diagnostics at ``now_ns`` (node clock): age, level, counts."""
        gate = self.drive.gate
        return drive_health(gate.joint, self.drive.age(now_ns), gate.accepted, gate.refused)

    def destroy(self) -> None:
        """Destroy the subscription: no sample is taken from now on."""
        self._node.destroy_subscription(self.subscription)
