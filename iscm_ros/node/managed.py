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
The lifecycle transitions of the package's managed nodes (iscm_node, macpherson_node).

:class:`ManagedNode` is rclpy's ``LifecycleNodeMixin`` with its ``on_*`` callbacks
written once, in terms of three hooks each node provides:

=======================  ==============================================================
hook                     what the node does in it
=======================  ==============================================================
``_config_in_force()``   validate the parameters in force; raise ``ConfigError``
``_create_outputs(c)``   take config ``c``; create the state and marker publishers
``_resume()``            start publishing (timer or drive) on from the last sample
=======================  ==============================================================

and the output bookkeeping both nodes share, on their attributes: ``_start_timer()``
(the tick timer: on the process's :class:`~iscm_ros.node.tick_loop.TickLoop` for
wall-clock ticks under :func:`~iscm_ros.node.runtime.run`, else an rclpy timer),
``_create_state_publisher()`` (the state topics, with their QoS overrides),
``_stop_ticks()`` (destroy the tick timer or the drive subscription: the motion is frozen),
``_release_outputs()`` (stop, then destroy every publisher made since
``_publishers_before_outputs`` was taken; idempotent) and ``_create_marker_publisher()``.
Both nodes start through ``_start_node`` (validate the start-up values once, declare the
parameters with :func:`parameter_descriptor`, /diagnostics, then start or wait unconfigured).

configure validates first: a refused set is FAILURE (stays unconfigured), its one-line
reason in the log and in ``_refusal`` for the node's diagnostics.  Any exception
inside a transition is one ERROR line and ERROR, so rclpy goes to error processing, whose
``on_error`` releases everything and returns to unconfigured: never a traceback.  The
mixin does nothing until the node calls ``LifecycleNodeMixin.__init__`` (only when
``managed`` is true), so an unmanaged node has no lifecycle services.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC, MARKERS_TOPIC
from iscm_ros.node.diagnostics import RateMonitor
from iscm_ros.node.drive_input import QOS_OVERRIDES, qos_overrides_checked
from iscm_ros.node.state_publisher import StatePublisher
from iscm_ros.node.tick_loop import TickLoop
from iscm_ros.parameters import ConfigError, ParameterSpec
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

DIAGNOSTICS_PERIOD = 1.0


def parameter_descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """Return the descriptor of ``spec``: its description, read-only flag and range."""
    # Dynamic typing lets a wrongly typed set_parameters reach our validation, whose
    # reason names the parameter and the fix (rclpy's own says only the two types).
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                                     dynamic_typing=True)
    if spec.maximum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=spec.minimum, to_value=spec.maximum, step=0.0)]
    return descriptor


