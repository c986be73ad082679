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

"""macpherson_node in its own process, and what its messages must be (the library's)."""

import math
import os
import shutil
import sys

from helpers import angle_difference
from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_JOINT_NAMES,
                                MACPHERSON_NODE_NAME)
from iscm_ros.parameters import load_parameter_file
from iscm_ros.parameters.macpherson_node import build_config
from iscm_ros.suspension import MacPhersonCorner
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_harness import Listener, NodeProcess, REPO, stamp_ns
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from streams import assert_in_order, lost_ticks, median_period

CONFIG = os.path.join(REPO, 'config', 'macpherson.yaml')
FRONT_AXLE = os.path.join(REPO, 'config', 'front_axle.yaml')
#: The three shaker parameters of config/macpherson.yaml.
OFFSET, AMPLITUDE, FREQUENCY = 0.0, 0.05, 1.5
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def executable() -> list[str]:
    """Return the installed ``macpherson_node`` console script (as a user runs it)."""
    found = shutil.which(MACPHERSON_NODE_NAME) or shutil.which(
        MACPHERSON_NODE_NAME, path=os.path.dirname(sys.executable))
    if found is None:
        raise RuntimeError('macpherson_node is not installed: run scripts/setup_venv.sh')
    return [found]


def corner_node(domain: int, **kwargs) -> NodeProcess:
    kwargs.setdefault('params_file', CONFIG)
    return NodeProcess(domain, executable=executable(), **kwargs)


def file_config(path: str, namespace: str = '/'):
    return build_config(load_parameter_file(path, node_name=MACPHERSON_NODE_NAME,
                                            namespace=namespace))


def subscribe_all(listener: Listener, namespace: str) -> None:
    listener.subscribe(f'{namespace}/joint_states', JointState)
    for topic in MACPHERSON_FLOAT_TOPICS:
        listener.subscribe(f'{namespace}/{topic}', Float64)


def matches_corner(message: JointState, corner: MacPhersonCorner, design_camber: float,
                   tolerance: float = 1e-12) -> bool:
    """Whether one JointState is ``corner`` at its own lower-arm angle."""
    angle, strut_angle, strut_length = message.position
    low, high = corner.lower_arm_angle_range
    if not low <= angle <= high:
        return False
    state = corner.state(angle)
    return (abs(strut_length - state.strut_length) <= tolerance
            and abs(strut_angle - (design_camber - state.camber_angle)) <= tolerance)


def shaker_phase(message: JointState, corner: MacPhersonCorner, frequency: float):
    """Return (wheel travel, phase of the sine or None when it is not on this sine)."""
    angle = message.position[0]
    state = corner.state(angle)
    travel_rate = message.velocity[0] * corner.wheel_travel_rate(angle)
    # (x - offset)^2 + (x' / 2 pi f)^2 = amplitude^2 on a sine of amplitude A.
    sine = (state.wheel_travel - OFFSET) / AMPLITUDE
    cosine = travel_rate / (2.0 * math.pi * frequency * AMPLITUDE)
    on_sine = math.hypot(sine, cosine) == pytest.approx(1.0, abs=1e-9)
    return state.wheel_travel, math.atan2(sine, cosine) if on_sine else None


def assert_joint_states_are_the_corner_on_the_shaker(messages, corner, frequency=FREQUENCY):
    """Positions are the library's; velocities follow the sine of the shaker, phase exact."""
    design_camber = corner.state(0.0).camber_angle
    phases = []
    for message in messages:
        assert list(message.name) == list(MACPHERSON_JOINT_NAMES)
        assert matches_corner(message, corner, design_camber), message
        angle = message.position[0]
        state = corner.state(angle)
        travel_rate = message.velocity[0] * corner.wheel_travel_rate(angle)
        assert message.velocity[1] == pytest.approx(-state.camber_gain * travel_rate,
                                                    rel=1e-9, abs=1e-12)
        assert message.velocity[2] == pytest.approx(-state.motion_ratio * travel_rate,
                                                    rel=1e-9, abs=1e-12)
        phase = shaker_phase(message, corner, frequency)[1]
        assert phase is not None, message
        phases.append(phase)
    for (earlier, phase0), (later, phase1) in zip(zip(messages, phases),
                                                  zip(messages[1:], phases[1:])):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        advance = angle_difference(phase1, phase0)
        assert angle_difference(advance, 2.0 * math.pi * frequency * dt) == pytest.approx(
            0.0, abs=1e-8)


def assert_floats_are_the_library(floats: dict, joint_states, corner: MacPhersonCorner,
                                  minimum: int = 50, tolerance: float = 1e-12) -> None:
    """
    Every Float64 value is the library's at a JointState's lower-arm angle, in order.

    The streams are the same ticks; a loaded listener may lose the odd message of either:
    a value whose JointState it lost finds no entry, and only as many may (lost_ticks).
    """
    stamps = [stamp_ns(message) for message in joint_states]
    lost = lost_ticks(stamps, median_period(stamps) * 1e9)
    states = [corner.state(message.position[0]) for message in joint_states]
    for topic, values in floats.items():
        if topic == 'strut_velocity':  # the strut joint's velocity of the same tick, exactly
            series = [message.velocity[2] if len(message.velocity) else math.nan
                      for message in joint_states]
        else:
            series = [getattr(state, topic) for state in states]
        assert_in_order(series, values, lost, minimum, tolerance, label=topic)
