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
The Python reference publisher: what ``floor.c`` does, through rclpy, and nothing more.

``python -m iscm_ros.tools.bench.python_floor RATE_HZ DEPTH JOINT_STATES_TOPIC
NAME,NAME,... FLOAT_TOPIC...`` (floor.c's arguments) publishes the same messages with the
same QoS on a ``time.sleep`` deadline loop, pre-serialised by :mod:`iscm_ros.node.cdr`
through the public ``Publisher.publish(bytes)``: no executor, no timer, no solve, no
parameters.  It is the least any rclpy node publishing these topics costs on this
machine, so the bench can tell how much of a node's distance to the C floor is rclpy's.
"""

from __future__ import annotations

import math
import signal
import sys
import time
from typing import Any, Optional

from iscm_ros.node.cdr import joint_state_packer, pack_float64
import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

USAGE = 'usage: python_floor RATE_HZ DEPTH JOINT_STATES_TOPIC NAME,NAME,... FLOAT_TOPIC...'


def main(argv: Optional[list[str]] = None) -> int:
    """Publish until SIGINT/SIGTERM; 0, or 1 with one line on bad arguments."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        rate, depth = float(args[0]), int(args[1])
        joint_states_topic, names, float_topics = args[2], args[3].split(','), args[4:]
        if not (rate > 0.0 and math.isfinite(rate)) or depth < 1:
            raise ValueError
    except (IndexError, ValueError):
        print(f'python_floor: {" ".join(args)!r}: need RATE_HZ > 0 and DEPTH >= 1; {USAGE}',
              file=sys.stderr)
        return 1
    stop: list[Any] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('iscm_bench_python_floor')
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    publish_joint_state = node.create_publisher(JointState, joint_states_topic, qos).publish
    publish_floats = [node.create_publisher(Float64, topic, qos).publish
                      for topic in float_topics]
    pack = joint_state_packer('', names)
    count = len(names)
    period = 1.0 / rate
    deadline = time.monotonic()
    tick = 0
    while not stop:
        deadline += period
        delay = deadline - time.monotonic()
        if delay > 0.0:
            time.sleep(delay)
        elif delay < -period:
            deadline = time.monotonic()  # late by more than a period: skip, as floor.c does
        sec, nanosec = divmod(time.time_ns(), 1_000_000_000)
        # Some motion, so that no two messages are alike (as in floor.c).
        value = math.sin(1e-3 * tick)
        publish_joint_state(pack(sec, nanosec, (value,) * count, (value,) * count))
        for publish in publish_floats:
            publish(pack_float64(value))
        tick += 1
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
