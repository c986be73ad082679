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
The state topics of a node: one JointState and a list of Float64 topics, per tick.

:class:`StatePublisher` owns the choice between pre-serialised and typed messages: it
publishes the bytes of :mod:`iscm_ros.node.cdr` when the start-up self-check
(:func:`~iscm_ros.node.cdr.packers_agree`) finds that rclpy decodes them into the
intended messages, typed messages otherwise.  The state is any tuple of floats whose
entries are named (a NamedTuple such as :class:`~iscm_ros.kinematics.MechanismState`), so
another node reuses it with its own joints and topics.  The bytes go straight to the
publisher handle's ``publish_raw`` (what ``Publisher.publish(bytes)`` calls, without its
per-call type dispatch and destruction guard, which a node that publishes and destroys
from one thread does not need): iscm-bench measured 15 % less CPU for iscm_node and 25 %
for macpherson_node at 1 kHz (docs/performance.md); an rclpy without ``publish_raw``
gets ``Publisher.publish``.

A driven node knows the velocities and accelerations of its first samples only once they
are estimated: :meth:`StatePublisher.publish_known` leaves out what is not known yet
(each Float64 topic has a derivative order, ``float_orders``).  ``qos_overriding_options``
makes the QoS of every publisher overridable by the ``qos_overrides.*`` parameters.
"""

from __future__ import annotations

from copy import copy
from operator import itemgetter
from typing import Callable, Mapping, NamedTuple, Optional, Sequence

from iscm_ros.interface import JOINT_STATES_TOPIC, STATE_QOS_DEPTH
from iscm_ros.node.cdr import joint_state_packer, pack_float64, packers_agree
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: QoS of the state topics: reliable, volatile, keep last.
STATE_QOS = QoSProfile(depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)


class StateLayout(NamedTuple):
    """What a node's state topics carry, by the names of its sample's fields."""

    fields: Sequence[str]
    """The sample's field names (its NamedTuple's ``_fields``)."""
    position_fields: Sequence[str]
    """The field of each joint's JointState position, in joint order."""
    velocity_fields: Sequence[str]
    """The field of each joint's JointState velocity, in joint order."""
    float_topics: Sequence[str]
    """The Float64 topics, each carrying the field of the same name."""
    float_orders: Mapping[str, int]
    """Each Float64 topic's time-derivative order (what a driven sample may not know yet)."""


def _indices(state_fields: Sequence[str], names: Sequence[str]) -> list[int]:
    """Return the position of each of ``names`` in ``state_fields``."""
    for name in names:
        if name not in state_fields:
            raise ValueError(f'{name!r} is not a state field (one of {", ".join(state_fields)})')
    return [list(state_fields).index(name) for name in names]


def bytes_publisher(publisher: Publisher) -> Callable[[bytes], None]:
    """Return the call that publishes serialised bytes on ``publisher`` (see above)."""
    return getattr(publisher.handle, 'publish_raw', None) or publisher.publish


def _getter(indices: Sequence[int]) -> Callable[[Sequence[float]], tuple[float, ...]]:
    """Return ``state -> tuple of state[i] for i in indices`` (a tuple even for one index)."""
    if len(indices) == 1:
        index = indices[0]
        return lambda state: (state[index],)
    return itemgetter(*indices)


