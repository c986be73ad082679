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
Front-view hardpoints of one MacPherson corner and their validation.

ISO 8855 vehicle axes in the y-z plane: y to the left, z up, origin on the
ground under the vehicle centreline; every point is ``(y, z)`` in metres at
design.  A corner whose hardpoints lie at y > 0 is a left corner, at y < 0 a
right corner.  Each check raises :class:`SuspensionError` with one line that
names the hardpoint (as its ROS parameter ``hardpoints.<name>``), its value
and the rule it breaks.  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

#: Names of the hardpoints, as in the ROS parameters ``hardpoints.<name>``.
HARDPOINT_NAMES = ('lower_arm_inboard', 'lower_ball_joint', 'strut_top', 'strut_bottom',
                   'wheel_center', 'contact_patch')
#: Hardpoint coordinates beyond this [m] are refused (no vehicle is larger).
MAX_COORDINATE = 1.0e3
#: Two hardpoints closer than this [m] are coincident.
MIN_SEPARATION = 1.0e-6
#: Pairs that must not coincide: each one is a link or a line of the model.
DISTINCT_PAIRS = (
    ('lower_ball_joint', 'lower_arm_inboard', 'the lower arm has zero length'),
    ('strut_top', 'lower_arm_inboard', 'the ground link O-C has zero length'),
    ('strut_bottom', 'strut_top', 'the strut axis has zero length'),
    ('lower_ball_joint', 'strut_top', 'the ball joint sits in the top mount'),
    ('contact_patch', 'wheel_center', 'the wheel plane is undefined'),
)

Point = tuple[float, float]


class SuspensionError(ValueError):
    """Hardpoints, travel or an input state that the corner refuses, with the reason."""


def _label(name: str) -> str:
    return f'hardpoints.{name}'


def _check_point(name: str, point: Point) -> None:
    if len(point) != 2 or not all(math.isfinite(value) for value in point):
        raise SuspensionError(f'{_label(name)} = {list(point)!r}: must be [y, z], two finite '
                              'numbers of metres')
    if max(abs(value) for value in point) > MAX_COORDINATE:
        raise SuspensionError(f'{_label(name)} = {list(point)!r}: coordinates must be within '
                              f'+-{MAX_COORDINATE!r} m')


@dataclass(frozen=True)
class Hardpoints:
    """
    Design hardpoints of one corner, ``(y, z)`` [m] each (ISO 8855 front view).

    Attributes
    ----------
    lower_arm_inboard:
        O, the lower arm's body pivot.
    lower_ball_joint:
        A, the lower ball joint (a knuckle point); O-A is the ISCM crank.
    strut_top:
        C, the top-mount pivot (body); O-C is the ISCM ground link.
    strut_bottom:
        A knuckle point on the strut axis; the axis is the line
        strut_top-strut_bottom.
    wheel_center, contact_patch:
        Knuckle points; the line between them is the wheel plane.

    """

    lower_arm_inboard: Point
    lower_ball_joint: Point
    strut_top: Point
    strut_bottom: Point
    wheel_center: Point
    contact_patch: Point

    def __post_init__(self) -> None:
        for name in HARDPOINT_NAMES:
            _check_point(name, getattr(self, name))
        side = self.side_sign
        for name in HARDPOINT_NAMES:
            y = getattr(self, name)[0]
            if not y * side > 0.0:
                raise SuspensionError(
                    f'{_label(name)} = {list(getattr(self, name))!r}: y must be '
                    f"{'> 0' if side > 0 else '< 0'} like contact_patch's "
                    f'(a {self.side} corner lies on one side of the centreline y = 0)')
        for first, second, reason in DISTINCT_PAIRS:
            gap = math.dist(getattr(self, first), getattr(self, second))
            if gap < MIN_SEPARATION:
                raise SuspensionError(
                    f'{_label(first)} = {list(getattr(self, first))!r} coincides with '
                    f'{_label(second)} ({gap!r} m apart, need >= {MIN_SEPARATION!r} m): '
                    f'{reason}')
        self._check_layout()

    def _check_layout(self) -> None:
        """Refuse layouts the sign conventions of the outputs cannot describe."""
        o, a, c = (self.outboard(name) for name in ('lower_arm_inboard', 'lower_ball_joint',
                                                    'strut_top'))
        if not a[0] > o[0]:
            raise SuspensionError(f'{_label("lower_ball_joint")} = '
                                  f'{list(self.lower_ball_joint)!r}: must lie outboard of '
                                  f'lower_arm_inboard {list(self.lower_arm_inboard)!r}')
        if not c[1] > a[1]:
            raise SuspensionError(f'{_label("strut_top")} = {list(self.strut_top)!r}: must '
                                  'lie above lower_ball_joint '
                                  f'{list(self.lower_ball_joint)!r} (the kingpin line)')
        if not self.wheel_center[1] > self.contact_patch[1]:
            raise SuspensionError(f'{_label("wheel_center")} = {list(self.wheel_center)!r}: '
                                  f'must lie above contact_patch {list(self.contact_patch)!r}')
        s = self.outboard('strut_bottom')
        axis = (s[0] - c[0], s[1] - c[1])
        if not (a[0] - c[0]) * axis[0] + (a[1] - c[1]) * axis[1] > 0.0:
            raise SuspensionError(f'{_label("strut_bottom")} = {list(self.strut_bottom)!r}: '
                                  'the strut axis strut_top -> strut_bottom must point '
                                  'towards lower_ball_joint (the strut runs down to the '
                                  'knuckle)')

    @property
    def side_sign(self) -> float:
        """+1.0 for a left corner (y > 0), -1.0 for a right corner (y < 0)."""
        return 1.0 if self.contact_patch[0] > 0.0 else -1.0

    @property
    def side(self) -> str:
        """``'left'`` or ``'right'``."""
        return 'left' if self.side_sign > 0.0 else 'right'

    def outboard(self, name: str) -> Point:
        """Hardpoint ``name`` in the corner frame: (outboard distance, z) [m]."""
        y, z = getattr(self, name)
        return (self.side_sign * y, z)

    def mirrored(self) -> Hardpoints:
        """Return the same corner on the other side of the vehicle (y -> -y)."""
        return Hardpoints(*((-getattr(self, name)[0], getattr(self, name)[1])
                            for name in HARDPOINT_NAMES))


@dataclass(frozen=True)
class Travel:
    """Positive wheel-travel limits from design [m]: ``bump`` up, ``rebound`` down."""

    bump: float
    rebound: float

    def __post_init__(self) -> None:
        for name in ('bump', 'rebound'):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value <= MAX_COORDINATE):
                raise SuspensionError(f'travel.{name} = {value!r} m: must be finite, > 0 and '
                                      f'<= {MAX_COORDINATE!r}')
