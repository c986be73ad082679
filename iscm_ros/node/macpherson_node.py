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

With ``managed:=true`` it is a managed (lifecycle) node, with iscm_node's transitions
(:class:`~iscm_ros.node.managed.ManagedNode`): configure validates the parameters in
force and creates the state and marker publishers; activate starts the tick timer;
deactivate stops it; cleanup, shutdown and error processing release the publishers, the
markers and the timeline.  The shaker is frozen while inactive: activation re-anchors its
phase so that it resumes from the phase (and rate) of the last published sample, as if the
pause had not happened.  /diagnostics is published in every state and names it.

``drive.mode`` (docs/drives.md) picks what moves the corner: ``clock`` (the default, the
shaker above) or ``joint_state``: no timer, one sample per accepted ``drive_joint_states``
message (:class:`~iscm_ros.node.drive_input.DriveInput`,
:class:`~iscm_ros.drives.corner_drive.CornerDrive`), stamped with its stamp.  The
followed joint is the lower arm (a ride-height sensor: forward solve) or the strut (a
damper potentiometer: closed-form inverse).  Until the lower-arm rate is known (the
message's, else estimated) the velocities are left out: an empty JointState velocity, no
``strut_velocity``.  With the joint_state drive, activate creates the subscription and a
fresh drive (sample history and counts start again) and deactivate destroys it.  Every
publisher and the drive subscription take ``qos_overrides.*`` (rclpy's
``QoSOverridingOptions``).

``drive.mode: road`` makes it a live ride plant (docs/ride_node.md): the quarter car of
:mod:`iscm_ros.ride` stepped on its own grid by :class:`~iscm_ros.ride.plant.RidePlant`,
with ``strut_force_command`` and, for ``road.profile: topic``, ``road_height_command`` as
inputs and six more Float64 outputs; the wiring is :mod:`iscm_ros.node.ride_plant`.
"""

from __future__ import annotations

import math
import sys
from typing import Any, NamedTuple, Optional

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from iscm_ros.drives.corner_drive import CornerDrive, CornerDriveResult
from iscm_ros.drives.timeout import Level
from iscm_ros.interface import MACPHERSON_FLOAT_TOPICS, MACPHERSON_NODE_NAME
from iscm_ros.kinematics import CrankTimeline, TickClock
from iscm_ros.node.diagnostics import (build_diagnostic_array, DriveHealth, ERROR_RATE_FRACTION,
                                       idle_status, LIFECYCLE_STATE_KEY, RateStats,
                                       WARN_RATE_FRACTION)
from iscm_ros.node.drive_input import DriveInput, is_qos_override
from iscm_ros.node.macpherson_markers import MacPhersonMarkers
from iscm_ros.node.managed import ManagedNode
from iscm_ros.node.runtime import run
from iscm_ros.parameters import ConfigError
from iscm_ros.parameters.macpherson_node import (build_config, DRIVE_LIMIT_PARAMETERS,
                                                 MacPhersonConfig, PARAMETERS, plain, SPECS,
                                                 unknown_parameter_warnings)
from iscm_ros.suspension import CornerState, MacPhersonCorner, SuspensionError
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

#: A solve whose wheel travel misses the shaker's by more than this [m] is never published.
TRAVEL_TOLERANCE = 1e-12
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
#: Float64 topics that are time derivatives (left out until the rate is known); the rest,
#: motion_ratio and camber_gain included (derivatives over the travel), are positions.
FLOAT_TOPIC_ORDERS = {topic: int(topic == 'strut_velocity') for topic in MACPHERSON_FLOAT_TOPICS}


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
                        sample: Optional[CornerSample],
                        lifecycle_state: Optional[str] = None,
                        drive: Optional[DriveHealth] = None) -> DiagnosticStatus:
    """
    Judge the health of the node: ERROR without samples or below 50 % of the rate.

    WARN below 95 % or with guarded samples in the window (the thresholds of
    :mod:`iscm_ros.node.diagnostics`); ERROR when the last wheel travel lies outside
    the travel range.  Reports the travel margins and the design values, and a managed
    node's ``lifecycle_state`` ('active'; None for an unmanaged node).  A node following
    ``drive_joint_states`` gives its ``drive``
    (:func:`~iscm_ros.node.diagnostics.drive_health`): the input's age is judged instead
    of the rate (WARN past ``drive.timeout``, ERROR past 3 times it) and the drive's
    values (joint, age, accepted and refused counts) are added.
    """
    corner = config.corner
    rate = config.publish_rate
    errors, warnings = [], []
    if drive is not None:
        if drive.level == Level.ERROR:
            errors.append(drive.message)
        elif drive.level == Level.WARN:
            warnings.append(drive.message)
    elif stats.samples == 0:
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
    elif drive is not None:
        status.level = DiagnosticStatus.OK
        status.message = f'following the drive at {stats.achieved_rate:.4g} Hz; {drive.message}'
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
    if drive is not None:
        values += drive.values
    if lifecycle_state is not None:
        values.append((LIFECYCLE_STATE_KEY, lifecycle_state))
    status.values = [KeyValue(key=key, value=value) for key, value in values]
    return status


class MacPhersonNode(ManagedNode, Node):
    """
    Publishes joint_states and the Float64 outputs of one MacPherson corner.

    A plain Node unless the read-only parameter ``managed`` is true: only then does it
    initialise its lifecycle part (state machine and ``~/change_state`` services).
    """

    def __init__(self, **kwargs: Any) -> None:
        self._last_sample: Optional[CornerSample] = None
        self._road: Any = None  # drive.mode road: the plant (iscm_ros.node.ride_plant)
        self._validated: Optional[MacPhersonConfig] = None
        self._start_node(MACPHERSON_NODE_NAME, SPECS, PARAMETERS, build_config,
                         unknown_parameter_warnings, **kwargs)

    @property
    def config(self) -> Optional[MacPhersonConfig]:
        """Return the parameter set in force (None while a managed node is unconfigured)."""
        return self._config

    # --- outputs: what configure creates and cleanup releases -----------------------------
    def _create_outputs(self, config: MacPhersonConfig) -> None:
        # Every publisher made from here on is an output (StatePublisher keeps only their
        # publish methods): cleanup destroys them all, also after a failure half-way.
        self._publishers_before_outputs = set(self.publishers)
        self._config = config
        # The shaker's phase 2 pi f t as a crank angle: anchored, never integrated.  The
        # joint_state and road drives have no timeline.
        self._timeline = None if config.joint_drive.mode != 'clock' else CrankTimeline(
            0.0, TWO_PI * config.drive.frequency, 0.0)
        self._ticks = None if self._timeline is None else TickClock(self._timeline,
                                                                    self._use_sim_time)
        self._design_camber = config.corner.state(0.0).camber_angle
        self._last_sample = None
        self._ticks_to_markers = 1
        fields, topics, orders = CornerSample._fields, MACPHERSON_FLOAT_TOPICS, FLOAT_TOPIC_ORDERS
        if config.road is not None:
            from iscm_ros.node import ride_plant  # it imports this module
            self._road = ride_plant.RoadDrive(self, config)
            fields, topics = ride_plant.RoadSample._fields, ride_plant.ROAD_FLOAT_TOPICS
            orders = ride_plant.ROAD_TOPIC_ORDERS
        self._state_publisher = self._create_state_publisher(
            fields, config.joint_names, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS, topics,
            orders)
        self._markers = MacPhersonMarkers(config.corner, config.frame_id)
        self._marker_publisher = self._create_marker_publisher()
        self.get_logger().info(self._describe())

    def _start_ticks(self) -> None:
        """Start publishing: the tick timer, or (joint_state) the drive subscription."""
        config = self._config
        follow = config.joint_drive
        if follow.mode == 'road':
            self._road.start_inputs()
            self._start_timer(1.0 / config.publish_rate, self._road_tick)
            return
        if follow.mode != 'joint_state':
            self._start_timer(1.0 / config.publish_rate, self._tick)
            return
        corner_drive = CornerDrive(config.corner, follow.role, follow.joint, follow.timeout,
                                   follow.cutoff_frequency, follow.max_rate,
                                   start_ns=self.get_clock().now().nanoseconds)
        self._drive_input = DriveInput(self, corner_drive, self._follow)

    # --- lifecycle hooks (managed only; the transitions are ManagedNode's) -----------------
    def _config_in_force(self) -> MacPhersonConfig:
        return build_config(self._values_in_force())

    def _resume(self) -> None:
        if self._ticks is not None:
            # Carry the state of the last sample to now: no jump over the pause.
            self._ticks.resume(self.get_clock().now().nanoseconds)
        if self._road is not None:
            self._road.resume()
        self._rate_monitor.reset()
        self._start_ticks()

    def _stop_ticks(self) -> None:
        ManagedNode._stop_ticks(self)
        if self._road is not None:
            self._road.destroy()

    def _describe(self) -> str:
        config = self._config
        corner, drive, follow = config.corner, config.drive, config.joint_drive
        if follow.mode == 'road':
            road = config.road
            motion = (f'drive road: quarter car on road.profile '
                      f"{'topic' if road.topic_road else road.ride.road.profile}, ride.step "
                      f'{road.step} s, strut_force_command held {road.command_timeout} s, '
                      f'clamped to +-{road.max_force} N, semi_active {road.semi_active}; '
                      f'publish_rate={config.publish_rate} Hz')
        elif follow.mode == 'joint_state':
            motion = (f'drive joint_state: {follow.joint} ({follow.role}) on '
                      f'drive_joint_states, timeout {follow.timeout} s, cutoff '
                      f'{follow.cutoff_frequency} Hz, max_rate {follow.max_rate} /s')
        else:
            motion = (f'shaker {drive.offset} m + {drive.amplitude} m sin(2 pi '
                      f'{drive.frequency} Hz t); publish_rate={config.publish_rate} Hz')
        return (f'configured: {corner.hardpoints.side} corner, '
                f'ground_length={corner.ground_length:.6g} m, '
                f'crank_length={corner.crank_length:.6g} m, '
                f'slider_offset={corner.slider_offset:.6g} m, '
                f'assembly_branch={corner.assembly_branch}; wheel_travel '
                f'[{corner.wheel_travel_range[0]:.6g}, {corner.wheel_travel_range[1]:.6g}] m, '
                f'strut_length [{corner.strut_length_range[0]:.6g}, '
                f'{corner.strut_length_range[1]:.6g}] m; {motion}')

    # --- parameters -----------------------------------------------------------------------
    def _values_in_force(self) -> dict[str, Any]:
        return {name: plain(self.get_parameter(name).value) for name in SPECS}

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        # rclpy declares (and checks) its own qos_overrides.* when a publisher is made.
        parameters = [p for p in parameters if not is_qos_override(p.name)]
        if not parameters:
            return SetParametersResult(successful=True)
        self._validated = None
        if self._config is not None and self._config.road is not None:
            from iscm_ros.parameters.ride_node import road_runtime_refusal
            reason = road_runtime_refusal({p.name: p.value for p in parameters})
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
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
        changed = {p.name for p in parameters if not is_qos_override(p.name)}
        if not changed:
            return  # rclpy's qos_overrides.*, declared while creating a publisher
        # rclpy applies exactly the set _validate_parameters has just accepted.
        validated, self._validated = self._validated, None
        old = self._config
        if old is None:
            return  # a managed node, unconfigured: configure reads the values in force
        self._config = validated or build_config(self._values_in_force())
        corner = self._config.corner
        if (corner.hardpoints, corner.travel) != (old.corner.hardpoints, old.corner.travel):
            self._markers = MacPhersonMarkers(corner, self._config.frame_id)
            self._design_camber = corner.state(0.0).camber_angle
            self._ticks_to_markers = 1
            if self._drive_input is not None:
                self._drive_input.drive.set_corner(corner)
        follow = self._config.joint_drive
        if self._drive_input is not None and changed & set(DRIVE_LIMIT_PARAMETERS):
            self._drive_input.drive.set_limits(follow.timeout, follow.cutoff_frequency,
                                               follow.max_rate)
        if self._timeline is not None and self._config.drive.frequency != old.drive.frequency:
            # Re-anchor now: the phase stays continuous, the new frequency applies from here.
            # Inactive, the shaker is frozen at the last tick: re-anchor there instead.
            now_ns = self.get_clock().now().nanoseconds
            if self._timer is None and self._ticks.last_ns is not None:
                now_ns = self._ticks.last_ns
            self._timeline.reanchor(now_ns, now_ns,
                                    velocity=TWO_PI * self._config.drive.frequency)
        if self._road is not None and self._config.road is not None:
            self._road.reconfigure(self._config, changed)
        if self._config.publish_rate != old.publish_rate and self._timer is not None:
            self._stop_ticks()
            self._start_ticks()
        self.get_logger().info(self._describe())

    # --- the tick -------------------------------------------------------------------------
    def _tick(self) -> None:
        now_ns = self.get_clock().handle.get_now().nanoseconds
        jumped_back_ns = self._ticks.advance(now_ns)
        if jumped_back_ns is None:
            return  # no /clock yet, or a paused one: no duplicate stamps
        if jumped_back_ns:
            self.get_logger().warning(
                f'clock jumped back {jumped_back_ns * 1e-9:.6g} s: re-anchoring '
                'the shaker at the new time')
            self._rate_monitor.reset()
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
        self._publish_markers(now_ns, sample)

    def _road_tick(self) -> None:
        """drive.mode road: step the plant to now, publish its state at its grid time."""
        from iscm_ros.node.ride_plant import road_sample
        now_ns = self.get_clock().handle.get_now().nanoseconds
        stamp_ns = self._road.advance(now_ns)
        if stamp_ns is None:
            return
        sample = road_sample(self._config.corner, self._design_camber, self._road.plant.output())
        if not all(math.isfinite(value) for value in sample):
            self.guarded_samples += 1
            self._rate_monitor.guard(now_ns)
            self.get_logger().warning(f'guarded an invalid sample ({self.guarded_samples} so '
                                      f'far): {sample}', throttle_duration_sec=5.0)
            return
        self._last_sample = sample
        self._state_publisher.publish(stamp_ns, sample)
        self._rate_monitor.tick(now_ns)
        self._publish_markers(stamp_ns, sample)

    def _follow(self, result: CornerDriveResult, receipt_ns: int) -> None:
        """Publish one accepted drive sample, stamped with its own stamp."""
        accepted = result.corner
        corner, state = self._config.corner, accepted.state
        velocity = accepted.lower_arm_velocity
        travel_velocity = 0.0 if velocity is None else velocity * corner.wheel_travel_rate(
            state.lower_arm_angle)
        sample = corner_sample(corner, self._design_camber, state, travel_velocity)
        if not is_publishable(sample, state.wheel_travel):
            self.guarded_samples += 1
            self._rate_monitor.guard(receipt_ns)
            self.get_logger().warning(
                f'guarded an invalid sample ({self.guarded_samples} so far): {sample}',
                throttle_duration_sec=5.0)
            return
        self._last_sample = sample
        if velocity is None:  # the positions only, until the rate is known
            self._state_publisher.publish_known(accepted.stamp_ns, sample, 0)
        else:
            self._state_publisher.publish(accepted.stamp_ns, sample)
        self._rate_monitor.tick(receipt_ns)
        self._publish_markers(accepted.stamp_ns, sample)

    def _publish_markers(self, stamp_ns: int, sample: CornerSample) -> None:
        divider = self._config.marker_divider
        if divider:
            self._ticks_to_markers -= 1
            if self._ticks_to_markers <= 0:
                self._ticks_to_markers = divider
                self._marker_publisher.publish(self._markers.update(sample, stamp_ns))

    def _publish_diagnostics(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        name = f'{self.get_name()}: corner kinematics'
        state = self.lifecycle_state
        if state in (None, 'active'):
            stats = self._rate_monitor.stats(now_ns, self._config.publish_rate)
            drive = None if self._drive_input is None else self._drive_input.health(now_ns)
            status = build_corner_status(name, self.get_fully_qualified_name(), self._config,
                                         stats, self.guarded_samples, self._last_sample,
                                         lifecycle_state=state, drive=drive)
            if self._road is not None:
                from iscm_ros.node.ride_plant import road_status
                road_status(status, self._road, now_ns)
        else:
            status = idle_status(name, self.get_fully_qualified_name(), state, self._refusal)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros macpherson_node``: 0 on clean exit, 1 on bad input."""
    return run(MacPhersonNode, SPECS, MACPHERSON_NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
