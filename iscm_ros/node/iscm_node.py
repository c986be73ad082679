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

With ``managed:=true`` it is a managed (lifecycle) node: it starts unconfigured and
only ``~/change_state`` moves it on.  configure validates the parameters in force and
creates the state and marker publishers; activate starts the tick timer; deactivate
stops it, so nothing is published; cleanup, shutdown and error processing release the
publishers, the markers and the timer.  The crank is frozen while inactive: activation
re-anchors the timeline so that it resumes from the angle (and velocity) of the last
published sample, as if the pause had not happened.  /diagnostics is published in every
state and names it.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Callable, Optional

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import (DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC, FLOAT_TOPICS,
                                JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS, MARKERS_TOPIC,
                                NODE_NAME)
from iscm_ros.kinematics import CrankTimeline, loop_closure_residual, MechanismState, solve_state
from iscm_ros.node.diagnostics import (build_diagnostic_array, build_status, idle_status,
                                       RateMonitor)
from iscm_ros.node.markers import MechanismMarkers
from iscm_ros.node.runtime import run
from iscm_ros.node.state_publisher import StatePublisher
from iscm_ros.parameters import (build_config, ConfigError, NodeConfig, PARAMETERS, SPECS,
                                 unknown_parameter_warnings)
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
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


class IscmNode(LifecycleNodeMixin, Node):
    """
    Publishes joint_states and the Float64 state topics of one ISCM.

    A plain Node unless the read-only parameter ``managed`` is true: only then does it
    initialise its lifecycle part (state machine and ``~/change_state`` services).
    """

    def __init__(self, **kwargs: Any) -> None:
        Node.__init__(self, NODE_NAME, **kwargs)
        for warning in unknown_parameter_warnings(self._parameter_overrides):
            self.get_logger().warning(warning)
        startup = {name: parameter.value for name, parameter in self._parameter_overrides.items()}
        SPECS['managed'].check(startup.get('managed', False))
        self.managed: bool = startup.get('managed', False)
        # The one validation of the start-up values: those rcl resolved (file-key matching,
        # precedence), checked before declaring so a refusal names the rule, not a type.
        # A managed node reports a refusal at configure instead, and stays up.
        self._config: Optional[NodeConfig] = None
        #: Why the last configure failed (a managed node's diagnostics say it).
        self._refusal: Optional[str] = None
        refusal = None
        try:
            config = build_config(startup)
        except ConfigError as error:
            if not self.managed:
                raise
            refusal = error
        try:
            self.declare_parameters('', [(spec.name, spec.default, _descriptor(spec.name))
                                         for spec in PARAMETERS])
        except ParameterException:
            if refusal is None:
                raise
            # A double outside its descriptor range: no parameter can hold it, so even a
            # managed node cannot start with it.
            raise refusal from None
        self._use_sim_time = self.get_parameter('use_sim_time').value
        self._timeline: Optional[CrankTimeline] = None
        self._last_ns: Optional[int] = None
        self._last_state: Optional[MechanismState] = None
        self.guarded_samples = 0
        self._rate_monitor = RateMonitor()
        self._timer = None
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS_TOPIC, QoSProfile(depth=DIAGNOSTICS_QOS_DEPTH))
        self._diagnostics_timer = self.create_timer(DIAGNOSTICS_PERIOD,
                                                    self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        if self.managed:
            LifecycleNodeMixin.__init__(self)
            self.get_logger().info('managed node: unconfigured, waiting for configure')
        else:
            self._create_outputs(config)
            self._start_ticks()
        if self._use_sim_time and self.get_clock().now().nanoseconds == 0:
            # Timers on ROS time do not fire before the first /clock message.
            self.get_logger().info('use_sim_time is true: waiting for /clock')

    @property
    def config(self) -> Optional[NodeConfig]:
        """Return the parameter set in force (None while a managed node is unconfigured)."""
        return self._config

    @property
    def lifecycle_state(self) -> Optional[str]:
        """Return the lifecycle state's label ('active', ...); None for an unmanaged node."""
        return self._state_machine.current_state[1] if self.managed else None

    # --- outputs: what configure creates and cleanup releases -----------------------------
    def _create_outputs(self, config: NodeConfig) -> None:
        self._config = config
        self._timeline = CrankTimeline(config.initial_crank_angle, config.crank_velocity,
                                       config.crank_acceleration)
        self._last_ns = None
        self._last_state = None
        self._ticks_to_markers = 1
        self._marker_divider = config.marker_divider
        # StatePublisher keeps only their publish methods: note its publishers for cleanup.
        before = set(self.publishers)
        self._state_publisher = StatePublisher(
            self, MechanismState._fields, config.joint_names, JOINT_POSITION_FIELDS,
            JOINT_VELOCITY_FIELDS, FLOAT_TOPICS)
        self._state_publishers = [p for p in self.publishers if p not in before]
        if not self._state_publisher.serialised:
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        # One latched topic holds the whole picture (static parts + the latest moving
        # parts), so RViz or Foxglove joining late draws the complete mechanism.
        self._markers = MechanismMarkers(config.geometry, config.frame_id)
        self._marker_publisher = self.create_publisher(
            MarkerArray, MARKERS_TOPIC,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.get_logger().info(self._describe())

    def _release_outputs(self) -> None:
        self._stop_ticks()
        if self._config is None:
            return
        for publisher in self._state_publishers + [self._marker_publisher]:
            self.destroy_publisher(publisher)
        self._state_publisher = self._state_publishers = None
        self._markers = self._marker_publisher = None
        self._config = self._timeline = None

    def _start_ticks(self) -> None:
        self._timer = self.create_timer(1.0 / self._config.publish_rate, self._tick)

    def _stop_ticks(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None

    # --- lifecycle transitions (managed only) ---------------------------------------------
    def _transition(self, name: str, action: Callable[[], None]) -> TransitionCallbackReturn:
        """Run ``action``: SUCCESS, or ERROR with a one-line log (rclpy then calls on_error)."""
        try:
            action()
        except Exception as error:  # noqa: B902 - any failure goes to error processing
            self.get_logger().error(f'{name} failed: {type(error).__name__}: {error}')
            return TransitionCallbackReturn.ERROR
        self.get_logger().info(f'{name}: done')
        return TransitionCallbackReturn.SUCCESS

    def on_configure(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Validate the parameters in force; FAILURE (logged, in diagnostics) if refused."""
        try:
            config = build_config(self._values_in_force())
        except ConfigError as error:
            self._refusal = str(error)
            self.get_logger().error(f'configure refused: {error}')
            return TransitionCallbackReturn.FAILURE
        self._refusal = None
        return self._transition('configure', lambda: self._create_outputs(config))

    def on_activate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Start the tick timer; the crank resumes from the last published sample."""
        return self._transition('activate', self._resume)

    def on_deactivate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Stop the tick timer: nothing is published, the crank is frozen."""
        return self._transition('deactivate', self._stop_ticks)

    def on_cleanup(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release the publishers, the markers and the timeline."""
        return self._transition('cleanup', self._release_outputs)

    def on_shutdown(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release everything but the diagnostics, which go on saying 'finalized'."""
        return self._transition('shutdown', self._release_outputs)

    def on_error(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release everything and go back to unconfigured."""
        self.get_logger().error(f'error processing after a failed transition from '
                                f'{previous.label}: releasing outputs, back to unconfigured')
        self._release_outputs()
        return TransitionCallbackReturn.SUCCESS

    def _resume(self) -> None:
        if self._timeline.started and self._last_ns is not None:
            # Carry the state of the last sample to now: no jump over the pause.
            now_ns = self.get_clock().now().nanoseconds
            self._timeline.reanchor(now_ns, self._last_ns)
            self._last_ns = now_ns
        self._rate_monitor.reset()
        self._start_ticks()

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
        if self._config is None:
            return  # a managed node, unconfigured: configure reads the values in force
        changed = {parameter.name for parameter in parameters}
        old_rate = self._config.publish_rate
        self._config = build_config(self._values_in_force())
        self._marker_divider = self._config.marker_divider
        if self._config.geometry != self._markers.geometry:
            self._markers.set_geometry(self._config.geometry)
        if changed & set(RUNTIME_CRANK_PARAMETERS):
            # Re-anchor now: the angle stays continuous, the new rates apply from here.
            # Inactive, the crank is frozen at the last tick: re-anchor there instead.
            now_ns = self.get_clock().now().nanoseconds
            if self._timer is None and self._last_ns is not None:
                now_ns = self._last_ns
            self._timeline.reanchor(
                now_ns, now_ns,
                velocity=self._config.crank_velocity if 'crank_velocity' in changed else None,
                acceleration=self._config.crank_acceleration)
        if self._config.publish_rate != old_rate and self._timer is not None:
            self._stop_ticks()
            self._start_ticks()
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
        name = f'{self.get_name()}: kinematics'
        state = self.lifecycle_state
        if state in (None, 'active'):
            stats = self._rate_monitor.stats(now_ns, self._config.publish_rate)
            status = build_status(name, self.get_fully_qualified_name(), self._config, stats,
                                  self.guarded_samples, self._last_state,
                                  lifecycle_state=state)
        else:
            status = idle_status(name, self.get_fully_qualified_name(), state, self._refusal)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros iscm_node``; 0 on a clean shutdown, 1 on bad input."""
    return run(IscmNode, SPECS, NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