class StatePublisher:
    """
    Publishes a JointState and Float64 topics from the fields of one state tuple.

    Parameters
    ----------
    node:
        The node that owns the publishers.
    state_fields:
        Names of the entries of the state tuples given to :meth:`publish`
        (e.g. ``MechanismState._fields``).
    joint_names:
        JointState ``name``, one per joint.
    position_fields, velocity_fields:
        The state field of each joint's position and velocity, in joint order.
    float_topics:
        Float64 topics, each carrying the state field of the same name.
    qos_overriding_options:
        rclpy's QoS overriding options of every publisher (None: not overridable).
    float_orders:
        Time-derivative order of each Float64 topic (0 position, 1 velocity,
        2 acceleration) for :meth:`publish_known`; None: all 0.

    Attributes
    ----------
    serialised:
        True when CDR bytes are published, False for typed messages (the
        middleware encodes otherwise).

    """

    def __init__(self, node: Node, state_fields: Sequence[str], joint_names: Sequence[str],
                 position_fields: Sequence[str], velocity_fields: Sequence[str],
                 float_topics: Sequence[str], joint_states_topic: str = JOINT_STATES_TOPIC,
                 qos: QoSProfile = STATE_QOS,
                 qos_overriding_options: Optional[QoSOverridingOptions] = None,
                 float_orders: Optional[Sequence[int]] = None) -> None:
        if not len(joint_names) == len(position_fields) == len(velocity_fields):
            raise ValueError('one position and one velocity field per joint name')
        self._float_orders = tuple(float_orders or (0,) * len(float_topics))
        if len(self._float_orders) != len(float_topics):
            raise ValueError('one derivative order per Float64 topic')
        self._positions = _getter(_indices(state_fields, position_fields))
        self._velocities = _getter(_indices(state_fields, velocity_fields))
        float_indices = _indices(state_fields, float_topics)
        pack = joint_state_packer('', joint_names)
        self.serialised = packers_agree(pack, joint_names)
        self._pack_joint_state = pack if self.serialised else None
        self._joint_state = JointState(name=list(joint_names))
        self._float_messages = [Float64() for _ in float_topics]
        # rclpy writes a topic's overrides into the profile it is given: one copy each.
        options = {'qos_overriding_options': qos_overriding_options}
        joint_publisher = node.create_publisher(JointState, joint_states_topic, copy(qos),
                                                **options)
        float_publishers = [node.create_publisher(Float64, topic, copy(qos), **options)
                            for topic in float_topics]
        # Bound methods, looked up once: a tick calls them 1 + len(float_topics) times.
        self._publish_joint_state = joint_publisher.publish
        self._publish_floats = [(publisher.publish, index)
                                for publisher, index in zip(float_publishers, float_indices)]
        self._send_joint_state = bytes_publisher(joint_publisher)
        self._send_floats = [(bytes_publisher(publisher), index)
                             for publisher, index in zip(float_publishers, float_indices)]

    def publish(self, stamp_ns: int, state: Sequence[float]) -> None:
        """Publish ``state`` on every topic, the JointState stamped ``stamp_ns`` [ns]."""
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        if self._pack_joint_state is not None:
            self._send_joint_state(self._pack_joint_state(
                sec, nanosec, self._positions(state), self._velocities(state)))
            for send, index in self._send_floats:
                send(pack_float64(state[index]))
            return
        joint_state = self._joint_state
        joint_state.header.stamp.sec, joint_state.header.stamp.nanosec = sec, nanosec
        joint_state.position = self._positions(state)
        joint_state.velocity = self._velocities(state)
        self._publish_joint_state(joint_state)
        for message, (publish, index) in zip(self._float_messages, self._publish_floats):
            message.data = state[index]
            publish(message)

    def publish_known(self, stamp_ns: int, state: Sequence[float], order: int) -> None:
        """
        Publish the fields of ``state`` known up to time-derivative ``order`` (typed messages).

        ``order`` 0: the positions, an empty JointState velocity and only the order-0 Float64
        topics; 1 adds the velocities; 2 is all of :meth:`publish`.
        """
        joint_state = self._joint_state
        joint_state.header.stamp.sec, joint_state.header.stamp.nanosec = divmod(
            stamp_ns, 1_000_000_000)
        joint_state.position = self._positions(state)
        joint_state.velocity = self._velocities(state) if order >= 1 else ()
        self._publish_joint_state(joint_state)
        for message, (publish, index), topic_order in zip(
                self._float_messages, self._publish_floats, self._float_orders):
            if topic_order <= order:
                message.data = state[index]
                publish(message)
