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
macpherson_node's ``drive.mode: road``: the ride plant's wiring (clock, inputs, sample, status).

The stepping is :class:`~iscm_ros.ride.plant.RidePlant`'s and the inputs' rules are
:mod:`iscm_ros.drives.strut_force`'s; this module only connects them to the node:

* the plant's time is the node clock since the first tick (sim time included; a clock
  that jumps back, or a pause of a managed node, re-anchors it so the plant goes on from
  its state); each tick steps it to the last grid time at or before now and publishes
  that state stamped with its grid time.  On a wall clock the grid lies half a step
  before the ticks (:data:`WALL_CLOCK_LEAD`): a tick woken a little earlier or later
  than the first one still finds exactly one step due, where a grid through the first
  tick would leave it none now and then (a sample lost, two steps at the next); under
  sim time the ticks are the /clock's, on the grid from the first;
* ``strut_force_command`` and (``road.profile: topic``) ``road_height_command``:
  Float64, KEEP_LAST depth 1, best effort (the flood bounds of ``drive_joint_states``,
  overridable by ``qos_overrides.*``), refusals logged once a second at most;
* :class:`RoadSample`: everything the corner publishes plus
  :data:`~iscm_ros.interface.MACPHERSON_RIDE_TOPICS`;
* :func:`road_status`: the ride's part of the diagnostics.
"""

from __future__ import annotations

from copy import copy
import math
import time
from typing import Any, NamedTuple, Optional

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from iscm_ros.drives.sample_gate import WarningThrottle
from iscm_ros.drives.strut_force import HeldRoadHeight, StrutForceCommand
from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_RIDE_TOPICS,
                                ROAD_HEIGHT_COMMAND_TOPIC, STRUT_FORCE_COMMAND_TOPIC)
from iscm_ros.node.corner_sample import corner_sample, CornerSample, FLOAT_TOPIC_ORDERS
from iscm_ros.node.drive_input import DRIVE_QOS, QOS_OVERRIDES, qos_overrides_checked
from iscm_ros.ride import QuarterCar
from iscm_ros.ride.plant import PlantOutput, RidePlant
from rclpy.node import Node
from std_msgs.msg import Float64

WARNING_PERIOD_NS = 1_000_000_000
#: How far [s] one tick may catch up; further behind, the plant skips the rest (WARN), by
#: whole steps (the stamps stay on the grid).
MAX_CATCH_UP_S = 5.0
#: On a wall clock, how far [steps] the plant's grid times lie before the ticks.
WALL_CLOCK_LEAD = 0.5
RoadSample = NamedTuple('RoadSample', [(field, float) for field in
                                       CornerSample._fields + MACPHERSON_RIDE_TOPICS])
ROAD_FLOAT_TOPICS = MACPHERSON_FLOAT_TOPICS + MACPHERSON_RIDE_TOPICS
#: Derivative order of each Float64 topic (publish_known; the road always knows all).
ROAD_TOPIC_ORDERS = dict(FLOAT_TOPIC_ORDERS, **{topic: 0 for topic in MACPHERSON_RIDE_TOPICS})
ROAD_TOPIC_ORDERS.update(body_velocity=1, body_acceleration=2)


def road_sample(corner: Any, design_camber: float, out: PlantOutput) -> RoadSample:
    """Return what one tick publishes for the plant output ``out``."""
    state = corner.state(out.arm_angle)
    travel_velocity = out.arm_rate * corner.wheel_travel_rate(out.arm_angle)
    return RoadSample(*corner_sample(corner, design_camber, state, travel_velocity),
                      out.body_heave, out.body_velocity, out.body_acceleration, out.tyre_force,
                      out.strut_force, out.road_height)


class RoadDrive:
    """The plant of a road-mode node, its inputs and its time anchor."""

    def __init__(self, node: Node, config: Any) -> None:
        self._node = node
        self._logger = node.get_logger()
        road = config.road
        self.topic_road = road.topic_road
        self.road_input = HeldRoadHeight() if road.topic_road else None
        self.command = StrutForceCommand(road.command_timeout, road.max_force,
                                         road.semi_active)
        model = QuarterCar(config.corner, road.ride.quarter_car)
        self.plant = RidePlant(model, self.road_input or road.road, road.step)
        self.config = config
        self.start_ns: Optional[int] = None
        self.last_now_ns: Optional[int] = None
        self.skipped = 0.0
        self._timed_out = False
        self._subscriptions: list[Any] = []
        self._throttle = WarningThrottle(WARNING_PERIOD_NS)
        self._clock = node.get_clock().handle
        #: How long [ns] before a tick the grid time it publishes lies, at the anchor.
        self.lead_ns = 0 if node.get_parameter('use_sim_time').value else round(
            WALL_CLOCK_LEAD * road.step * 1e9)

    # --- inputs ---------------------------------------------------------------------------
    def start_inputs(self) -> None:
        """Create the input subscriptions (start, activate)."""
        topics = [(STRUT_FORCE_COMMAND_TOPIC, self._receive_command)]
        if self.road_input is not None:
            topics.append((ROAD_HEIGHT_COMMAND_TOPIC, self._receive_road))
        for topic, callback in topics:
            with qos_overrides_checked(f'the {topic} subscription'):
                self._subscriptions.append(self._node.create_subscription(
                    Float64, topic, callback, copy(DRIVE_QOS),
                    qos_overriding_options=QOS_OVERRIDES))

    def destroy(self) -> None:
        """Destroy the input subscriptions (deactivate, cleanup); the plant is kept, frozen."""
        for subscription in self._subscriptions:
            self._node.destroy_subscription(subscription)
        self._subscriptions = []
        self.last_now_ns = None

    def _receive_command(self, message: Float64) -> None:
        if not self.command.offer(message.data, self._clock.get_now().nanoseconds,
                                  time.monotonic_ns()):
            self._warn(f'{STRUT_FORCE_COMMAND_TOPIC}: refused {message.data!r} N (must be '
                       f'finite); {self.command.refused} refused so far, nothing applied')

    def _receive_road(self, message: Float64) -> None:
        if not self.road_input.offer(message.data):
            self._warn(f'{ROAD_HEIGHT_COMMAND_TOPIC}: refused {message.data!r} m (must be '
                       f'finite, within +-1.0 m); {self.road_input.refused} refused so far')

    def _warn(self, what: str) -> None:
        held_back = self._throttle.due(time.monotonic_ns())
        if held_back is not None:
            self._logger.warning(what + (f' ({held_back} warnings held back)' if held_back
                                         else ''))

    # --- parameters -----------------------------------------------------------------------
    def reconfigure(self, config: Any, changed: set[str]) -> None:
        """Apply runtime changes (spring, damper, tyre, road, ride.*) from the next step."""
        road, old = config.road, self.config.road
        if road.ride.quarter_car != old.ride.quarter_car:
            self.plant.set_model(QuarterCar(config.corner, road.ride.quarter_car))
        if road.ride.road != old.ride.road and self.road_input is None:
            self.plant.set_road(road.road)
        self.command.set_limits(road.command_timeout, road.max_force, road.semi_active)
        if config.publish_rate != self.config.publish_rate:
            self.last_now_ns = None  # the ticks are retimed: re-anchor on the next one
        self.config = config

    # --- the tick -------------------------------------------------------------------------
    def resume(self) -> None:
        """After a pause: the next tick re-anchors the plant's time to go on from its state."""
        self.last_now_ns = None

    def advance(self, now_ns: int) -> Optional[int]:
        """
        Step the plant to ``now_ns`` (node clock); return the stamp [ns] to publish, or None.

        None: nothing new (no step due, a clock not started yet, or the plant stopped).
        """
        plant = self.plant
        if now_ns <= 0:
            return None  # sim time before the first /clock
        first = self.start_ns is None
        if first or self.last_now_ns is None or now_ns < self.last_now_ns:
            if not first and self.last_now_ns is not None:
                self._logger.warning(
                    f'clock jumped back {(self.last_now_ns - now_ns) * 1e-9:.6g} s: '
                    'the plant goes on from its state at the new time')
            self.start_ns = now_ns - round(plant.state.time * 1e9) - self.lead_ns
        self.last_now_ns = now_ns
        elapsed = (now_ns - self.start_ns) * 1e-9
        behind = elapsed - plant.state.time
        if behind > MAX_CATCH_UP_S:
            step_ns = round(plant.step * 1e9)
            shift = (now_ns - self.start_ns - round(plant.state.time * 1e9)) // step_ns * step_ns
            self.start_ns += shift
            self.skipped += shift * 1e-9
            self._logger.warning(f'the plant fell {behind:.6g} s behind the clock: skipping '
                                 f'{shift * 1e-9:.6g} s (the state goes on from where it was)')
            return None
        if first:
            return self.start_ns
        command, start_ns = self.command, self.start_ns
        steady_ns = time.monotonic_ns()

        def force(state: Any) -> float:
            return command.force(start_ns + round(state.time * 1e9),
                                 plant.strut_velocity(state), steady_ns)

        if plant.advance_to(elapsed, force) == 0:
            return None
        timed_out = command.timed_out(now_ns)
        if timed_out and not self._timed_out:
            self._logger.warning(
                f'{STRUT_FORCE_COMMAND_TOPIC}: no command for {command.age(now_ns):.3f} s > '
                f'ride.command_timeout = {command.timeout!r} s: applying 0 N until the next')
        self._timed_out = timed_out
        return start_ns + round(plant.state.time * 1e9)


