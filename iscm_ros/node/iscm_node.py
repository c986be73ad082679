"""
iscm_node: publishes the ISCM state on a timer.

The thin ROS shell around the kinematics core: it declares the parameters of
:mod:`iscm_ros.parameters.iscm_parameters`, turns the node clock into a crank angle with
:class:`~iscm_ros.kinematics.crank_timeline.CrankTimeline`, solves the mechanism with
:func:`iscm_ros.kinematics.solve_state` and publishes the result.  All the
maths lives in the ROS-free modules.
"""

from __future__ import annotations

import math
import signal
import sys
from typing import Any, Optional

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import (DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC, EXECUTORS, FLOAT_TOPICS,
                                JOINT_STATES_TOPIC, MARKERS_TOPIC, NODE_NAME, STATE_QOS_DEPTH)
from iscm_ros.kinematics import CrankTimeline, loop_closure_residual, MechanismState, solve_state
from iscm_ros.node.cdr import joint_state_packer, pack_float64, packers_agree
from iscm_ros.node.diagnostics import build_diagnostic_array, build_status, RateMonitor
from iscm_ros.node.markers import MechanismMarkers
from iscm_ros.parameters import (build_config, check_value, ConfigError, load_parameter_file,
                                 NodeConfig, PARAMETERS, parse_yaml, SPECS,
                                 unknown_parameter_warnings)
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray
import yaml

