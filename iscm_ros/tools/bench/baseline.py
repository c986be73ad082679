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
The straightforward publishers that ``iscm-bench`` measures the nodes against.

Written the way a first ROS 2 node usually is: a ``SingleThreadedExecutor``
through :func:`rclpy.spin`, ``clock.now()`` and a new message object for every
publish.  By default it is iscm_node's: :func:`iscm_ros.kinematics.solve_state` on
every tick, the same seven topics with the same QoS (RELIABLE, depth 10), the same
parameter file, so the two nodes differ only in how they are built.  Not for
production use: no parameter checks of its own, no sim-time or clock-jump handling.

Run it as ``python -m iscm_ros.tools.bench.baseline --ros-args --params-file
config/iscm.yaml -p publish_rate:=1000.0``.

``--drive`` (before ``--ros-args``) makes it the straightforward subscribe-solve-publish
node of the drive bench instead: no timer; each JointState on ``drive_joint_states``
that names the crank joint (``joint_names[0]``) is solved at its position (and velocity,
0 without one) and published on the same seven topics, stamped with the input's stamp.
The subscription has iscm_node's drive QoS (best effort, keep last 1), so again only
the building differs.

``--corner`` makes it the straightforward macpherson_node instead (the bench's MacPherson
section measures macpherson_node against it): named macpherson_node, it reads
``config/macpherson.yaml`` and on its timer sets the shaker's wheel travel offset +
amplitude sin(2 pi f t) (t from the first tick), solves the corner there with
:meth:`~iscm_ros.suspension.MacPhersonCorner.state_at_wheel_travel` and publishes
macpherson_node's JointState (joints, positions and velocities by the chain rule of
:func:`~iscm_ros.node.macpherson_node.corner_sample`) and its ten Float64 topics, with
the same QoS.  Run it as ``python -m iscm_ros.tools.bench.baseline --corner --ros-args
--params-file config/macpherson.yaml -p publish_rate:=1000.0``.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Optional

from builtin_interfaces.msg import Time
from iscm_ros.interface import (DRIVE_QOS_DEPTH, DRIVE_TOPIC, FLOAT_TOPICS, JOINT_STATES_TOPIC,
                                MACPHERSON_FLOAT_TOPICS, MACPHERSON_NODE_NAME, NODE_NAME,
                                STATE_QOS_DEPTH)
from iscm_ros.kinematics import crank_motion, Geometry, MechanismState, solve_state
from iscm_ros.node.macpherson_node import (corner_sample, JOINT_POSITION_FIELDS,
                                           JOINT_VELOCITY_FIELDS)
from iscm_ros.parameters import SPECS
from iscm_ros.parameters.macpherson_node import build_config, SPECS as CORNER_SPECS
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: Command-line flags (before ``--ros-args``) that pick the mode; none: the ISCM publisher.
MODES = ('--drive', '--corner')


