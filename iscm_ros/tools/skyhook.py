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
iscm-skyhook: the example controller around macpherson_node's road plant.

Usage::

    iscm-skyhook --ros-args -p gain:=3000.0 [-p semi_active:=true] [-r __ns:=/corner]

Subscribes to ``body_velocity`` and ``strut_velocity`` (Float64, m/s) and, on every
``body_velocity``, publishes ``strut_force_command`` = -``gain`` body_velocity (N,
positive extending: the ideal skyhook), with ``semi_active`` only the forces a damper
could give at the last strut velocity (opposite in sign to it, else 0;
:func:`iscm_ros.drives.strut_force.skyhook_force`).  Inputs are KEEP_LAST depth 1,
best effort; the command is reliable, depth 1; ``executor`` is the nodes' (its default
``auto`` runs it single_threaded, as it has inputs: bounded under a flood).  Bad
parameters end it with one FATAL line naming the parameter, value and rule, status 1, as
the nodes do.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Optional

from iscm_ros.drives.strut_force import skyhook_force
from iscm_ros.interface import STRUT_FORCE_COMMAND_TOPIC
from iscm_ros.node.managed import parameter_descriptor
from iscm_ros.node.runtime import run
from iscm_ros.parameters.node_wide import EXECUTOR
from iscm_ros.parameters.spec import check_values, ConfigError, index, ParameterSpec
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

NAME = 'iscm_skyhook'
MAX_GAIN = 1.0e6
PARAMETERS = (
    ParameterSpec('gain', 2000.0, 'skyhook damping: force per body velocity', unit='N s/m',
                  minimum=0.0, maximum=MAX_GAIN),
    ParameterSpec('semi_active', False, 'apply only forces a damper could give'),
    EXECUTOR,  # the nodes' own: 'auto' runs it single_threaded (it has inputs)
)
SPECS = index(PARAMETERS)
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.BEST_EFFORT)
COMMAND_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


class SkyhookNode(Node):
    """-gain body_velocity on strut_force_command, on every body_velocity."""

    #: It subscribes to its inputs whatever its parameters (``executor: auto``).
    has_inputs = True

    def __init__(self, tick_loop: Any = None, **kwargs: Any) -> None:
        super().__init__(NAME, **kwargs)
        startup = {k: p.value for k, p in self._parameter_overrides.items()}
        values = check_values(SPECS, startup)
        for spec in PARAMETERS:  # the nodes' descriptors: executor read-only, the ranges
            self.declare_parameter(spec.name, spec.default, parameter_descriptor(spec))
        self.gain, self.semi_active = values['gain'], values['semi_active']
        self.strut_velocity = math.nan
        self.published = 0
        self.add_on_set_parameters_callback(self._validate)
        self._publisher = self.create_publisher(Float64, STRUT_FORCE_COMMAND_TOPIC, COMMAND_QOS)
        self._message = Float64()
        self.create_subscription(Float64, 'body_velocity', self._body, INPUT_QOS)
        self.create_subscription(Float64, 'strut_velocity', self._strut, INPUT_QOS)
        self.get_logger().info(f'skyhook: gain {self.gain} N s/m, semi_active '
                               f'{self.semi_active}, publishing {STRUT_FORCE_COMMAND_TOPIC}')

    def _validate(self, parameters: list) -> Any:
        from rcl_interfaces.msg import SetParametersResult
        values = {'gain': self.gain, 'semi_active': self.semi_active}
        values.update({p.name: p.value for p in parameters if p.name in values})
        try:
            check_values(SPECS, values)
        except ConfigError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.gain, self.semi_active = values['gain'], values['semi_active']
        return SetParametersResult(successful=True)

    def _strut(self, message: Float64) -> None:
        self.strut_velocity = message.data

    def _body(self, message: Float64) -> None:
        velocity = message.data
        if not math.isfinite(velocity):
            return
        if self.semi_active and not math.isfinite(self.strut_velocity):
            return  # no strut velocity yet: nothing a damper is known to give
        self._message.data = float(skyhook_force(self.gain, velocity, self.strut_velocity,
                                                 self.semi_active))
        self._publisher.publish(self._message)
        self.published += 1


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``iscm-skyhook``: 0 on clean exit, 1 on bad parameters."""
    return run(SkyhookNode, SPECS, NAME, args)


if __name__ == '__main__':
    sys.exit(main())