#: A state whose loop does not close to this fraction of L1 is never published.
LOOP_CLOSURE_TOLERANCE = 1e-9
RUNTIME_CRANK_PARAMETERS = ('crank_velocity', 'crank_acceleration')
DIAGNOSTICS_PERIOD = 1.0
RCLError = _rclpy.RCLError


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
        # Validate the overrides ourselves first, for messages that name the rule.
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

        qos = QoSProfile(depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        self._joint_state = JointState()
        self._joint_state.name = list(self._config.joint_names)
        self._joint_state.position = [0.0, 0.0, 0.0]
        self._joint_state.velocity = [0.0, 0.0, 0.0]
        self._joint_state_publisher = self.create_publisher(JointState, JOINT_STATES_TOPIC, qos)
        self._float_messages = [Float64() for _ in FLOAT_TOPICS]
        self._float_publishers = [self.create_publisher(Float64, topic, qos)
                                  for topic in FLOAT_TOPICS]
        self._float_fields = [MechanismState._fields.index(topic) for topic in FLOAT_TOPICS]
        # Pre-serialised publishing (iscm_ros.node.cdr), unless the middleware encodes otherwise.
        self._pack_joint_state = joint_state_packer('', self._config.joint_names)
        if not packers_agree(self._pack_joint_state, self._config.joint_names):
            self._pack_joint_state = None
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        self._publish_joint_state_raw = self._joint_state_publisher.handle.publish_raw
        self._publish_floats_raw = [publisher.handle.publish_raw
                                    for publisher in self._float_publishers]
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
        sec, nanosec = divmod(now_ns, 1_000_000_000)
        if self._pack_joint_state is not None:
            self._publish_joint_state_raw(self._pack_joint_state(
                sec, nanosec, state.crank_angle, state.slider_angle, state.coupler_length,
                state.crank_velocity, state.slider_angular_velocity, state.coupler_velocity))
            for publish, field in zip(self._publish_floats_raw, self._float_fields):
                publish(pack_float64(state[field]))
        else:
            joint_state = self._joint_state
            joint_state.header.stamp.sec, joint_state.header.stamp.nanosec = sec, nanosec
            joint_state.position[0] = state.crank_angle
            joint_state.position[1] = state.slider_angle
            joint_state.position[2] = state.coupler_length
            joint_state.velocity[0] = state.crank_velocity
            joint_state.velocity[1] = state.slider_angular_velocity
            joint_state.velocity[2] = state.coupler_velocity
            # publisher.handle.publish: Publisher.publish minus its context manager and
            # type check (the messages are ours, of the publishers' types).
            self._joint_state_publisher.handle.publish(joint_state)
            for message, publisher, field in zip(self._float_messages, self._float_publishers,
                                                 self._float_fields):
                message.data = state[field]
                publisher.handle.publish(message)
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


#: Longest wait [s] before a signal is noticed while no callback runs (e.g. no /clock yet).
SPIN_SLICE = 0.2


class ShutdownRequest:
    """
    SIGINT/SIGTERM handler that ends the spin loop between two callbacks.

    rclpy's own handlers shut the context down at once, so a callback in flight fails
    ("publisher's context is invalid"); this one only completes :attr:`future`, and the
    node is torn down after the executor has returned.
    """

    def __init__(self) -> None:
        self.future = Future()

    def __call__(self, signum: int, frame: Any) -> None:
        if not self.future.done():
            self.future.set_result(signum)

    def install(self) -> None:
        """Handle SIGINT and SIGTERM from now on."""
        signal.signal(signal.SIGINT, self)
        signal.signal(signal.SIGTERM, self)


def make_executor(name: str) -> Executor:
    """Return the executor named by the ``executor`` parameter."""
    if name == EXECUTORS[0]:  # 'events'
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def spin_until_shutdown(executor: Executor, stop: Future) -> None:
    """
    Spin until ``stop`` completes or the context shuts down.

    rclpy 7.1's EventsExecutor.spin() and its unbounded spin_until_future_complete() run
    no timer and busy-spin; bounded slices work, keep the tick loop in C++ and let a
    signal end the loop within :data:`SPIN_SLICE`.
    """
    while not stop.done() and rclpy.ok():
        executor.spin_until_future_complete(stop, timeout_sec=SPIN_SLICE)


def _ros_arguments(args: list[str]) -> list[tuple[str, str]]:
    """Return the (flag, value) pairs of the ``--ros-args`` sections of ``args``."""
    pairs = []
    in_ros_args = False
    for index, token in enumerate(args):
        if token == '--ros-args':
            in_ros_args = True
        elif token == '--':
            in_ros_args = False
        elif in_ros_args and token.startswith('-') and index + 1 < len(args):
            pairs.append((token, args[index + 1]))
    return pairs


def check_command_line(args: list[str]) -> None:
    """
    Validate ``--params-file`` and ``-p`` arguments before rcl parses them.

    rcl reports an unreadable file with its own error line and a traceback, and keeps a
    file's value over a ``-p`` of another type; checking first gives one clear line.
    """
    namespace, node_name = '/', NODE_NAME
    files, values = [], {}
    for flag, value in _ros_arguments(args):
        if flag in ('-r', '--remap') and ':=' in value:
            target, replacement = value.split(':=', 1)
            if target.endswith('__ns'):
                namespace = replacement
            elif target.endswith('__node'):
                node_name = replacement
        elif flag == '--params-file':
            files.append(value)
        elif flag in ('-p', '--param') and ':=' in value:
            name, text = value.split(':=', 1)
            try:
                values[name] = parse_yaml(text)
            except yaml.YAMLError:
                raise ConfigError(f'-p {value}: the value is not valid YAML') from None
    file_values = {}
    for path in files:
        file_values.update(load_parameter_file(path, node_name, namespace))
    file_values.update(values)
    for name, value in file_values.items():
        if name in SPECS:
            check_value(name, value)
        elif name == 'use_sim_time' and not isinstance(value, bool):
            raise ConfigError(f'use_sim_time = {value!r}: must be true or false')


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros iscm_node``; 0 on a clean shutdown, 1 on bad input."""
    logger = rclpy.logging.get_logger(NODE_NAME)
    shutdown = ShutdownRequest()
    shutdown.install()
    try:
        check_command_line(sys.argv if args is None else args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except (ConfigError, RCLError) as error:
        logger.fatal(f'cannot start: {" ".join(str(error).split())}')
        return 1
    node = executor = None
    try:
        node = IscmNode()
        executor = make_executor(node.config.executor)
        executor.add_node(node)
        spin_until_shutdown(executor, shutdown.future)
    except (ConfigError, ParameterException) as error:
        logger.fatal(f'invalid parameters: {" ".join(str(error).split())}')
        return 1
    except ExternalShutdownException:
        pass
    finally:
        # Ctrl-C reaches the node twice under ros2 launch (the terminal's process group, then
        # launch itself): ignore further signals so teardown cannot be interrupted.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
