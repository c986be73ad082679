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
iscm_node: publishes the ISCM state on a timer.

The thin ROS shell around the kinematics core: it declares the parameters of
:mod:`iscm_ros.parameters.iscm_node`, turns the node clock into a crank angle with
:class:`~iscm_ros.kinematics.crank_timeline.CrankTimeline`, solves the mechanism with
:func:`iscm_ros.kinematics.solve_state` and publishes the result.  All the
maths lives in the ROS-free modules.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Optional

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import (DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC, FLOAT_TOPICS,
                                JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS, MARKERS_TOPIC,
                                NODE_NAME)
from iscm_ros.kinematics import CrankTimeline, loop_closure_residual, MechanismState, solve_state
from iscm_ros.node.diagnostics import build_diagnostic_array, build_status, RateMonitor
from iscm_ros.node.markers import MechanismMarkers
from iscm_ros.node.runtime import run
from iscm_ros.node.state_publisher import StatePublisher
from iscm_ros.parameters import (build_config, ConfigError, NodeConfig, PARAMETERS, SPECS,
                                 unknown_parameter_warnings)
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

#: A state whose loop does not close to this fraction of L1 is never published.
LOOP_CLOSURE_TOLERANCE = 1e-9
RUNTIME_CRANK_PARAMETERS = ('crank_velocity', 'crank_acceleration')
DIAGNOSTICS_PERIOD = 1.0


def _descriptor(name: str) -> ParameterDescriptor:
    spec = SPECS[name]
    # Dynamic typing lets a wrongly typed set_parameters reach our validation, whose
    # reason names the parameter and the fix (rclpy's own says only the two types).
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                                     dynamic_typing=True)
    if spec.maximum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=spec.minimum, to_value=spec.maximum, step=0.0)]
    return descriptor


def is_publishable(state: MechanismState, config: NodeConfig) -> bool:
    """Return True when every field is finite and the loop closes."""
    geometry = config.geometry
    # The residual is a difference of points at distance up to L1 + L2 from O.
    return all(math.isfinite(value) for value in state) and (
        loop_closure_residual(geometry, state)
        <= LOOP_CLOSURE_TOLERANCE * (geometry.ground_length + geometry.crank_length))


