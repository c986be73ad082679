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

With ``managed:=true`` it is a managed (lifecycle) node, through the node skeleton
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
inputs and six more Float64 outputs; the wiring is :mod:`iscm_ros.node.ride_plant`, and
to the skeleton it is a self-timed timer mode (no timeline; ``_step_tick``).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Optional

from iscm_ros.drives import sine_motion_at_phase
from iscm_ros.drives.corner_drive import CornerDrive, CornerDriveResult
from iscm_ros.interface import MACPHERSON_FLOAT_TOPICS, MACPHERSON_NODE_NAME
from iscm_ros.kinematics.closed_form import TWO_PI
from iscm_ros.node.corner_sample import (corner_sample, CornerSample, FLOAT_TOPIC_ORDERS,
                                         is_publishable, JOINT_POSITION_FIELDS,
                                         JOINT_VELOCITY_FIELDS, TRAVEL_TOLERANCE)
from iscm_ros.node.diagnostics import build_corner_status
from iscm_ros.node.macpherson_markers import MacPhersonMarkers
from iscm_ros.node.managed import ManagedNode, Unpublishable
from iscm_ros.node.ride_plant import (ROAD_FLOAT_TOPICS, road_sample, road_status,
                                      ROAD_TOPIC_ORDERS, RoadDrive, RoadSample)
from iscm_ros.node.runtime import run
from iscm_ros.node.state_publisher import StateLayout
from iscm_ros.parameters.drive import FOLLOW_MODE, ROAD_MODE
from iscm_ros.parameters.macpherson_node import MacPhersonConfig, SPECS, TABLE
from iscm_ros.parameters.ride_node import road_runtime_refusal
from iscm_ros.suspension import SuspensionError
from rclpy.node import Node

__all__ = ['corner_sample', 'CornerSample', 'FLOAT_TOPIC_ORDERS', 'is_publishable',
           'JOINT_POSITION_FIELDS', 'JOINT_VELOCITY_FIELDS', 'MacPhersonNode', 'main',
           'ROAD_LAYOUT', 'TRAVEL_TOLERANCE']

#: drive.mode road's state topics: the corner's and the plant's.
ROAD_LAYOUT = StateLayout(RoadSample._fields, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                          ROAD_FLOAT_TOPICS, ROAD_TOPIC_ORDERS)


