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
A flood publisher in its own process: ``python flood.py TOPIC KIND SECONDS START RATE``.

Once matched, and not before the wall clock START [s] (so that several floods start
together), it publishes RATE messages a second (in bursts every BURST seconds; as fast as
it can where it cannot keep up) for SECONDS on TOPIC (best effort, as a sensor would) and
prints one JSON line ``{"sent": N, "start": T, "seconds": S, "raw": R}`` (T: the wall
clock at its first sample [s]).  KIND names the message and
its value, a function of the stamp (the wall clock at publishing) so that several floods
agree:

- ``joint_state:NAME:CENTRE:AMPLITUDE`` -- a JointState of joint NAME at
  ``position(stamp)`` (:func:`position`), no velocity;
- ``float64:CENTRE:AMPLITUDE`` -- a Float64 of the same value (a command topic).
"""

import json
import math
import sys
import time

#: The flood's sine [Hz]: slow, so that samples 1 us apart are far inside any rate limit.
FREQUENCY = 0.5


def position(stamp_ns: int, centre: float, amplitude: float) -> float:
    """Return the flood's value at ``stamp_ns``: a slow sine about ``centre``."""
    return centre + amplitude * math.sin(2.0 * math.pi * FREQUENCY * stamp_ns * 1e-9)


def joint_state_builder(name: str, centre: str, amplitude: str):
    """Return (message type, stamp -> JointState) for one joint."""
    from sensor_msgs.msg import JointState

    def build(stamp_ns: int) -> JointState:
        message = JointState(name=[name], position=[position(stamp_ns, float(centre),
                                                             float(amplitude))])
        message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns,
                                                                        1_000_000_000)
        return message
    return JointState, build


def float64_builder(centre: str, amplitude: str):
    """Return (message type, stamp -> Float64)."""
    from std_msgs.msg import Float64
    return Float64, lambda stamp_ns: Float64(data=position(stamp_ns, float(centre),
                                                           float(amplitude)))


BUILDERS = {'joint_state': joint_state_builder, 'float64': float64_builder}

#: The pause between two bursts [s].
BURST = 0.002

#: A stamp [ns] whose bytes, and whose value's, occur once in a serialized template.
TEMPLATE_NS = 1_234_567_891_987_654_321


def raw_builder(message_type, build, value):
    """
    Return stamp -> serialized bytes of ``build(stamp)``, or None where it cannot be.

    Serializing a message in Python costs more than publishing it: the flood serializes
    one template and writes each stamp and value into a copy of its bytes (little-endian
    CDR, what the middleware writes on this host).  ``value(stamp)`` is the float64 the
    message carries.  None when the template's bytes do not hold the stamp and the value
    exactly once each (another encoding): the flood then publishes typed messages.
    """
    import struct

    from rclpy.serialization import deserialize_message, serialize_message

    template = serialize_message(build(TEMPLATE_NS))
    stamp = struct.pack('<iI', *divmod(TEMPLATE_NS, 1_000_000_000))
    number = struct.pack('<d', value(TEMPLATE_NS))
    has_stamp = hasattr(message_type, 'header')
    if (has_stamp and template.count(stamp) != 1) or template.count(number) != 1:
        return None
    stamp_at, value_at = template.find(stamp), template.find(number)

    def raw(stamp_ns: int) -> bytes:
        data = bytearray(template)
        if has_stamp:
            struct.pack_into('<iI', data, stamp_at, *divmod(stamp_ns, 1_000_000_000))
        struct.pack_into('<d', data, value_at, value(stamp_ns))
        return bytes(data)
    check = TEMPLATE_NS + 987_654_321
    if deserialize_message(raw(check), message_type) != build(check):
        return None
    return raw


def value_of(kind: str):
    """Return stamp -> the float64 a message of ``kind`` carries."""
    centre, amplitude = (float(argument) for argument in kind.split(':')[-2:])
    return lambda stamp_ns: position(stamp_ns, centre, amplitude)


def main(argv: list) -> int:
    """Flood ``argv[0]`` with messages of kind ``argv[1]`` for ``argv[2]`` seconds."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    topic, kind, seconds = argv[0], argv[1], float(argv[2])
    start_at, rate = float(argv[3]), float(argv[4])
    builder, *arguments = kind.split(':')
    message_type, build = BUILDERS[builder](*arguments)
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('flood')
    publisher = node.create_publisher(
        message_type, topic, QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    raw = raw_builder(message_type, build, value_of(kind))
    make = raw or build
    deadline = time.monotonic() + 10.0
    while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(max(0.0, start_at - time.time()))
    sent, start, wall_start = 0, time.monotonic(), time.time()
    while time.monotonic() - start < seconds:
        due = int((time.monotonic() - start) * rate) + 1
        if sent >= due:
            time.sleep(BURST)
            continue
        for _ in range(due - sent):
            publisher.publish(make(time.time_ns()))
        sent = due
    elapsed = time.monotonic() - start
    node.destroy_node()
    rclpy.try_shutdown()
    print(json.dumps({'sent': sent, 'start': wall_start, 'seconds': elapsed,
                      'raw': raw is not None}), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
