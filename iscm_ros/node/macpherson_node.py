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
macpherson_node: one MacPherson corner on a shaker rig, published on a timer.

The thin ROS shell around :mod:`iscm_ros.suspension`: it declares the parameters of
:mod:`iscm_ros.parameters.macpherson_node`, turns the node clock into the shaker's phase
2 pi f t with :class:`~iscm_ros.kinematics.crank_timeline.CrankTimeline` (evaluated from an
anchor, exact however long it runs, sim time included), sets the wheel travel
offset + amplitude sin(2 pi f t), solves the corner with
:meth:`~iscm_ros.suspension.MacPhersonCorner.state_at_wheel_travel` and publishes it.

Joints (JointState, in ``joint_names`` order): the lower arm (``lower_arm_angle``), the
strut top (the strut's rotation about strut_top from design) and the strut
(``strut_length``).  Both angles are positive in the same sense, the one in which the lower
arm's outer end rises: about +x (ISO 8855, forward) on a left corner, about -x on a right
one.  Their velocities follow from the wheel-travel rate by the chain rule: the strut turns
with the knuckle, at -camber_gain per metre of travel, and shortens at motion_ratio.
"""

from __future__ import annotations

import math
import sys
from typing import Any, NamedTuple, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from iscm_ros.interface import (DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC,
                                MACPHERSON_FLOAT_TOPICS, MACPHERSON_NODE_NAME, MARKERS_TOPIC)
from iscm_ros.kinematics import CrankTimeline
from iscm_ros.node.diagnostics import (build_diagnostic_array, ERROR_RATE_FRACTION, RateMonitor,
                                       RateStats, WARN_RATE_FRACTION)
from iscm_ros.node.macpherson_markers import MacPhersonMarkers
from iscm_ros.node.runtime import run
from iscm_ros.node.state_publisher import StatePublisher
from iscm_ros.parameters import ConfigError
from iscm_ros.parameters.macpherson_node import (build_config, MacPhersonConfig, PARAMETERS,
                                                 plain, SPECS, unknown_parameter_warnings)
from iscm_ros.suspension import CornerState, MacPhersonCorner, SuspensionError
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

#: A solve whose wheel travel misses the shaker's by more than this [m] is never published.
TRAVEL_TOLERANCE = 1e-12
DIAGNOSTICS_PERIOD = 1.0
TWO_PI = 2.0 * math.pi


class CornerSample(NamedTuple):
    """What one tick publishes: the joints, their velocities and the corner outputs (SI)."""

    lower_arm_angle: float
    strut_top_angle: float
    strut_length: float
    lower_arm_velocity: float
    strut_top_velocity: float
    strut_velocity: float
    wheel_travel: float
    motion_ratio: float
    camber_angle: float
    camber_gain: float
    half_track: float
    roll_center_height: float
    kingpin_inclination: float
    scrub_radius: float


#: CornerSample fields of JointState position and velocity, in joint order.
JOINT_POSITION_FIELDS = ('lower_arm_angle', 'strut_top_angle', 'strut_length')
JOINT_VELOCITY_FIELDS = ('lower_arm_velocity', 'strut_top_velocity', 'strut_velocity')


def corner_sample(corner: MacPhersonCorner, design_camber: float, state: CornerState,
                  travel_velocity: float) -> CornerSample:
    """Return the sample of ``state`` moving at ``travel_velocity`` [m/s] (chain rule)."""
    return CornerSample(
        state.lower_arm_angle, design_camber - state.camber_angle, state.strut_length,
        travel_velocity / corner.wheel_travel_rate(state.lower_arm_angle),
        -state.camber_gain * travel_velocity, -state.motion_ratio * travel_velocity,
        state.wheel_travel, state.motion_ratio, state.camber_angle, state.camber_gain,
        state.half_track, state.roll_center_height, state.kingpin_inclination,
        state.scrub_radius)


def is_publishable(sample: CornerSample, wheel_travel: float) -> bool:
    """Return True when every field is finite and the solve reached the shaker's travel."""
    return all(math.isfinite(value) for value in sample) and (
        abs(sample.wheel_travel - wheel_travel) <= TRAVEL_TOLERANCE)


def _format(value: float, digits: int = 9) -> str:
    return 'n/a' if math.isnan(value) else f'{value:.{digits}g}'


def build_corner_status(name: str, hardware_id: str, config: MacPhersonConfig,
                        stats: RateStats, guarded_samples: int,
                        sample: Optional[CornerSample]) -> DiagnosticStatus:
    """
    Judge the health of the node: ERROR without samples or below 50 % of the rate.

    WARN below 95 % or with guarded samples in the window (the thresholds of
    :mod:`iscm_ros.node.diagnostics`); ERROR when the last wheel travel lies outside
    the travel range.  Reports the travel margins and the design values.
    """
    corner = config.corner
    rate = config.publish_rate
    errors, warnings = [], []
    if stats.samples == 0:
        errors.append(f'no sample published in the last {stats.window:.3g} s')
    elif stats.achieved_rate < ERROR_RATE_FRACTION * rate:
        errors.append(f'rate {stats.achieved_rate:.4g} Hz < {ERROR_RATE_FRACTION:.0%} of '
                      f'publish_rate {rate:.4g} Hz')
    elif stats.achieved_rate < WARN_RATE_FRACTION * rate:
        warnings.append(f'rate {stats.achieved_rate:.4g} Hz < {WARN_RATE_FRACTION:.0%} of '
                        f'publish_rate {rate:.4g} Hz')
    rebound_limit, bump_limit = corner.wheel_travel_range
    travel = math.nan if sample is None else sample.wheel_travel
    if not math.isnan(travel) and not rebound_limit <= travel <= bump_limit:
        errors.append(f'wheel_travel {travel:.9g} m outside the travel range '
                      f'[{rebound_limit:.9g}, {bump_limit:.9g}] m')
    if stats.guarded:
        warnings.append(f'{stats.guarded} guarded sample(s) in the last {stats.window:.3g} s')
    status = DiagnosticStatus(name=name, hardware_id=hardware_id)
    if errors:
        status.level, status.message = DiagnosticStatus.ERROR, '; '.join(errors + warnings)
    elif warnings:
        status.level, status.message = DiagnosticStatus.WARN, '; '.join(warnings)
    else:
        status.level = DiagnosticStatus.OK
        status.message = f'publishing at {stats.achieved_rate:.4g} Hz'
    design = corner.state(0.0)
    values = [
        ('achieved rate [Hz]', _format(stats.achieved_rate, 6)),
        ('publish_rate [Hz]', _format(rate, 6)),
        ('period jitter p99 [ms]', _format(stats.jitter_p99 * 1e3, 4)),
        ('period jitter max [ms]', _format(stats.jitter_max * 1e3, 4)),
        ('guarded samples in window', str(stats.guarded)),
        ('guarded samples total', str(guarded_samples)),
        ('wheel_travel [m]', _format(travel)),
        ('travel margin to bump [m]', _format(bump_limit - travel)),
        ('travel margin to rebound [m]', _format(travel - rebound_limit)),
        ('side', corner.hardpoints.side),
        ('ground_length L1 [m]', repr(corner.ground_length)),
        ('crank_length L2 [m]', repr(corner.crank_length)),
        ('slider_offset L4 [m]', repr(corner.slider_offset)),
        ('assembly_branch', corner.assembly_branch),
    ] + [(f'design {field} [{unit}]', _format(getattr(design, field))) for field, unit in (
        ('strut_length', 'm'), ('motion_ratio', '-'), ('camber_angle', 'rad'),
        ('camber_gain', 'rad/m'), ('half_track', 'm'), ('roll_center_height', 'm'),
        ('kingpin_inclination', 'rad'), ('scrub_radius', 'm'))]
    status.values = [KeyValue(key=key, value=value) for key, value in values]
    return status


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


class MacPhersonNode(Node):
    """Publishes joint_states and the Float64 outputs of one MacPherson corner."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(MACPHERSON_NODE_NAME, **kwargs)
        for warning in unknown_parameter_warnings(self._parameter_overrides):
            self.get_logger().warning(warning)
        # The one validation of the start-up values, those rcl resolved, before declaring.
        self._config = build_config(
            {name: parameter.value for name, parameter in self._parameter_overrides.items()})
        self._validated: Optional[MacPhersonConfig] = None
        self.declare_parameters('', [(spec.name, spec.default, _descriptor(spec.name))
                                     for spec in PARAMETERS])
        self._use_sim_time = self.get_parameter('use_sim_time').value
        # The shaker's phase 2 pi f t as a crank angle: anchored, never integrated.
        self._timeline = CrankTimeline(0.0, TWO_PI * self._config.drive.frequency, 0.0)
        self._design_camber = self._config.corner.state(0.0).camber_angle
        self._last_ns: Optional[int] = None
        self._last_sample: Optional[CornerSample] = None
        self.guarded_samples = 0
        self._rate_monitor = RateMonitor()
        self._ticks_to_markers = 1

        self._state_publisher = StatePublisher(
            self, CornerSample._fields, self._config.joint_names, JOINT_POSITION_FIELDS,
            JOINT_VELOCITY_FIELDS, MACPHERSON_FLOAT_TOPICS)
        if not self._state_publisher.serialised:
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        self._markers = MacPhersonMarkers(self._config.corner, self._config.frame_id)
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
            self.get_logger().info('use_sim_time is true: waiting for /clock')

    @property
    def config(self) -> MacPhersonConfig:
        """Return the parameter set in force."""
        return self._config

    def _describe(self) -> str:
        config = self._config
        corner, drive = config.corner, config.drive
        return (f'configured: {corner.hardpoints.side} corner, '
                f'ground_length={corner.ground_length:.6g} m, '
                f'crank_length={corner.crank_length:.6g} m, '
                f'slider_offset={corner.slider_offset:.6g} m, '
                f'assembly_branch={corner.assembly_branch}; wheel_travel '
                f'[{corner.wheel_travel_range[0]:.6g}, {corner.wheel_travel_range[1]:.6g}] m, '
                f'strut_length [{corner.strut_length_range[0]:.6g}, '
                f'{corner.strut_length_range[1]:.6g}] m; shaker {drive.offset} m + '
                f'{drive.amplitude} m sin(2 pi {drive.frequency} Hz t); '
                f'publish_rate={config.publish_rate} Hz')

    # --- parameters -----------------------------------------------------------------------
    def _values_in_force(self) -> dict[str, Any]:
        return {name: plain(self.get_parameter(name).value) for name in SPECS}

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        self._validated = None
        values = self._values_in_force()
        values.update({parameter.name: parameter.value for parameter in parameters})
        try:
            # Kept for _apply_parameters: the corner's range search is the costly part.
            self._validated = build_config(values)
        except ConfigError as error:
            for parameter in parameters:
                # rclpy already copied the refused value's type into the (dynamically typed)
                # descriptor: give it back the type of the value in force.
                self.set_descriptor(parameter.name, self.describe_parameter(parameter.name))
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        old = self._config
        # rclpy applies exactly the set _validate_parameters has just accepted.
        self._config = self._validated or build_config(self._values_in_force())
        self._validated = None
        corner = self._config.corner
        if (corner.hardpoints, corner.travel) != (old.corner.hardpoints, old.corner.travel):
            self._markers = MacPhersonMarkers(corner, self._config.frame_id)
            self._design_camber = corner.state(0.0).camber_angle
            self._ticks_to_markers = 1
        if self._config.drive.frequency != old.drive.frequency:
            # Re-anchor now: the phase stays continuous, the new frequency applies from here.
            now_ns = self.get_clock().now().nanoseconds
            self._timeline.reanchor(now_ns, now_ns,
                                    velocity=TWO_PI * self._config.drive.frequency)
        if self._config.publish_rate != old.publish_rate:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / self._config.publish_rate, self._tick)
        self.get_logger().info(self._describe())

    # --- the tick -------------------------------------------------------------------------
    def _tick(self) -> None:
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
                'the shaker at the new time')
            self._timeline.reanchor(now_ns, self._last_ns)
            self._rate_monitor.reset()
        self._last_ns = now_ns
        config = self._config
        drive = config.drive
        phase, phase_rate, _ = self._timeline.at(now_ns)
        travel = drive.offset + drive.amplitude * math.sin(phase)
        sample = None
        try:
            state = config.corner.state_at_wheel_travel(travel)
            sample = corner_sample(config.corner, self._design_camber, state,
                                   drive.amplitude * phase_rate * math.cos(phase))
        except (ArithmeticError, SuspensionError):  # what is_publishable would refuse, raised
            pass
        if sample is None or not is_publishable(sample, travel):
            self.guarded_samples += 1
            self._rate_monitor.guard(now_ns)
            self.get_logger().warning(
                f'guarded an invalid sample ({self.guarded_samples} so far) at wheel_travel '
                f'{travel!r} m: {sample}', throttle_duration_sec=5.0)
            return
        self._last_sample = sample
        self._state_publisher.publish(now_ns, sample)
        self._rate_monitor.tick(now_ns)
        if config.marker_divider:
            self._ticks_to_markers -= 1
            if self._ticks_to_markers <= 0:
                self._ticks_to_markers = config.marker_divider
                self._marker_publisher.publish(self._markers.update(sample, now_ns))

    def _publish_diagnostics(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        stats = self._rate_monitor.stats(now_ns, self._config.publish_rate)
        status = build_corner_status(f'{self.get_name()}: corner kinematics',
                                     self.get_fully_qualified_name(), self._config, stats,
                                     self.guarded_samples, self._last_sample)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros macpherson_node``: 0 on clean exit, 1 on bad input."""
    return run(MacPhersonNode, SPECS, MACPHERSON_NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
