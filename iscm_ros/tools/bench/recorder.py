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
The bench's DDS side: one background recorder, and what it records of a node's state.

:class:`Recorder` is an rclpy node on its own context and domain, spun by a daemon thread:
the one listener of the bench, the soak, the replay demo and the tests.  Subscribe with
:meth:`Recorder.subscribe`, then :meth:`Recorder.start`; :meth:`Recorder.close` ends it.

:class:`StateStream` subscribes a recorder to a node's state topics (joint_states and its
Float64 topics), raw (the CDR bytes are not deserialised; the JointState stamp is read
from its fixed offset) or typed (plain typed subscriptions, as most users subscribe: rclpy
deserialises every message into a Python object), and counts and keeps what arrives.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from typing import Any, Callable, Optional, Sequence

from iscm_ros.interface import FLOAT_TOPICS, JOINT_STATES_TOPIC, STATE_QOS_DEPTH

#: CDR: 4-byte encapsulation header, then header.stamp (int32 sec, uint32 nanosec).
_STAMP = struct.Struct('<iI')
_STAMP_OFFSET = 4
#: Seconds of one spin slice: how long close() may wait for the thread.
_SPIN_SLICE_S = 0.05


class Recorder:
    """An rclpy node on its own context (domain ``domain_id``), spun by a daemon thread."""

    def __init__(self, domain_id: int, name: str = 'iscm_bench_recorder') -> None:
        import rclpy
        from rclpy.context import Context

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor: Any = None
        self._running = False
        self._thread: Optional[threading.Thread] = None

    def subscribe(self, message_type: Any, topic: str, callback: Callable[[Any], None],
                  depth: int = STATE_QOS_DEPTH, raw: bool = False, qos: Any = None) -> None:
        """Call ``callback(message)`` (CDR bytes when ``raw``) per message on ``topic``."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        profile = qos or QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        self.node.create_subscription(message_type, topic, callback, profile, raw=raw)

    def start(self) -> 'Recorder':
        """Start spinning in the background thread; return self."""
        try:
            from rclpy.experimental import EventsExecutor
            self.executor = EventsExecutor(context=self.context)
        except ImportError:  # older rclpy
            from rclpy.executors import SingleThreadedExecutor
            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        return self

    def _spin(self) -> None:
        # Bounded slices on a future that never completes: the callbacks run from C++
        # without a return to Python each (rclpy 7.1's unbounded spin() busy-spins).
        # Each slice leaves 24 B behind in this process (rclpy 7.1), never in the node's.
        from rclpy.task import Future
        never = Future()
        while self._running and self.context.ok():
            self.executor.spin_until_future_complete(never, timeout_sec=_SPIN_SLICE_S)

    def publishers_found(self, topics: Sequence[str]) -> bool:
        """Return True once every topic of ``topics`` has a publisher in the graph."""
        return all(self.node.count_publishers(topic) for topic in topics)

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        if self.executor is not None:
            self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> 'Recorder':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class StateStream:
    """
    A node's joint_states and ``float_topics`` on a :class:`Recorder`: counted, and kept.

    Kept (``keep``): the JointStates as (receipt ns, CDR bytes) raw, (receipt ns, stamp
    ns) typed.  A subclass overrides :meth:`on_joint_state` to do otherwise (the soak
    counts the gaps in the stamps and keeps nothing).
    """

    def __init__(self, recorder: Recorder, float_topics: Sequence[str] = FLOAT_TOPICS,
                 typed: bool = False, keep: bool = True) -> None:
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64

        self.typed = typed
        self.keep = keep
        self.recording = True
        self.topics = (JOINT_STATES_TOPIC,) + tuple(float_topics)
        self.counts = [0] * len(self.topics)
        self.joint_states: list[tuple[int, Any]] = []
        #: The first JointState received, CDR bytes (raw only): to check the stamp offset.
        self.first_joint_state: Optional[bytes] = None
        recorder.subscribe(JointState, JOINT_STATES_TOPIC,
                           self._typed_joint_state if typed else self._raw_joint_state,
                           raw=not typed)
        for index, topic in enumerate(float_topics, start=1):
            recorder.subscribe(Float64, topic, self._counter(index), raw=not typed)

    def _counter(self, index: int) -> Callable[[Any], None]:
        def count(message: Any) -> None:
            if self.recording:
                self.counts[index] += 1
        return count

    def _raw_joint_state(self, data: bytes) -> None:
        if self.first_joint_state is None:
            self.first_joint_state = data
        if self.recording:
            self.on_joint_state(time.time_ns(), data)
            self.counts[0] += 1

    def _typed_joint_state(self, message: Any) -> None:
        if self.recording:
            stamp = message.header.stamp
            self.on_joint_state(time.time_ns(), stamp.sec * 1_000_000_000 + stamp.nanosec)
            self.counts[0] += 1

    def on_joint_state(self, receipt_ns: int, data: Any) -> None:
        """Keep one JointState: CDR bytes (raw) or its stamp [ns] (typed)."""
        if self.keep:
            self.joint_states.append((receipt_ns, data))

    def restart(self) -> None:
        """Forget everything received so far and record afresh."""
        self.recording = False
        self.joint_states = []
        self.counts = [0] * len(self.topics)
        self.recording = True

    def stop(self) -> tuple[list[tuple[int, int]], list[int]]:
        """Stop recording; return the JointState (receipt, stamp) pairs [ns], topic counts."""
        self.recording = False
        if self.typed:
            return self.joint_states, list(self.counts)
        return [(receipt, stamp_of(data)) for receipt, data in self.joint_states], \
            list(self.counts)

    def check(self) -> None:
        """Raise unless the raw stamp reading agrees with rclpy (nothing to check typed)."""
        if self.first_joint_state is not None:
            check_stamp_offset(self.first_joint_state)

    def silent_topics(self) -> list[str]:
        """Return the topics nothing arrived on yet."""
        return [topic for topic, count in zip(self.topics, self.counts) if count == 0]


def stamp_of(data: bytes) -> int:
    """Return header.stamp [ns] of a CDR-serialised JointState."""
    sec, nanosec = _STAMP.unpack_from(data, _STAMP_OFFSET)
    return sec * 1_000_000_000 + nanosec


def check_stamp_offset(data: bytes) -> None:
    """Raise unless :func:`stamp_of` agrees with a full deserialisation."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    stamp = deserialize_message(data, JointState).header.stamp
    if stamp.sec * 1_000_000_000 + stamp.nanosec != stamp_of(data):
        raise RuntimeError('JointState stamp is not at the expected CDR offset')