class IscmNode(Node):
    """Publishes joint_states and the Float64 state topics of one ISCM."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        for warning in unknown_parameter_warnings(self._parameter_overrides):
            self.get_logger().warning(warning)
        # The one validation of the start-up values: those rcl resolved (file-key matching,
        # precedence), checked before declaring so a refusal names the rule, not a type.
        self._config = build_config(
            {name: parameter.value for name, parameter in self._parameter_overrides.items()})
        self.declare_parameters('', [(spec.name, spec.default, _descriptor(spec.name))
                                     for spec in PARAMETERS])
        self._use_sim_time = self.get_parameter('use_sim_time').value
        self._timeline = CrankTimeline(self._config.initial_crank_angle,
                                       self._config.crank_velocity,
                                       self._config.crank_acceleration)
        self._last_ns: Optional[int] = None
        self._last_state: Optional[MechanismState] = None
        self.guarded_samples = 0
        self._rate_monitor = RateMonitor()
        self._ticks_to_markers = 1
        self._marker_divider = self._config.marker_divider

        self._state_publisher = StatePublisher(
            self, MechanismState._fields, self._config.joint_names, JOINT_POSITION_FIELDS,
            JOINT_VELOCITY_FIELDS, FLOAT_TOPICS)
        if not self._state_publisher.serialised:
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        # One latched topic holds the whole picture (static parts + the latest moving
        # parts), so RViz or Foxglove joining late draws the complete mechanism.
        self._markers = MechanismMarkers(self._config.geometry, self._config.frame_id)
        self._marker_publisher = self.create_publisher(
            MarkerArray, MARKERS_TOPIC,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS_TOPIC, QoSProfile(depth=DIAGNOSTICS_QOS_DEPTH))
        self._diagnostics_timer = self.create_timer(DIAGNOSTICS_PERIOD,
                                                    self._publish_diagnostics)

        self._timer = self.create_timer(1.0 / self._config.publish_rate, self._tick)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(self._describe())
        if self._use_sim_time and self.get_clock().now().nanoseconds == 0:
            # Timers on ROS time do not fire before the first /clock message.
            self.get_logger().info('use_sim_time is true: waiting for /clock')

    @property
    def config(self) -> NodeConfig:
        """Return the parameter set in force."""
        return self._config

    def _describe(self) -> str:
        config = self._config
        geometry = config.geometry
        return (f'configured: ground_length={geometry.ground_length} m, '
                f'crank_length={geometry.crank_length} m, '
                f'slider_offset={geometry.slider_offset} m, '
                f'assembly_branch={geometry.assembly_branch}, '
                f'crank_velocity={config.crank_velocity} rad/s, '
                f'crank_acceleration={config.crank_acceleration} rad/s^2, '
                f'publish_rate={config.publish_rate} Hz; coupler_length '
                f'{geometry.min_coupler_length:.6g} m (crank 0 rad) to '
                f'{geometry.max_coupler_length:.6g} m (crank pi rad)')

    # --- parameters -----------------------------------------------------------------------
    def _values_in_force(self) -> dict[str, Any]:
        return {name: self.get_parameter(name).value for name in SPECS}

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        values = self._values_in_force()
        values.update({parameter.name: parameter.value for parameter in parameters})
        try:
            build_config(values)
        except ConfigError as error:
            for parameter in parameters:
                # rclpy already copied the refused value's type into the (dynamically typed)
                # descriptor: give it back the type of the value in force.
                self.set_descriptor(parameter.name, self.describe_parameter(parameter.name))
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        changed = {parameter.name for parameter in parameters}
        old_rate = self._config.publish_rate
        self._config = build_config(self._values_in_force())
        self._marker_divider = self._config.marker_divider
        if self._config.geometry != self._markers.geometry:
            self._markers.set_geometry(self._config.geometry)
        if changed & set(RUNTIME_CRANK_PARAMETERS):
            # Re-anchor now: the angle stays continuous, the new rates apply from here.
            now_ns = self.get_clock().now().nanoseconds
            self._timeline.reanchor(
                now_ns, now_ns,
                velocity=self._config.crank_velocity if 'crank_velocity' in changed else None,
                acceleration=self._config.crank_acceleration)
        if self._config.publish_rate != old_rate:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / self._config.publish_rate, self._tick)
        self.get_logger().info(self._describe())

    # --- the tick -------------------------------------------------------------------------
    def _tick(self) -> None:
        # The clock handle's time point: the same ns as Clock.now(), without its Time object.
        now_ns = self.get_clock().handle.get_now().nanoseconds
        if not self._timeline.started:
            if self._use_sim_time and now_ns == 0:
                return
            self._timeline.start(now_ns)
        elif now_ns <= self._last_ns:
            if now_ns == self._last_ns:
                return  # sim clock paused: no duplicate stamps
            self.get_logger().warning(
                f'clock jumped back {(self._last_ns - now_ns) * 1e-9:.6g} s: re-anchoring '
                'the crank at the new time')
            self._timeline.reanchor(now_ns, self._last_ns)
            self._rate_monitor.reset()
        self._last_ns = now_ns
        try:
            state = solve_state(self._config.geometry, *self._timeline.at(now_ns))
        except (ArithmeticError, ValueError):  # what is_publishable would refuse, raised
            state = None
        if state is None or not is_publishable(state, self._config):
            self.guarded_samples += 1
            self._rate_monitor.guard(now_ns)
            self.get_logger().warning(
                f'guarded an invalid sample ({self.guarded_samples} so far): {state}',
                throttle_duration_sec=5.0)
            return
        self._last_state = state
        self._publish(now_ns, state)
        self._rate_monitor.tick(now_ns)

    def _publish(self, now_ns: int, state: MechanismState) -> None:
        self._state_publisher.publish(now_ns, state)
        if self._marker_divider:
            self._ticks_to_markers -= 1
            if self._ticks_to_markers <= 0:
                self._ticks_to_markers = self._marker_divider
                self._markers.update(state, now_ns)
                self._marker_publisher.publish(self._markers.complete)

    def _publish_diagnostics(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        stats = self._rate_monitor.stats(now_ns, self._config.publish_rate)
        status = build_status(f'{self.get_name()}: kinematics',
                              self.get_fully_qualified_name(), self._config, stats,
                              self.guarded_samples, self._last_state)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros iscm_node``; 0 on a clean shutdown, 1 on bad input."""
    return run(IscmNode, SPECS, NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
