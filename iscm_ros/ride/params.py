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
The ride parameters of a quarter car: their table, rules and validated dataclasses.

Read from the same ROS parameter file as ``macpherson_node`` (dotted names, as ROS
names nested YAML): ``quarter_car.*`` (masses, inertias, gravity), ``spring.*``,
``damper.*``, ``tyre.*`` and ``road.*``.  :data:`RIDE_PARAMETERS` is the one table of
names, defaults, units and rules; :func:`build_ride_parameters` checks a flat mapping
against it (doubles must be doubles, as ROS types them: ``400.0``, not ``400``;
``road.seed`` is an integer, ``road.profile``/``road.iso_class``/``road.file`` strings) and
raises :class:`RideError` with one line naming the parameter, its value and the rule.
ROS-free; imports only :mod:`iscm_ros.suspension`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Mapping, NamedTuple, Optional

from iscm_ros.suspension.hardpoints import SuspensionError

#: Standard gravity [m/s^2] (ISO 80000-3), the default of quarter_car.gravity.
STANDARD_GRAVITY = 9.80665
#: Road profiles of road.profile.
ROAD_TYPES = ('flat', 'step', 'bump', 'sine', 'iso8608', 'csv')
#: ISO 8608 road classes, k = 0 (A) ... 7 (H).
ISO_CLASSES = 'ABCDEFGH'
#: Bounds that no car exceeds (a value beyond is a typo, refused).
MAX_MASS = 1.0e5
MAX_INERTIA = 1.0e4
MAX_RATE = 1.0e9
MAX_DAMPING = 1.0e7
MAX_GRAVITY = 100.0
MAX_LENGTH = 1.0e3
MAX_ROAD_HEIGHT = 1.0
MAX_SPEED = 100.0
MAX_FREQUENCY = 1.0e3
MAX_TIME = 1.0e6


class RideError(SuspensionError):
    """A ride parameter, road or state the quarter car refuses, with the reason (one line)."""


class Rule(NamedTuple):
    """One ride parameter: name, default (None = optional/no default), unit, rule text."""

    name: str
    default: Any
    unit: str
    rule: str
    summary: str


def _between(low: float, high: float, low_open: bool = False) -> str:
    return f"{'>' if low_open else '>='} {low!r} and <= {high!r}"


#: Every ride parameter: the one table (docs/ride.md lists it; the tool and node read it).
RIDE_PARAMETERS: tuple[Rule, ...] = (
    Rule('quarter_car.sprung_mass', 400.0, 'kg', _between(0.0, MAX_MASS, True),
         'body mass of the corner (heave only)'),
    Rule('quarter_car.lower_arm_mass', 4.0, 'kg', _between(0.0, MAX_MASS),
         'lower arm mass, at the midpoint lower_arm_inboard - lower_ball_joint'),
    Rule('quarter_car.lower_arm_inertia', 0.07, 'kg m^2', _between(0.0, MAX_INERTIA),
         'lower arm inertia about its centre (front-view axis x)'),
    Rule('quarter_car.unsprung_mass', 40.0, 'kg', _between(0.0, MAX_MASS, True),
         'knuckle, hub, wheel, tyre, strut tube, at wheel_center'),
    Rule('quarter_car.unsprung_inertia', 1.0, 'kg m^2', _between(0.0, MAX_INERTIA),
         'knuckle inertia about wheel_center (front-view axis x)'),
    Rule('quarter_car.gravity', STANDARD_GRAVITY, 'm/s^2', _between(0.0, MAX_GRAVITY),
         'gravity, -z, on the three masses'),
    Rule('spring.rate', 30000.0, 'N/m', _between(0.0, MAX_RATE, True),
         'coil spring rate along the strut'),
    Rule('spring.free_length', None, 'm', _between(0.0, MAX_LENGTH, True),
         'strut length at zero spring force; omitted: the design is the static equilibrium'),
    Rule('damper.bump', 1500.0, 'N s/m', _between(0.0, MAX_DAMPING),
         'damping along the strut while it shortens (dL/dt < 0)'),
    Rule('damper.rebound', 3000.0, 'N s/m', _between(0.0, MAX_DAMPING),
         'damping along the strut while it extends (dL/dt >= 0)'),
    Rule('tyre.rate', 250000.0, 'N/m', _between(0.0, MAX_RATE, True),
         'vertical tyre stiffness at contact_patch'),
    Rule('tyre.damping', 0.0, 'N s/m', _between(0.0, MAX_DAMPING),
         'vertical tyre damping at contact_patch'),
    Rule('road.profile', 'flat', '', 'one of ' + ', '.join(ROAD_TYPES), 'road profile'),
    Rule('road.height', 0.05, 'm', _between(-MAX_ROAD_HEIGHT, MAX_ROAD_HEIGHT),
         'step: rise at road.start; bump: peak height'),
    Rule('road.start', 0.5, 's', _between(0.0, MAX_TIME),
         'step and bump: when the wheel reaches it'),
    Rule('road.length', 0.5, 'm', _between(0.0, MAX_LENGTH, True),
         'bump: length along the road (one cosine period)'),
    Rule('road.speed', 20.0, 'm/s', _between(0.0, MAX_SPEED, True),
         'bump, iso8608, csv by distance: vehicle speed'),
    Rule('road.amplitude', 0.01, 'm', _between(0.0, MAX_ROAD_HEIGHT),
         'sine: road height amplitude'),
    Rule('road.frequency', 1.0, 'Hz', _between(0.0, MAX_FREQUENCY),
         'sine: road height frequency'),
    Rule('road.iso_class', 'C', '', 'one letter of ' + ISO_CLASSES, 'iso8608: road class'),
    Rule('road.seed', 1, '', 'an integer >= 0 and < 2^63', 'iso8608: random phases (PCG64)'),
    Rule('road.file', '', '', 'a CSV file with header time,height or distance,height',
         'csv: the road profile (relative paths from the working directory)'),
)
RULES = {rule.name: rule for rule in RIDE_PARAMETERS}
#: Section prefixes of the ride parameters (other names under them are unknown).
RIDE_SECTIONS = ('quarter_car', 'spring', 'damper', 'tyre', 'road')
MAX_SEED = 2 ** 63