class StraightforwardPublisher(Node):
    """A JointState and one Float64 publisher per topic, each message a new object."""

    def __init__(self, name: str, joint_names: list[str], float_topics: tuple[str, ...]
                 ) -> None:
        super().__init__(name, automatically_declare_parameters_from_overrides=True)
        self.joint_names = joint_names
        qos = QoSProfile(depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        self.joint_publisher = self.create_publisher(JointState, JOINT_STATES_TOPIC, qos)
        self.float_publishers = {topic: self.create_publisher(Float64, topic, qos)
                                 for topic in float_topics}
        self.start_ns: Optional[int] = None

    def elapsed(self, now: Any) -> float:
        """Return the seconds from the first tick to ``now`` (a clock time)."""
        if self.start_ns is None:
            self.start_ns = now.nanoseconds
        return (now.nanoseconds - self.start_ns) * 1e-9

    def publish_all(self, stamp: Time, positions: list[float], velocities: list[float],
                    values: Any) -> None:
        """Publish the JointState stamped ``stamp``, then each topic's ``values.<topic>``."""
        joint_state = JointState()
        joint_state.header.stamp = stamp
        joint_state.name = self.joint_names
        joint_state.position = positions
        joint_state.velocity = velocities
        self.joint_publisher.publish(joint_state)
        for topic, publisher in self.float_publishers.items():
            message = Float64()
            message.data = getattr(values, topic)
            publisher.publish(message)


class BaselineNode(StraightforwardPublisher):
    """Seven publishers on a timer (or per drive input), built the straightforward way."""

    def __init__(self, drive: bool = False) -> None:
        def value(name: str):
            default = SPECS[name].default
            return self.get_parameter_or(name, Parameter(name, value=default)).value

        super().__init__(NODE_NAME, [], FLOAT_TOPICS)
        self.joint_names = list(value('joint_names'))
        self.geometry = Geometry(value('ground_length'), value('crank_length'),
                                 value('slider_offset'), value('assembly_branch'))
        self.initial_angle = value('initial_crank_angle')
        self.velocity = value('crank_velocity')
        self.acceleration = value('crank_acceleration')
        if drive:
            self.create_subscription(JointState, DRIVE_TOPIC, self.follow, QoSProfile(
                depth=DRIVE_QOS_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT))
        else:
            self.create_timer(1.0 / value('publish_rate'), self.tick)

    def tick(self) -> None:
        """Solve the mechanism at the clock time and publish every topic."""
        now = self.get_clock().now()
        state = solve_state(self.geometry, *crank_motion(
            self.initial_angle, self.velocity, self.acceleration, self.elapsed(now)))
        self.publish(now.to_msg(), state)

    def follow(self, message: JointState) -> None:
        """Solve the mechanism at the crank joint of ``message``, publish with its stamp."""
        if self.joint_names[0] not in message.name:
            return
        index = list(message.name).index(self.joint_names[0])
        velocity = message.velocity[index] if len(message.velocity) > index else 0.0
        self.publish(message.header.stamp,
                     solve_state(self.geometry, message.position[index], velocity, 0.0))

    def publish(self, stamp: Time, state: MechanismState) -> None:
        """Publish ``state`` on every topic, the JointState stamped ``stamp``."""
        self.publish_all(stamp, [state.crank_angle, state.slider_angle, state.coupler_length],
                         [state.crank_velocity, state.slider_angular_velocity,
                          state.coupler_velocity], state)


class CornerBaselineNode(StraightforwardPublisher):
    """macpherson_node's eleven publishers on a timer, built the straightforward way."""

    def __init__(self) -> None:
        super().__init__(MACPHERSON_NODE_NAME, [], MACPHERSON_FLOAT_TOPICS)
        # The parameter builder makes the corner (hardpoints, travel) and the shaker (drive.*).
        config = build_config({name: self.get_parameter(name).value for name in CORNER_SPECS
                               if self.has_parameter(name)})
        self.joint_names = list(config.joint_names)
        self.corner = config.corner
        self.shaker = config.drive
        self.design_camber = self.corner.state(0.0).camber_angle
        self.create_timer(1.0 / config.publish_rate, self.tick)

    def tick(self) -> None:
        """Solve the corner at the shaker's wheel travel of the clock time, publish it all."""
        now = self.get_clock().now()
        elapsed = self.elapsed(now)
        angular_frequency = 2.0 * math.pi * self.shaker.frequency
        travel_velocity = self.shaker.amplitude * angular_frequency * math.cos(
            angular_frequency * elapsed)
        state = self.corner.state_at_wheel_travel(self.shaker.wheel_travel(elapsed))
        sample = corner_sample(self.corner, self.design_camber, state, travel_velocity)
        self.publish_all(now.to_msg(),
                         [getattr(sample, field) for field in JOINT_POSITION_FIELDS],
                         [getattr(sample, field) for field in JOINT_VELOCITY_FIELDS], sample)


def main(args: Optional[list[str]] = None) -> int:
    """Run the baseline node (``--drive``, ``--corner``: see above) until SIGINT/SIGTERM; 0."""
    args = list(sys.argv if args is None else args)
    own = args[:args.index('--ros-args')] if '--ros-args' in args else args
    rclpy.init(args=[arg for arg in args if arg not in MODES])
    node = CornerBaselineNode() if '--corner' in own else BaselineNode('--drive' in own)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # a publish racing the shutdown of the context
        if rclpy.ok():
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