class ManagedNode(LifecycleNodeMixin):
    """Lifecycle callbacks and output bookkeeping over the hooks above; mix in before ``Node``."""

    #: Whether the node runs managed (the read-only parameter ``managed``).
    managed: bool = False
    #: Why the last configure failed, None after a successful one (for the diagnostics).
    _refusal: Optional[str] = None

    def _start_node(self, name: str, specs: Mapping[str, ParameterSpec],
                    parameters: Sequence[ParameterSpec],
                    build_config: Callable[[Mapping[str, Any]], Any],
                    unknown_parameter_warnings: Callable[[Iterable[Any]], list[str]],
                    tick_loop: Optional[TickLoop] = None, **kwargs: Any) -> None:
        """
        Initialise the node ``name``: validate, declare, publish diagnostics, start.

        The one validation of the start-up values: those rcl resolved (file-key matching,
        precedence), checked before declaring so a refusal names the rule, not a type.  A
        managed node reports a refusal at configure instead, and stays up unconfigured;
        an unmanaged one creates its outputs and starts publishing.  ``tick_loop``: the
        spin loop's timers (None: the node ticks on rclpy timers, in any executor).
        """
        Node.__init__(self, name, **kwargs)
        for warning in unknown_parameter_warnings(self._parameter_overrides):
            self.get_logger().warning(warning)
        startup = {key: parameter.value for key, parameter in self._parameter_overrides.items()}
        specs['managed'].check(startup.get('managed', False))
        self.managed = startup.get('managed', False)
        self._config = None
        refusal = None
        try:
            config = build_config(startup)
        except ConfigError as error:
            if not self.managed:
                raise
            refusal = error
        try:
            self.declare_parameters('', [(spec.name, spec.default, parameter_descriptor(spec))
                                         for spec in parameters])
        except ParameterException:
            if refusal is None:
                raise
            # A double outside its descriptor range: no parameter can hold it, so even a
            # managed node cannot start with it.
            raise refusal from None
        self._use_sim_time = self.get_parameter('use_sim_time').value
        # Sim time ticks on /clock, which only an rclpy timer follows.
        self._tick_loop = None if self._use_sim_time else tick_loop
        self._timeline = self._ticks = None
        self.guarded_samples = 0
        self._rate_monitor = RateMonitor()
        self._timer = self._drive_input = None
        with qos_overrides_checked(DIAGNOSTICS_TOPIC):
            self._diagnostics_publisher = self.create_publisher(
                DiagnosticArray, DIAGNOSTICS_TOPIC, QoSProfile(depth=DIAGNOSTICS_QOS_DEPTH),
                qos_overriding_options=QOS_OVERRIDES)
        self._diagnostics_timer = self.create_timer(DIAGNOSTICS_PERIOD,
                                                    self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_on_set_parameters_callback(self._refuse_clock_change)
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

    def _refuse_clock_change(self, parameters: list[Parameter]) -> SetParametersResult:
        """Refuse a runtime change of use_sim_time: the ticks' clock is chosen at start-up."""
        for parameter in parameters:
            if parameter.name == 'use_sim_time' and parameter.value != self._use_sim_time:
                return SetParametersResult(
                    successful=False,
                    reason=f'use_sim_time = {parameter.value!r}: read once at start-up (the '
                           'tick timer follows the clock chosen then); restart the node '
                           'with -p use_sim_time:=... to change it')
        return SetParametersResult(successful=True)

    @property
    def lifecycle_state(self) -> Optional[str]:
        """Return the lifecycle state's label ('active', ...); None for an unmanaged node."""
        return self._state_machine.current_state[1] if self.managed else None

    # --- hooks ----------------------------------------------------------------------------
    def _config_in_force(self) -> Any:
        raise NotImplementedError

    def _create_outputs(self, config: Any) -> None:
        raise NotImplementedError

    def _resume(self) -> None:
        raise NotImplementedError

    # --- outputs ----------------------------------------------------------------------------
    def _create_state_publisher(self, state_fields: Sequence[str], joint_names: Sequence[str],
                                position_fields: Sequence[str], velocity_fields: Sequence[str],
                                float_topics: Sequence[str],
                                topic_orders: Mapping[str, int]) -> StatePublisher:
        """Return the state topics' publisher (``topic_orders``: each topic's derivative order)."""
        with qos_overrides_checked('the state topics'):
            publisher = StatePublisher(
                self, state_fields, joint_names, position_fields, velocity_fields, float_topics,
                qos_overriding_options=QOS_OVERRIDES,
                float_orders=[topic_orders[topic] for topic in float_topics])
        if not publisher.serialised:
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        return publisher

    def _create_marker_publisher(self) -> Any:
        # One latched topic holds the whole picture (static parts + the latest moving
        # parts), so RViz or Foxglove joining late draws the complete mechanism.
        with qos_overrides_checked(MARKERS_TOPIC):
            return self.create_publisher(
                MarkerArray, MARKERS_TOPIC,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL),
                qos_overriding_options=QOS_OVERRIDES)

    def _start_timer(self, period_s: float, callback: Callable[[], None]) -> None:
        if self._tick_loop is not None:
            self._timer = self._tick_loop.create_timer(period_s, callback)
        else:
            self._timer = self.create_timer(period_s, callback)

    def _stop_ticks(self) -> None:
        if self._timer is not None:
            if self._tick_loop is not None:
                self._tick_loop.destroy_timer(self._timer)
            else:
                self.destroy_timer(self._timer)
            self._timer = None
        if self._drive_input is not None:
            self._drive_input.destroy()
            self._drive_input = None

    def _release_outputs(self) -> None:
        self._stop_ticks()
        if self._config is None:
            return
        for publisher in [p for p in self.publishers
                          if p not in self._publishers_before_outputs]:
            self.destroy_publisher(publisher)
        self._state_publisher = None
        self._markers = self._marker_publisher = None
        self._config = self._timeline = self._ticks = None

    # --- transitions ----------------------------------------------------------------------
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
            config = self._config_in_force()
        except ConfigError as error:
            self._refusal = str(error)
            self.get_logger().error(f'configure refused: {error}')
            return TransitionCallbackReturn.FAILURE
        self._refusal = None
        return self._transition('configure', lambda: self._create_outputs(config))

    def on_activate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Start publishing; the motion resumes from the last published sample."""
        return self._transition('activate', self._resume)

    def on_deactivate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing: nothing is published, the motion is frozen."""
        return self._transition('deactivate', self._stop_ticks)

    def on_cleanup(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release the publishers, the markers and the motion."""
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
