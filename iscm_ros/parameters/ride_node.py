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
macpherson_node's ``drive.mode: road`` parameters: the ride table as ParameterSpecs, ``ride.*``.

The quarter car's parameters (``quarter_car.*``, ``spring.*``, ``damper.*``, ``tyre.*``,
``road.*``) are the library's table :data:`iscm_ros.ride.RIDE_PARAMETERS`, declared with
the same defaults and units (their rules are checked once, by
:func:`iscm_ros.ride.build_ride_parameters`); two differ as ROS parameters must:
``spring.free_length`` 0.0 means omitted (the design is the static equilibrium), and
``road.profile`` takes ``topic`` too (the height from ``road_height_command``).  The node's
own ``ride.*``:

=========================  ======  =========  =================  =========
name                       type    default    range              read-only
=========================  ======  =========  =================  =========
``ride.step``              double  0.001 s    (0, 0.1], <= 1/publish_rate  yes
``ride.command_timeout``   double  0.1 s      (0, 3600]          no
``ride.max_force``         double  5000.0 N   (0, 1e6]           no
``ride.semi_active``       bool    false                         no
=========================  ======  =========  =================  =========

In road mode the masses, inertias, gravity (``quarter_car.*``), hardpoints, travel and
``ride.step`` are read-only at runtime (:data:`ROAD_READ_ONLY`, :func:`road_runtime_refusal`).
ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Optional

from iscm_ros.parameters.spec import ConfigError, ParameterSpec, refusal
from iscm_ros.ride import (build_ride_parameters, build_road, QuarterCar, RIDE_PARAMETERS,
                           RideError, RideParameters, Road, static_equilibrium)
from iscm_ros.ride.params import ROAD_TYPES

#: road.profile in road mode: the library's profiles and the topic.
ROAD_PROFILES = ROAD_TYPES + ('topic',)
MAX_STEP = 0.1
MAX_COMMAND_TIMEOUT = 3600.0
MAX_FORCE = 1.0e6
#: Runtime changes refused in road mode (prefixes and names).
ROAD_READ_ONLY = ('quarter_car.', 'hardpoints.', 'travel.', 'ride.step', 'road.profile',
                  'road.file')


def _ride_spec(name: str, default: Any, unit: str, rule: str, summary: str) -> ParameterSpec:
    if name == 'spring.free_length':
        return ParameterSpec(name, 0.0, summary + ' (0.0: omitted)', unit=unit,
                             rule=rule + ', or 0.0')
    if name == 'road.profile':
        return ParameterSpec(name, default, summary + '; topic: road_height_command',
                             choices=ROAD_PROFILES)
    return ParameterSpec(name, default, summary, unit=unit, rule=rule)


#: The ride table as macpherson_node parameters, then ride.*.
RIDE_NODE_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    _ride_spec(*rule[:3], rule.rule, rule.summary) for rule in RIDE_PARAMETERS) + (
    ParameterSpec('ride.step', 0.001, 'road mode: fixed integration step', unit='s',
                  minimum=0.0, maximum=MAX_STEP, exclusive_minimum=True, read_only=True,
                  rule='<= 1 / publish_rate'),
    ParameterSpec('ride.command_timeout', 0.1,
                  'road mode: strut_force_command is held this long, then dropped to 0',
                  unit='s', minimum=0.0, maximum=MAX_COMMAND_TIMEOUT, exclusive_minimum=True),
    ParameterSpec('ride.max_force', 5000.0, 'road mode: strut_force_command clamp',
                  unit='N', minimum=0.0, maximum=MAX_FORCE, exclusive_minimum=True),
    ParameterSpec('ride.semi_active', False,
                  'road mode: apply only forces a damper could give (opposite to the strut '
                  'velocity), else 0'),
)
RIDE_NODE_NAMES = tuple(spec.name for spec in RIDE_NODE_PARAMETERS)


@dataclass(frozen=True)
class RoadMode:
    """The validated road-mode parameters: the library's ride set and ``ride.*``."""

    ride: RideParameters
    road: Optional[Road]
    """The road of ``road.*`` (None with ``road.profile: topic``)."""
    topic_road: bool
    """road.profile topic: the height comes from road_height_command."""
    step: float
    command_timeout: float
    max_force: float
    semi_active: bool


def build_road_mode(values: Mapping[str, Any], publish_rate: float, corner: Any) -> RoadMode:
    """
    Validate the road-mode parameters of a checked set; one-line ConfigError if refused.

    Builds the road (a CSV road's file is read) and checks that the car has a static
    equilibrium inside the travel range of ``corner`` on it at t = 0.
    """
    ride_values = {name: values[name] for name in RIDE_NODE_NAMES
                   if not name.startswith('ride.')}
    if ride_values['spring.free_length'] == 0.0:
        del ride_values['spring.free_length']
    topic_road = ride_values['road.profile'] == 'topic'
    if topic_road:
        ride_values['road.profile'] = 'flat'
    try:
        ride = build_ride_parameters(ride_values)
        road = None if topic_road else build_road(ride.road)
        static_equilibrium(QuarterCar(corner, ride.quarter_car),
                           0.0 if road is None else road.height(0.0))
    except RideError as error:
        raise ConfigError(str(error)) from None
    step = values['ride.step']
    if step > 1.0 / publish_rate * (1.0 + 1e-12):
        raise refusal('ride.step', step, f'must be <= 1 / publish_rate = '
                      f'{1.0 / publish_rate!r} s (one step at least per published sample)',
                      's')
    return RoadMode(ride, road, topic_road, step, values['ride.command_timeout'],
                    values['ride.max_force'], values['ride.semi_active'])


def road_runtime_refusal(names: Mapping[str, Any]) -> Optional[str]:
    """Return why a runtime change of ``names`` is refused in road mode; None if allowed."""
    for name, value in names.items():
        if name.startswith(ROAD_READ_ONLY):
            return str(refusal(name, value, 'read-only in drive.mode road (the plant is built '
                                            'at start-up); restart the node to change it'))
    return None


__all__ = ['build_road_mode', 'RIDE_NODE_PARAMETERS', 'RoadMode', 'road_runtime_refusal']
