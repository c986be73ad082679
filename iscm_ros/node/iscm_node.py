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
iscm_node: publishes the ISCM state on a timer, or once per sample of a driven input.

The thin ROS shell around the kinematics core: it declares the parameters of
:mod:`iscm_ros.parameters.iscm_node`, turns the node clock into a crank angle with
:class:`~iscm_ros.kinematics.crank_timeline.CrankTimeline`, solves the mechanism with
:func:`iscm_ros.kinematics.solve_state` and publishes the result.  All the
maths lives in the ROS-free modules.

``drive.mode`` (docs/drives.md) picks what moves the crank: ``clock`` (the default, the
theta2(t) polynomial above), ``oscillate`` (theta2 = offset + amplitude sin(phase), the
phase 2 pi f t kept by the same timeline, so it is exact, follows sim time and stays
continuous when ``drive.frequency`` changes) or ``joint_state``: no timer, one state per
accepted ``drive_joint_states`` sample (:class:`~iscm_ros.node.drive_input.DriveInput`,
:class:`~iscm_ros.drives.CrankDrive`), stamped with the sample's stamp; a velocity or
acceleration not estimated yet is left out (:meth:`StatePublisher.publish_known`).
Every publisher and the drive subscription take ``qos_overrides.*`` (rclpy's
``QoSOverridingOptions``).

With ``managed:=true`` it is a managed (lifecycle) node: it starts unconfigured and
only ``~/change_state`` moves it on.  configure validates the parameters in force and
creates the state and marker publishers; activate starts the tick timer; deactivate
stops it, so nothing is published; cleanup, shutdown and error processing release the
publishers, the markers and the timer.  The crank is frozen while inactive: activation
re-anchors the timeline so that it resumes from the angle (and velocity) of the last
published sample, as if the pause had not happened.  With the joint_state drive, activate
creates the subscription and a fresh drive (sample history and counts start again) and
deactivate destroys it.  /diagnostics is published in every state and names it.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Optional

from iscm_ros.drives import CrankDrive, DriveResult, sine_motion_at_phase
from iscm_ros.interface import (FLOAT_TOPICS, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                                NODE_NAME)
from iscm_ros.kinematics import (CrankTimeline, loop_closure_residual, MechanismState,
                                 solve_state, TickClock)
from iscm_ros.kinematics.closed_form import TWO_PI
from iscm_ros.node.diagnostics import build_diagnostic_array, build_status, idle_status
from iscm_ros.node.drive_input import DriveInput, is_qos_override
from iscm_ros.node.managed import ManagedNode
from iscm_ros.node.markers import MechanismMarkers
from iscm_ros.node.runtime import run
from iscm_ros.parameters import (build_config, ConfigError, NodeConfig, PARAMETERS, SPECS,
                                 unknown_parameter_warnings)
from iscm_ros.parameters.iscm_node import DRIVE_LIMIT_PARAMETERS
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

#: A state whose loop does not close to this fraction of L1 is never published.
LOOP_CLOSURE_TOLERANCE = 1e-9
RUNTIME_CRANK_PARAMETERS = ('crank_velocity', 'crank_acceleration')
#: Per drive.mode, the parameters whose change re-anchors the timeline.
RETIMING_PARAMETERS = {'clock': RUNTIME_CRANK_PARAMETERS, 'oscillate': ('drive.frequency',)}
#: Time-derivative order of each Float64 topic: what a driven sample may not know yet.
FLOAT_TOPIC_ORDERS = {
    'coupler_length': 0, 'coupler_velocity': 1, 'coupler_acceleration': 2,
    'slider_angle': 0, 'slider_angular_velocity': 1, 'slider_angular_acceleration': 2,
}


def is_publishable(state: MechanismState, config: NodeConfig) -> bool:
    """Return True when every field is finite and the loop closes."""
    geometry = config.geometry
    # The residual is a difference of points at distance up to L1 + L2 from O.
    return all(math.isfinite(value) for value in state) and (
        loop_closure_residual(geometry, state)
        <= LOOP_CLOSURE_TOLERANCE * (geometry.ground_length + geometry.crank_length))