def _refuse(name: str, value: Any, reason: str) -> RideError:
    unit = RULES[name].unit if name in RULES else ''
    return RideError(f"{name} = {value!r}{' ' + unit if unit else ''}: {reason}")


def _double(name: str, value: Any) -> float:
    """Return ``value`` if it is a finite double within the rule of ``name``."""
    if type(value) is int:
        raise _refuse(name, value, f'must be a double, write {value}.0')
    if type(value) is not float or not math.isfinite(value):
        raise _refuse(name, value, 'must be a finite double')
    return value


def _checked(name: str, value: float, low: float, high: float, low_open: bool = False) -> float:
    inside = (value > low if low_open else value >= low) and value <= high
    if not inside:
        raise _refuse(name, value, 'must be ' + RULES[name].rule)
    return value


@dataclass(frozen=True)
class QuarterCarParameters:
    """
    Validated ride parameters (SI).  Attribute ``x_y`` is the ROS parameter ``x.y``.

    ``spring_free_length`` None: the value that makes the design the static equilibrium.
    """

    sprung_mass: float = RULES['quarter_car.sprung_mass'].default
    lower_arm_mass: float = RULES['quarter_car.lower_arm_mass'].default
    lower_arm_inertia: float = RULES['quarter_car.lower_arm_inertia'].default
    unsprung_mass: float = RULES['quarter_car.unsprung_mass'].default
    unsprung_inertia: float = RULES['quarter_car.unsprung_inertia'].default
    gravity: float = STANDARD_GRAVITY
    spring_rate: float = RULES['spring.rate'].default
    spring_free_length: Optional[float] = None
    damper_bump: float = RULES['damper.bump'].default
    damper_rebound: float = RULES['damper.rebound'].default
    tyre_rate: float = RULES['tyre.rate'].default
    tyre_damping: float = RULES['tyre.damping'].default

    def __post_init__(self) -> None:
        for field, name in PARAMETER_FIELDS.items():
            value = getattr(self, field)
            if value is None and RULES[name].default is None:
                continue
            low, high = _BOUNDS[name]
            _checked(name, _double(name, value), low, high,
                     low_open=RULES[name].rule.startswith('> '))

    @property
    def total_mass(self) -> float:
        """Sprung + lower arm + unsprung mass [kg]."""
        return self.sprung_mass + self.lower_arm_mass + self.unsprung_mass

    @property
    def total_weight(self) -> float:
        """Weight of the three masses [N]: F_t0, the design tyre load."""
        return self.total_mass * self.gravity

    def damping_at(self, strut_velocity: float) -> float:
        """Return the damper coefficient [N s/m]: bump if the strut shortens, else rebound."""
        return self.damper_bump if strut_velocity < 0.0 else self.damper_rebound