class MacPhersonNode(ManagedNode, Node):
    """
    Publishes joint_states and the Float64 outputs of one MacPherson corner.

    Below, its parts of the node skeleton (:class:`~iscm_ros.node.managed.ManagedNode`).
    """

    table = TABLE
    layout = StateLayout(CornerSample._fields, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                         MACPHERSON_FLOAT_TOPICS, FLOAT_TOPIC_ORDERS)
    status_builder = staticmethod(build_corner_status)
    diagnostics_name = 'corner kinematics'
    motion_name = 'shaker'
    input_modes = frozenset({FOLLOW_MODE, ROAD_MODE})

    #: drive.mode road: the plant, its inputs and its time anchor; else None.
    _road: Optional[RoadDrive] = None

    # --- parts ----------------------------------------------------------------------------
    def _layout(self, config: MacPhersonConfig) -> StateLayout:
        return self.layout if config.road is None else ROAD_LAYOUT

    def _prepare(self, config: MacPhersonConfig) -> None:
        self._design_camber = config.corner.state(0.0).camber_angle
        self._road = None if config.road is None else RoadDrive(self, config)

    def _timeline_motion(self, config: MacPhersonConfig) -> Optional[tuple[float, float,
                                                                           float]]:
        # The shaker's phase 2 pi f t as a crank angle; the road plant keeps its own time.
        if config.road is not None:
            return None
        return 0.0, TWO_PI * config.drive.frequency, 0.0

    def _create_markers(self, config: MacPhersonConfig) -> MacPhersonMarkers:
        return MacPhersonMarkers(config.corner, config.frame_id)

    def _create_drive(self, config: MacPhersonConfig, start_ns: int) -> CornerDrive:
        follow = config.joint_drive
        return CornerDrive(config.corner, follow.role, follow.joint, follow.timeout,
                           follow.cutoff_frequency, follow.max_rate, start_ns=start_ns)

    def _solve_tick(self, now_ns: int, motion: tuple[float, float, float]) -> CornerSample:
        config = self._config
        drive = config.drive
        phase, phase_rate, _ = motion
        travel, travel_velocity, _ = sine_motion_at_phase(drive.offset, drive.amplitude,
                                                          phase_rate, phase)
        sample = None
        try:
            state = config.corner.state_at_wheel_travel(travel)
            sample = corner_sample(config.corner, self._design_camber, state, travel_velocity)
        except (ArithmeticError, SuspensionError):  # what is_publishable would refuse, raised
            pass
        if sample is None or not is_publishable(sample, travel):
            raise Unpublishable(sample, f' at wheel_travel {travel!r} m')
        return sample

    def _step_tick(self, now_ns: int) -> Optional[tuple[int, RoadSample]]:
        # drive.mode road: step the plant to now, its state at its grid time.
        stamp_ns = self._road.advance(now_ns)
        if stamp_ns is None:
            return None
        sample = road_sample(self._config.corner, self._design_camber,
                             self._road.plant.output())
        if not all(math.isfinite(value) for value in sample):
            raise Unpublishable(sample)
        return stamp_ns, sample

    def _start_inputs(self) -> None:
        if self._road is not None:
            self._road.start_inputs()

    def _stop_inputs(self) -> None:
        if self._road is not None:
            self._road.destroy()

    def _runtime_refusal(self, values: dict[str, Any]) -> Optional[str]:
        return None if self._config.road is None else road_runtime_refusal(values)

    def _add_status(self, status: Any, now_ns: int) -> None:
        if self._road is not None:
            road_status(status, self._road, now_ns)

    def _solve_input(self, result: CornerDriveResult) -> tuple[int, CornerSample, int]:
        accepted = result.corner
        corner, state = self._config.corner, accepted.state
        velocity = accepted.lower_arm_velocity
        travel_velocity = 0.0 if velocity is None else velocity * corner.wheel_travel_rate(
            state.lower_arm_angle)
        sample = corner_sample(corner, self._design_camber, state, travel_velocity)
        if not is_publishable(sample, state.wheel_travel):
            raise Unpublishable(sample)
        # The positions only, until the rate is known.
        return accepted.stamp_ns, sample, 0 if velocity is None else 2

    def _reconfigure(self, old: MacPhersonConfig, changed: set[str]) -> None:
        config = self._config
        corner = config.corner
        if (corner.hardpoints, corner.travel) != (old.corner.hardpoints, old.corner.travel):
            self._markers = self._create_markers(config)
            self._design_camber = corner.state(0.0).camber_angle  # not road: read-only there
            self._ticks_to_markers = 1
            if self._drive_input is not None:
                self._drive_input.drive.set_corner(corner)
        if self._timeline is not None and config.drive.frequency != old.drive.frequency:
            self._reanchor(velocity=TWO_PI * config.drive.frequency)
        if self._road is not None:
            self._road.reconfigure(config, changed)

    def _describe(self) -> str:
        config = self._config
        corner, drive, follow = config.corner, config.drive, config.joint_drive
        if config.road is not None:
            road = config.road
            motion = (f'drive road: quarter car on road.profile '
                      f"{'topic' if road.topic_road else road.ride.road.profile}, ride.step "
                      f'{road.step} s, strut_force_command held {road.command_timeout} s, '
                      f'clamped to +-{road.max_force} N, semi_active {road.semi_active}; '
                      f'publish_rate={config.publish_rate} Hz')
        elif follow.mode == FOLLOW_MODE:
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


def main(args: Optional[list[str]] = None) -> int:
    """Entry point of ``ros2 run iscm_ros macpherson_node``: 0 on clean exit, 1 on bad input."""
    return run(MacPhersonNode, SPECS, MACPHERSON_NODE_NAME, args)


if __name__ == '__main__':
    sys.exit(main())
