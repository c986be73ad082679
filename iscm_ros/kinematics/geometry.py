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
Geometry of the inverted slider-crank mechanism and its validation.

Conventions (Silva et al., DINAME 2013, Fig. 4): the crank pivot O is at the
origin, the slider pivot C at (L1, 0); angles are measured from +x,
counter-clockwise.  The crank O->A has length L2 and angle theta2, the slider
arm C->B has length L4 and angle theta4, and the coupler B->A is
perpendicular to the slider arm, with length L3.

ROS-free: nothing here imports rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

#: Assembly branches.  ``positive`` is the paper's root (theta4 = 84.88 deg at
#: theta2 = 45 deg for its geometry): the coupler points from B to A at
#: theta3 = theta4 + 90 deg.  ``negative`` is the mirrored assembly (paper's
#: theta4 = -119.17 deg root): theta3 = theta4 - 90 deg.
ASSEMBLY_BRANCHES = ('positive', 'negative')
#: Link lengths outside [MIN_LENGTH, MAX_LENGTH] m are refused: beyond them the
#: squared lengths of the closed form underflow to 0 or overflow to inf.
MIN_LENGTH = 1.0e-9
MAX_LENGTH = 1.0e6
#: slider_offset (L4) may be 0: the coupler line then passes through C (a MacPherson
#: strut whose ball joint lies on the strut axis).  L4 is never a divisor, so no
#: floor above 0 is needed; it stays <= MAX_LENGTH.
MIN_SLIDER_OFFSET = 0.0
#: The shortest coupler must be at least this fraction of L1 + L2: closer to the
#: assembly limit, R^2 - L4^2 is lost to rounding and the rates blow up as 1 / L3.
MIN_COUPLER_FRACTION = 1.0e-6


class GeometryError(ValueError):
    """A geometry that cannot describe a fully rotating ISCM."""


@dataclass(frozen=True)
class Geometry:
    """
    Link lengths (metres) and assembly branch of an ISCM.

    Attributes
    ----------
    ground_length:
        L1, distance O->C between crank pivot and slider pivot [m].
    crank_length:
        L2, crank O->A [m].
    slider_offset:
        L4, slider arm C->B, the perpendicular offset of the coupler line
        from C [m]; 0 allowed (then B = C).
    assembly_branch:
        ``'positive'`` (the paper's) or ``'negative'``; see
        :data:`ASSEMBLY_BRANCHES`.

    """

    ground_length: float = 0.030
    crank_length: float = 0.010
    slider_offset: float = 0.005
    assembly_branch: str = 'positive'

    def __post_init__(self) -> None:
        validate_geometry(self.ground_length, self.crank_length,
                          self.slider_offset, self.assembly_branch)

    @property
    def branch_sign(self) -> float:
        """+1.0 for the ``positive`` branch, -1.0 for ``negative``."""
        return 1.0 if self.assembly_branch == 'positive' else -1.0

    @property
    def min_coupler_length(self) -> float:
        """Return the true minimum of L3 over a revolution, at theta2 = 0 [m]."""
        return math.sqrt((self.ground_length - self.crank_length) ** 2
                         - self.slider_offset ** 2)

    @property
    def max_coupler_length(self) -> float:
        """Return the true maximum of L3 over a revolution, at theta2 = pi [m]."""
        return math.sqrt((self.ground_length + self.crank_length) ** 2
                         - self.slider_offset ** 2)


def check_length(name: str, value: float) -> None:
    """Raise :class:`GeometryError` unless ``value`` is a usable link length [m]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GeometryError(f'{name} = {value!r}: must be a number of metres')
    if not math.isfinite(value) or value <= 0.0:
        raise GeometryError(f'{name} = {value!r} m: must be finite and > 0')
    if not MIN_LENGTH <= value <= MAX_LENGTH:
        raise GeometryError(
            f'{name} = {value!r} m: must be within [{MIN_LENGTH!r}, {MAX_LENGTH!r}] m')


def check_slider_offset(value: float, name: str = 'slider_offset') -> None:
    """Raise :class:`GeometryError` unless ``value`` is a usable L4 [m], 0 included."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GeometryError(f'{name} = {value!r}: must be a number of metres')
    if not math.isfinite(value) or value < MIN_SLIDER_OFFSET:
        raise GeometryError(f'{name} = {value!r} m: must be finite and >= {MIN_SLIDER_OFFSET!r}')
    if value > MAX_LENGTH:
        raise GeometryError(f'{name} = {value!r} m: must be <= {MAX_LENGTH!r} m')


def validate_geometry(ground_length: float, crank_length: float,
                      slider_offset: float,
                      assembly_branch: str = 'positive') -> None:
    """
    Raise :class:`GeometryError` unless the ISCM turns a full revolution.

    The coupler line is a tangent from A to the circle of radius L4 about C,
    so it exists iff |AC| >= L4, and its length is
    L3 = sqrt(|AC|^2 - L4^2).  Over a revolution |AC| is smallest at
    theta2 = 0, where |AC| = |L1 - L2|.  The crank therefore turns fully with
    L3 > 0 everywhere iff ``slider_offset < |ground_length - crank_length|``;
    ``slider_offset = 0`` is allowed (see :func:`check_slider_offset`).
    That shortest coupler must also be at least :data:`MIN_COUPLER_FRACTION`
    of L1 + L2, so that it is not lost to rounding.
    """
    for name, value in (('ground_length', ground_length), ('crank_length', crank_length)):
        check_length(name, value)
    check_slider_offset(slider_offset)
    if assembly_branch not in ASSEMBLY_BRANCHES:
        raise GeometryError(
            f'assembly_branch = {assembly_branch!r}: must be one of '
            f'{", ".join(repr(b) for b in ASSEMBLY_BRANCHES)}')
    gap = abs(ground_length - crank_length)
    if not slider_offset < gap:
        raise GeometryError(
            f'slider_offset = {slider_offset!r} m, ground_length = '
            f'{ground_length!r} m, crank_length = {crank_length!r} m: need '
            f'slider_offset < |ground_length - crank_length| '
            f'({slider_offset!r} < {gap!r} fails), otherwise the mechanism '
            f'cannot assemble with coupler_length > 0 at every crank angle')
    shortest = math.sqrt((gap - slider_offset) * (gap + slider_offset))
    floor = MIN_COUPLER_FRACTION * (ground_length + crank_length)
    if not shortest >= floor:
        raise GeometryError(
            f'slider_offset = {slider_offset!r} m is too close to |ground_length - '
            f'crank_length| = {gap!r} m: the shortest coupler_length would be {shortest!r} m, '
            f'need >= {MIN_COUPLER_FRACTION!r} (ground_length + crank_length) = {floor!r} m')