def road_status(status: DiagnosticStatus, drive: RoadDrive, now_ns: int) -> DiagnosticStatus:
    """Add the ride's judgement and values to the corner ``status`` (in place; returned)."""
    plant, command = drive.plant, drive.command
    errors, warnings = [], []
    if plant.failure is not None:
        errors.append(f'ride plant stopped: {plant.failure}; holding the last valid state '
                      f'(t = {plant.state.time:.6f} s), restart the node (or cleanup and '
                      'configure a managed one) to go on')
    if command.timed_out(now_ns):
        warnings.append(f'{STRUT_FORCE_COMMAND_TOPIC} timed out: last command '
                        f'{command.age(now_ns):.3f} s ago > ride.command_timeout = '
                        f'{command.timeout!r} s; applying 0 N')
    level = _level(status.level)
    extra = '; '.join(errors + warnings)
    if extra:
        status.message = extra if level == 0 else f'{extra}; {status.message}'
    level = max(level, 2 if errors else 1 if warnings else 0)
    status.level = bytes([level]) if isinstance(status.level, bytes) else level
    out = plant.output()
    age = command.age(now_ns)
    values = [
        ('ride.step [s]', repr(plant.step)),
        ('ride time [s]', f'{plant.state.time:.9g}'),
        ('tyre contact', str(out.contact).lower()),
        ('exact steps (events, breakpoints)', str(plant.exact_steps)),
        ('skipped time [s]', f'{drive.skipped:.6g}'),
        ('applied strut force [N]', f'{plant.applied_force:.9g}'),
        ('strut_force_command [N]', f'{command.command:.9g}'),
        ('strut_force_command age [s]', 'n/a' if age is None else f'{age:.6g}'),
        ('strut_force_command accepted', str(command.accepted)),
        ('strut_force_command refused', str(command.refused)),
        ('strut_force_command clamped', str(command.clamped)),
        ('command latency p99 [ms]', _ms(command.latency_p99())),
        ('ride.semi_active', str(command.semi_active).lower()),
    ]
    if drive.road_input is not None:
        values += [('road_height_command [m]', f'{drive.road_input.value:.9g}'),
                   ('road_height_command accepted', str(drive.road_input.accepted)),
                   ('road_height_command refused', str(drive.road_input.refused))]
    status.values = list(status.values) + [KeyValue(key=k, value=v) for k, v in values]
    return status


def _level(level: Any) -> int:
    return level[0] if isinstance(level, bytes) else int(level)


def _ms(seconds: float) -> str:
    return 'n/a' if math.isnan(seconds) else f'{seconds * 1e3:.4g}'