#: Dataclass field -> ROS parameter name.
PARAMETER_FIELDS = {
    'sprung_mass': 'quarter_car.sprung_mass', 'lower_arm_mass': 'quarter_car.lower_arm_mass',
    'lower_arm_inertia': 'quarter_car.lower_arm_inertia',
    'unsprung_mass': 'quarter_car.unsprung_mass',
    'unsprung_inertia': 'quarter_car.unsprung_inertia', 'gravity': 'quarter_car.gravity',
    'spring_rate': 'spring.rate', 'spring_free_length': 'spring.free_length',
    'damper_bump': 'damper.bump', 'damper_rebound': 'damper.rebound',
    'tyre_rate': 'tyre.rate', 'tyre_damping': 'tyre.damping',
}
_BOUNDS = {
    'quarter_car.sprung_mass': (0.0, MAX_MASS), 'quarter_car.lower_arm_mass': (0.0, MAX_MASS),
    'quarter_car.lower_arm_inertia': (0.0, MAX_INERTIA),
    'quarter_car.unsprung_mass': (0.0, MAX_MASS),
    'quarter_car.unsprung_inertia': (0.0, MAX_INERTIA),
    'quarter_car.gravity': (0.0, MAX_GRAVITY), 'spring.rate': (0.0, MAX_RATE),
    'spring.free_length': (0.0, MAX_LENGTH), 'damper.bump': (0.0, MAX_DAMPING),
    'damper.rebound': (0.0, MAX_DAMPING), 'tyre.rate': (0.0, MAX_RATE),
    'tyre.damping': (0.0, MAX_DAMPING), 'road.height': (-MAX_ROAD_HEIGHT, MAX_ROAD_HEIGHT),
    'road.start': (0.0, MAX_TIME), 'road.length': (0.0, MAX_LENGTH),
    'road.speed': (0.0, MAX_SPEED), 'road.amplitude': (0.0, MAX_ROAD_HEIGHT),
    'road.frequency': (0.0, MAX_FREQUENCY),
}


@dataclass(frozen=True)
class RoadSpec:
    """A validated ``road.*`` section: the type and the values it uses (SI)."""

    profile: str = 'flat'
    height: float = RULES['road.height'].default
    start: float = RULES['road.start'].default
    length: float = RULES['road.length'].default
    speed: float = RULES['road.speed'].default
    amplitude: float = RULES['road.amplitude'].default
    frequency: float = RULES['road.frequency'].default
    iso_class: str = 'C'
    seed: int = 1
    file: str = ''

    def __post_init__(self) -> None:
        if self.profile not in ROAD_TYPES:
            raise _refuse('road.profile', self.profile, 'must be ' + RULES['road.profile'].rule)
        for field in ('height', 'start', 'length', 'speed', 'amplitude', 'frequency'):
            name = f'road.{field}'
            low, high = _BOUNDS[name]
            _checked(name, _double(name, getattr(self, field)), low, high,
                     low_open=RULES[name].rule.startswith('> '))
        if not (isinstance(self.iso_class, str) and len(self.iso_class) == 1
                and self.iso_class in ISO_CLASSES):
            raise _refuse('road.iso_class', self.iso_class,
                          'must be ' + RULES['road.iso_class'].rule)
        if type(self.seed) is not int or not 0 <= self.seed < MAX_SEED:
            raise _refuse('road.seed', self.seed, 'must be ' + RULES['road.seed'].rule)
        if not isinstance(self.file, str):
            raise _refuse('road.file', self.file, 'must be a string (a path)')
        if self.profile == 'csv' and not self.file.strip():
            raise _refuse('road.file', self.file, 'road.profile csv needs ' +
                          RULES['road.file'].rule)


@dataclass(frozen=True)
class RideParameters:
    """The whole ride section of a parameter file: the quarter car and its road."""

    quarter_car: QuarterCarParameters
    road: RoadSpec


def build_ride_parameters(values: Mapping[str, Any]) -> RideParameters:
    """
    Validate the ride parameters of a flat (dotted) mapping; absent ones take defaults.

    Names of :data:`RIDE_PARAMETERS` only are read; other names are ignored here
    (:func:`unknown_ride_parameters` lists the misspelt ones).  Raises :class:`RideError`.
    """
    car = {field: values[name] for field, name in PARAMETER_FIELDS.items() if name in values}
    road = {name.split('.', 1)[1]: values[name] for name in RULES
            if name.startswith('road.') and name in values}
    return RideParameters(QuarterCarParameters(**car), RoadSpec(**road))


def unknown_ride_parameters(values: Mapping[str, Any]) -> list[str]:
    """Warnings for names under the ride sections that are not ride parameters."""
    return [f'{name}: unknown ride parameter (ignored)' for name in values
            if name.split('.')[0] in RIDE_SECTIONS and name not in RULES]
