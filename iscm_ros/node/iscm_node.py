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

With ``managed:=true`` it is a managed (lifecycle) node, through the node skeleton
(:class:`~iscm_ros.node.managed.ManagedNode`): it starts unconfigured and only
``~/change_state`` moves it on.  configure validates the parameters in force and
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
from typing import Optional

from iscm_ros.drives import CrankDrive, DriveResult, sine_motion_at_phase
from iscm_ros.interface import (FLOAT_TOPICS, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                                NODE_NAME)
from iscm_ros.kinematics import loop_closure_residual, MechanismState, solve_state
from iscm_ros.kinematics.closed_form import TWO_PI
from iscm_ros.node.diagnostics import build_status
from iscm_ros.node.managed import ManagedNode, Unpublishable
from iscm_ros.node.markers import MechanismMarkers
from iscm_ros.node.runtime import run
from iscm_ros.node.state_publisher import StateLayout
from iscm_ros.parameters import NodeConfig, SPECS
from iscm_ros.parameters.drive import CLOCK_MODE, FOLLOW_MODE, OSCILLATE_MODE
from iscm_ros.parameters.iscm_node import TABLE
from rclpy.node import Node

#: A state whose loop does not close to this fraction of L1 is never published.
LOOP_CLOSURE_TOLERANCE = 1e-9
RUNTIME_CRANK_PARAMETERS = ('crank_velocity', 'crank_acceleration')
#: Per drive.mode, the parameters whose change re-anchors the timeline.
RETIMING_PARAMETERS = {CLOCK_MODE: RUNTIME_CRANK_PARAMETERS, OSCILLATE_MODE: ('drive.frequency',)}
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

    Below, its parts of the node skeleton (:class:`~iscm_ros.node.managed.ManagedNode`).
    """

    table = TABLE
    layout = StateLayout(MechanismState._fields, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                         FLOAT_TOPICS, FLOAT_TOPIC_ORDERS)
    status_builder = staticmethod(build_status)
    diagnostics_name = 'kinematics'
    motion_name = 'crank'

    # --- parts ----------------------------------------------------------------------------
    def _prepare(self, config: NodeConfig) -> None:
        self._oscillate = config.drive.mode == OSCILLATE_MODE

    def _timeline_motion(self, config: NodeConfig) -> tuple[float, float, float]:
        # clock: theta2(t); oscillate: the sine's phase 2 pi f t.
        return _timeline_motion(config)

    def _create_markers(self, config: NodeConfig) -> MechanismMarkers:
        return MechanismMarkers(config.geometry, config.frame_id)

    def _create_drive(self, config: NodeConfig, start_ns: int) -> CrankDrive:
        drive = config.drive
        return CrankDrive(config.geometry, drive.role, drive.joint, drive.crank_side,
                          drive.timeout, drive.cutoff_frequency, drive.max_rate,
                          start_ns=start_ns)

    def _solve_tick(self, now_ns: int, motion: tuple[float, float, float]) -> MechanismState:
        crank = motion
        if self._oscillate:
            drive = self._config.drive
            crank = sine_motion_at_phase(drive.offset, drive.amplitude, crank[1], crank[0])
        return self._solve(*crank)

    def _solve_input(self, result: DriveResult) -> tuple[int, MechanismState, int]:
        crank = result.crank
        velocity, acceleration = crank.crank_velocity, crank.crank_acceleration
        # What is known: 0 the positions, 1 the velocities too, 2 everything.
        order = 0 if velocity is None else 1 if acceleration is None else 2
        state = self._solve(crank.crank_angle, 0.0 if velocity is None else velocity,
                            0.0 if acceleration is None else acceleration)
        return crank.stamp_ns, state, order

    def _solve(self, angle: float, velocity: float, acceleration: float) -> MechanismState:
        """Return the state at the crank's motion; Unpublishable if it is not publishable."""
        try:
            state = solve_state(self._config.geometry, angle, velocity, acceleration)
        except (ArithmeticError, ValueError):  # what is_publishable would refuse, raised
            state = None
        if state is None or not is_publishable(state, self._config):
            raise Unpublishable(state)
        return state

    def _reconfigure(self, old: NodeConfig, changed: set[str]) -> None:
        config = self._config
        geometry = config.geometry
        if geometry != self._markers.geometry:
            self._markers.set_geometry(geometry)
        if changed & set(RETIMING_PARAMETERS.get(config.drive.mode, ())):
            _, velocity, acceleration = _timeline_motion(config)
            self._reanchor(
                velocity=velocity if changed & {'crank_velocity', 'drive.frequency'} else None,
                acceleration=acceleration)
        if self._drive_input is not None:
            self._drive_input.drive.set_geometry(geometry)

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


def _timeline_motion(config: NodeConfig) -> tuple[float, float, float]:
    """Return the timeline's (start, rate, acceleration): the crank's, or the sine's phase."""
    if config.drive.mode == OSCILLATE_MODE:
        return 0.0, TWO_PI * config.drive.frequency, 0.0
    return config.initial_crank_angle, config.crank_velocity, config.crank_acceleration


def _describe_drive(config: NodeConfig) -> str:
    drive = config.drive
    if drive.mode == OSCILLATE_MODE:
        return (f'; drive oscillate: theta2 = {drive.offset} rad + {drive.amplitude} rad '
                f'sin(2 pi {drive.frequency} Hz t)')
    if drive.mode == FOLLOW_MODE:
        return (f'; drive joint_state: {drive.joint} ({drive.role}, crank_side '
                f'{drive.crank_side}) on drive_joint_states, timeout {drive.timeout} s, '
                f'cutoff {drive.cutoff_frequency} Hz, max_rate {drive.max_rate} /s')
    return ''


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros iscm_node``; 0 on a clean shutdown, 1 on bad input."""
    return run(IscmNode, SPECS, NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