class IscmNode(ManagedNode, Node):
    """
    Publishes joint_states and the Float64 state topics of one ISCM.

    A plain Node unless the read-only parameter ``managed`` is true: only then does it
    initialise its lifecycle part (state machine and ``~/change_state`` services).
    """

    def __init__(self, **kwargs: Any) -> None:
        self._last_state: Optional[MechanismState] = None
        self._start_node(NODE_NAME, SPECS, PARAMETERS, build_config, unknown_parameter_warnings,
                         **kwargs)

    @property
    def config(self) -> Optional[NodeConfig]:
        """Return the parameter set in force (None while a managed node is unconfigured)."""
        return self._config

    # --- outputs: what configure creates and cleanup releases -----------------------------
    def _create_outputs(self, config: NodeConfig) -> None:
        self._config = config
        mode = config.drive.mode
        self._oscillate = mode == 'oscillate'
        # clock: theta2(t); oscillate: the sine's phase 2 pi f t; joint_state: no timeline.
        self._timeline = None if mode == 'joint_state' else CrankTimeline(
            *_timeline_motion(config))
        self._ticks = None if self._timeline is None else TickClock(self._timeline,
                                                                    self._use_sim_time)
        self._last_state = None
        self._ticks_to_markers = 1
        self._marker_divider = config.marker_divider
        # Every publisher made from here on is an output (StatePublisher keeps only their
        # publish methods): cleanup destroys them all, also after a failure half-way.
        self._publishers_before_outputs = set(self.publishers)
        self._state_publisher = self._create_state_publisher(
            MechanismState._fields, config.joint_names, JOINT_POSITION_FIELDS,
            JOINT_VELOCITY_FIELDS, FLOAT_TOPICS, FLOAT_TOPIC_ORDERS)
        self._markers = MechanismMarkers(config.geometry, config.frame_id)
        self._marker_publisher = self._create_marker_publisher()
        self.get_logger().info(self._describe())

    def _start_ticks(self) -> None:
        """Start publishing: the tick timer, or (joint_state) the drive subscription."""
        config = self._config
        drive = config.drive
        if drive.mode != 'joint_state':
            self._start_timer(1.0 / config.publish_rate, self._tick)
            return
        crank_drive = CrankDrive(config.geometry, drive.role, drive.joint, drive.crank_side,
                                 drive.timeout, drive.cutoff_frequency, drive.max_rate,
                                 start_ns=self.get_clock().now().nanoseconds)
        self._drive_input = DriveInput(self, crank_drive, self._follow)

    # --- lifecycle hooks (managed only; the transitions are ManagedNode's) -----------------
    def _config_in_force(self) -> NodeConfig:
        return build_config(self._values_in_force())

    def _resume(self) -> None:
        if self._ticks is not None:
            # Carry the state of the last sample to now: no jump over the pause.
            self._ticks.resume(self.get_clock().now().nanoseconds)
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
                f'{geometry.max_coupler_length:.6g} m (crank pi rad)' + _describe_drive(config))

    # --- parameters -----------------------------------------------------------------------
    def _values_in_force(self) -> dict[str, Any]:
        return {name: self.get_parameter(name).value for name in SPECS}

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        # rclpy declares (and checks) its own qos_overrides.* when a publisher is made.
        parameters = [p for p in parameters if not is_qos_override(p.name)]
        if not parameters:
            return SetParametersResult(successful=True)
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
        changed = {p.name for p in parameters if not is_qos_override(p.name)}
        if self._config is None or not changed:
            return  # a managed node, unconfigured: configure reads the values in force
        old_rate = self._config.publish_rate
        self._config = build_config(self._values_in_force())
        self._marker_divider = self._config.marker_divider
        geometry = self._config.geometry
        if geometry != self._markers.geometry:
            self._markers.set_geometry(geometry)
        mode = self._config.drive.mode
        if changed & set(RETIMING_PARAMETERS.get(mode, ())):
            # Re-anchor now: the angle (phase) stays continuous, the new rates apply from
            # here.  Inactive, the motion is frozen at the last tick: re-anchor there instead.
            now_ns = self.get_clock().now().nanoseconds
            if self._timer is None and self._ticks.last_ns is not None:
                now_ns = self._ticks.last_ns
            _, velocity, acceleration = _timeline_motion(self._config)
            self._timeline.reanchor(
                now_ns, now_ns,
                velocity=velocity if changed & {'crank_velocity', 'drive.frequency'} else None,
                acceleration=acceleration)
        if self._drive_input is not None:
            drive = self._config.drive
            self._drive_input.drive.set_geometry(geometry)
            if changed & set(DRIVE_LIMIT_PARAMETERS):
                self._drive_input.drive.set_limits(drive.timeout, drive.cutoff_frequency,
                                                   drive.max_rate)
        if self._config.publish_rate != old_rate and self._timer is not None:
            self._stop_ticks()
            self._start_ticks()
        self.get_logger().info(self._describe())

    # --- the tick -------------------------------------------------------------------------
    def _tick(self) -> None:
        # The clock handle's time point: the same ns as Clock.now(), without its Time object.
        now_ns = self.get_clock().handle.get_now().nanoseconds
        jumped_back_ns = self._ticks.advance(now_ns)
        if jumped_back_ns is None:
            return  # no /clock yet, or a paused one: no duplicate stamps
        if jumped_back_ns:
            self.get_logger().warning(
                f'clock jumped back {jumped_back_ns * 1e-9:.6g} s: re-anchoring '
                'the crank at the new time')
            self._rate_monitor.reset()
        crank = self._timeline.at(now_ns)
        if self._oscillate:
            drive = self._config.drive
            crank = sine_motion_at_phase(drive.offset, drive.amplitude, crank[1], crank[0])
        try:
            state = solve_state(self._config.geometry, *crank)
        except (ArithmeticError, ValueError):  # what is_publishable would refuse, raised
            state = None
        if state is None or not is_publishable(state, self._config):
            self._guard(now_ns, state)
            return
        self._last_state = state
        self._publish(now_ns, state)
        self._rate_monitor.tick(now_ns)

    def _follow(self, result: DriveResult, receipt_ns: int) -> None:
        """Solve and publish one accepted drive sample, stamped with its own stamp."""
        crank = result.crank
        velocity, acceleration = crank.crank_velocity, crank.crank_acceleration
        # What is known: 0 the positions, 1 the velocities too, 2 everything.
        order = 0 if velocity is None else 1 if acceleration is None else 2
        try:
            state = solve_state(self._config.geometry, crank.crank_angle,
                                0.0 if velocity is None else velocity,
                                0.0 if acceleration is None else acceleration)
        except (ArithmeticError, ValueError):  # what is_publishable would refuse, raised
            state = None
        if state is None or not is_publishable(state, self._config):
            self._guard(receipt_ns, state)
            return
        self._last_state = state
        self._publish(crank.stamp_ns, state, order)
        self._rate_monitor.tick(receipt_ns)

    def _guard(self, now_ns: int, state: Optional[MechanismState]) -> None:
        self.guarded_samples += 1
        self._rate_monitor.guard(now_ns)
        self.get_logger().warning(
            f'guarded an invalid sample ({self.guarded_samples} so far): {state}',
            throttle_duration_sec=5.0)

    def _publish(self, now_ns: int, state: MechanismState, order: int = 2) -> None:
        if order == 2:
            self._state_publisher.publish(now_ns, state)
        else:
            self._state_publisher.publish_known(now_ns, state, order)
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
            drive = None if self._drive_input is None else self._drive_input.health(now_ns)
            status = build_status(name, self.get_fully_qualified_name(), self._config, stats,
                                  self.guarded_samples, self._last_state,
                                  lifecycle_state=state, drive=drive)
        else:
            status = idle_status(name, self.get_fully_qualified_name(), state, self._refusal)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))


def _timeline_motion(config: NodeConfig) -> tuple[float, float, float]:
    """Return the timeline's (start, rate, acceleration): the crank's, or the sine's phase."""
    if config.drive.mode == 'oscillate':
        return 0.0, TWO_PI * config.drive.frequency, 0.0
    return config.initial_crank_angle, config.crank_velocity, config.crank_acceleration


def _describe_drive(config: NodeConfig) -> str:
    drive = config.drive
    if drive.mode == 'oscillate':
        return (f'; drive oscillate: theta2 = {drive.offset} rad + {drive.amplitude} rad '
                f'sin(2 pi {drive.frequency} Hz t)')
    if drive.mode == 'joint_state':
        return (f'; drive joint_state: {drive.joint} ({drive.role}, crank_side '
                f'{drive.crank_side}) on drive_joint_states, timeout {drive.timeout} s, '
                f'cutoff {drive.cutoff_frequency} Hz, max_rate {drive.max_rate} /s')
    return ''


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros iscm_node``; 0 on a clean shutdown, 1 on bad input."""
    return run(IscmNode, SPECS, NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
