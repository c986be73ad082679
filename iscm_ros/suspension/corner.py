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
Kinematics of a MacPherson corner through the ISCM closed form.

The mapping (derivation in docs/suspension.md; Silva et al. 2013, Fig. 3):
ground link O-C = lower_arm_inboard -> strut_top (L1), crank O-A = the lower
arm (L2), coupler = the knuckle, whose line through A parallel to the strut
axis slides through the block B, so the slider arm C-B is the perpendicular
from C to that line and L4 = slider_offset = the distance of the ball joint
from the strut axis (0 allowed).  The ISCM frame has O at its origin and C at
(L1, 0); a rigid transform (rotation by phi = angle of O->C, translation by
O) carries it onto the *corner frame* (outboard distance, z), and a mirror
y -> side * y onto the vehicle frame, so a right corner is solved as the
mirror image of a left one and every output means the same on both sides.

The closed form of :mod:`iscm_ros.kinematics.closed_form` -- the coupler
length L3 = sqrt(R^2 - L4^2), the coupler direction e3 = s n = (L3 d + s L4
J d) / R^2 with d = A - C (paper Eq. 8, 12) and, per unit crank rate, omega4
(Eq. 16) and dL3/dtheta2 (Eq. 15) -- is built from dot products and the +90
degree rotation J, so it is covariant under that rigid transform: it is
evaluated on d in the corner frame directly, for theta2 = theta2_0 +
lower_arm_angle (tests compare with solve_state in the ISCM frame).  The
knuckle is rigid: its points are fixed in the frame (A; e3, J e3), and e3,
the coupler direction B -> A, is the strut axis direction.

All outputs are finite by construction: an instant centre farther than
:data:`FAR_DISTANCE` from the contact patch (parallel lines included) is
reported at that distance on the line from the contact patch towards it, and
|roll_center_height| is capped at the same distance.  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

from iscm_ros.kinematics.geometry import MIN_COUPLER_FRACTION
from iscm_ros.suspension.hardpoints import Hardpoints, SuspensionError, Travel
import numpy as np
from numpy.typing import ArrayLike, NDArray

#: An instant centre or roll centre farther than this from the contact patch [m] is
#: reported at this distance (a swing arm of 1 km is parallel lines in practice).
FAR_DISTANCE = 1.0e3
FAR_SQUARED = FAR_DISTANCE * FAR_DISTANCE
#: Output names, in the order of CSV columns and of :class:`CornerState`.
STATE_FIELDS = ('wheel_travel', 'lower_arm_angle', 'strut_length', 'motion_ratio',
                'camber_angle', 'camber_gain', 'half_track', 'track_change',
                'instant_center_y', 'instant_center_z', 'roll_center_height',
                'kingpin_inclination', 'scrub_radius')
#: Grid over which the travel range is searched (per side of design).
RANGE_GRID = 4096
#: Newton on wheel travel stops after a step below NEWTON_TOLERANCE [rad]: the error
#: left is about step^2 |f''/2f'|, below 1e-16 rad; it starts from a degree-
#: GUESS_DEGREE polynomial fit of lower_arm_angle(wheel_travel), so one or two steps do.
MAX_NEWTON_STEPS = 12
NEWTON_TOLERANCE = 1.0e-9
GUESS_DEGREE = 9
#: Samples per NumPy pass: the temporaries stay in cache (as in closed_form).
CHUNK_SAMPLES = 16384

Array = NDArray[np.float64]


class CornerState(NamedTuple):
    """Suspension kinematics of one corner at one position (SI, ISO 8855)."""

    wheel_travel: float
    """Vertical displacement of wheel_center from design, bump positive [m]."""
    lower_arm_angle: float
    """Rotation of the lower arm from design, positive when its outer end rises [rad]."""
    strut_length: float
    """Distance strut_top -> strut_bottom [m] (shortens in bump)."""
    motion_ratio: float
    """-d strut_length / d wheel_travel [-]."""
    camber_angle: float
    """Wheel plane from vertical, positive when the top leans outboard [rad]."""
    camber_gain: float
    """d camber_angle / d wheel_travel [rad/m]."""
    half_track: float
    """Lateral distance centreline -> contact_patch [m]."""
    track_change: float
    """half_track - its design value [m]."""
    instant_center_y: float
    """Front-view instant centre of the knuckle, y (vehicle axes) [m]."""
    instant_center_z: float
    """Front-view instant centre of the knuckle, z [m]."""
    roll_center_height: float
    """Height of the roll centre above the contact patch [m]."""
    kingpin_inclination: float
    """Line lower_ball_joint -> strut_top from vertical, positive top inboard [rad]."""
    scrub_radius: float
    """Ground offset of the kingpin line from the contact patch, positive inboard [m]."""


class CornerPoints(NamedTuple):
    """Positions (y, z) [m] in vehicle axes at one position of the corner."""

    lower_arm_inboard: tuple[float, float]
    lower_ball_joint: tuple[float, float]
    strut_top: tuple[float, float]
    strut_bottom: tuple[float, float]
    wheel_center: tuple[float, float]
    contact_patch: tuple[float, float]
    instant_center: tuple[float, float]
    roll_center: tuple[float, float]


def _cross(a: tuple[float, float], b: tuple[float, float]) -> float:
    return a[0] * b[1] - a[1] * b[0]


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _within(name: str, values: ArrayLike, bounds: tuple[float, float], unit: str) -> Array:
    """Return ``values`` as a float64 array; :class:`SuspensionError` if any is outside."""
    array = np.asarray(values, dtype=np.float64)
    low, high = bounds
    if array.size and not (array.min() >= low and array.max() <= high):
        raise SuspensionError(f'{name}: values outside the travel range '
                              f'[{low!r}, {high!r}] {unit}')
    return array


class MacPhersonCorner:
    """
    One MacPherson corner, validated over its travel range.

    Forward from ``lower_arm_angle``, inverse from ``wheel_travel`` (Newton on
    the analytic derivative) and from ``strut_length`` (closed form
    |AC|^2 = L3^2 + L4^2); each with a scalar :mod:`math` path and a NumPy
    path.  Inputs outside the travel range are refused.  ``bump_label`` and
    ``rebound_label`` name the limits in errors (default ``travel.bump = ... m``).

    Attributes
    ----------
    ground_length, crank_length, slider_offset, assembly_branch:
        The ISCM of the corner: L1 = |OC|, L2 = |OA|, L4 = distance of A
        from the strut axis, and the branch of the paper's Eq. 12 it sits on.
    design_crank_angle:
        theta2 at design [rad], in (-pi, 0): the angle from O->C to O->A.
    arm_direction:
        Angle of O->A at design (lower_arm_angle 0), atan2(z, y) in the corner frame [rad].
    wheel_local, patch_local:
        wheel_center and contact_patch in the knuckle frame at lower_ball_joint A:
        (along the strut axis C->S, along its normal +90 deg) [m].
    strut_extra:
        strut_length - L3 (the part of the strut beyond the coupler), a constant [m].
    lower_arm_angle_range, strut_length_range, wheel_travel_range:
        (low, high) over the travel range [rad], [m], [m].

    """

    def __init__(self, hardpoints: Hardpoints, travel: Travel,
                 bump_label: Optional[str] = None, rebound_label: Optional[str] = None) -> None:
        self.hardpoints = hardpoints
        self.travel = travel
        self.side = hardpoints.side_sign
        o, a, c, s, w, p = (hardpoints.outboard(name) for name in (
            'lower_arm_inboard', 'lower_ball_joint', 'strut_top', 'strut_bottom',
            'wheel_center', 'contact_patch'))
        oc = (c[0] - o[0], c[1] - o[1])
        oa = (a[0] - o[0], a[1] - o[1])
        self.ground_length = math.hypot(*oc)
        self.crank_length = math.hypot(*oa)
        strut = math.dist(s, c)
        axis = ((s[0] - c[0]) / strut, (s[1] - c[1]) / strut)
        ca = (a[0] - c[0], a[1] - c[1])
        # A - C = L3 e3 + h J e3 (e3 = axis, J = +90 deg); the ISCM's loop reads
        # A - C = L3 e3 - s L4 J e3, so L4 = |h| and the branch sign s = -sign(h).
        signed_offset = _cross(axis, ca)
        self.slider_offset = abs(signed_offset)
        self.branch_sign = -1.0 if signed_offset > 0.0 else 1.0
        self.assembly_branch = 'positive' if self.branch_sign > 0.0 else 'negative'
        coupler = ca[0] * axis[0] + ca[1] * axis[1]
        normal = (-axis[1], axis[0])

        def local(point: tuple[float, float]) -> tuple[float, float]:
            rel = (point[0] - a[0], point[1] - a[1])
            return (rel[0] * axis[0] + rel[1] * axis[1], rel[0] * normal[0] + rel[1] * normal[1])

        self.arm_direction = math.atan2(oa[1], oa[0])
        self.design_crank_angle = _wrap(self.arm_direction - math.atan2(oc[1], oc[0]))
        self.wheel_local, self.patch_local = local(w), local(p)
        self.strut_extra = strut - coupler
        self._k = (o[0], o[1], c[0], c[1], self.crank_length, self.slider_offset ** 2,
                   self.branch_sign * self.slider_offset, *self.wheel_local,
                   *self.patch_local, self.strut_extra, w[1], p[0], self.side,
                   self.arm_direction)
        self._floor = MIN_COUPLER_FRACTION * (self.ground_length + self.crank_length)
        self._check_design()
        self.lower_arm_angle_range = (
            self._range_end(-1.0, travel.rebound,
                            rebound_label or f'travel.rebound = {travel.rebound!r} m'),
            self._range_end(1.0, travel.bump, bump_label or f'travel.bump = {travel.bump!r} m'))
        rebound_end, bump_end = (self._state(angle) for angle in self.lower_arm_angle_range)
        self.strut_length_range = (bump_end.strut_length, rebound_end.strut_length)
        # The ends meet the limits to the last bit; what the forward path gives there is in.
        self.wheel_travel_range = (min(-travel.rebound, rebound_end.wheel_travel),
                                   max(travel.bump, bump_end.wheel_travel))
        self._fit_travel_guess()

    # -- scalar path --------------------------------------------------------------
    def state(self, lower_arm_angle: float) -> CornerState:
        """
        Solve the corner at ``lower_arm_angle`` [rad] (forward, closed form).

        Raises :class:`SuspensionError` outside :attr:`lower_arm_angle_range`.
        """
        low, high = self.lower_arm_angle_range
        if not low <= lower_arm_angle <= high:
            raise SuspensionError(f'lower_arm_angle = {lower_arm_angle!r} rad: outside the '
                                  f'travel range [{low!r}, {high!r}] rad')
        return self._state(lower_arm_angle)

    def _state(self, lower_arm_angle: float) -> CornerState:
        (o_y, o_z, c_y, c_z, crank, offset_squared, signed_offset, w1, w2, p1, p2,
         strut_extra, wheel_z0, half_track0, side, arm_angle) = self._k
        arm = arm_angle + lower_arm_angle
        rel_y, rel_z = crank * math.cos(arm), crank * math.sin(arm)  # A - O
        a_y, a_z = o_y + rel_y, o_z + rel_z
        d_y, d_z = a_y - c_y, a_z - c_z  # d = A - C
        r_squared = d_y * d_y + d_z * d_z
        coupler = math.sqrt(r_squared - offset_squared)  # L3 = sqrt(R^2 - L4^2)
        e_y = (coupler * d_y - signed_offset * d_z) / r_squared  # e3 = (L3 d + s L4 J d) / R^2
        e_z = (coupler * d_z + signed_offset * d_y) / r_squared
        weight = rel_y * e_y + rel_z * e_z  # (A - O).e3 = s L2 sin(theta2 - theta4)
        omega = weight / coupler  # omega4 per unit lower-arm rate (Eq. 16)
        coupler_rate = rel_y * e_z - rel_z * e_y - signed_offset * omega  # dL3 (Eq. 15)
        w_y = a_y + w1 * e_y - w2 * e_z
        w_z = a_z + w1 * e_z + w2 * e_y
        p_y = a_y + p1 * e_y - p2 * e_z
        p_z = a_z + p1 * e_z + p2 * e_y
        rise = rel_y + omega * (w_y - a_y)  # d wheel_travel / d lower_arm_angle
        # Instant centre: line O-A meets the perpendicular to the strut at C:
        # O + (A - O) k / weight, k = (C - O).e3, kept homogeneous (weight may be 0).
        along = (c_y - o_y) * e_y + (c_z - o_z) * e_z
        ray_y = (o_y - p_y) * weight + rel_y * along  # (IC - P) * weight
        ray_z = (o_z - p_z) * weight + rel_z * along
        if ray_y * ray_y + ray_z * ray_z < FAR_SQUARED * weight * weight:
            ic_y, ic_z = p_y + ray_y / weight, p_z + ray_z / weight
        else:
            ic_y, ic_z = (float(v) for v in _far_point(p_y, p_z, ray_y, ray_z, weight))
        height = -p_y * ray_z
        if abs(height) <= FAR_DISTANCE * abs(ray_y):
            roll_center = height / ray_y if ray_y else 0.0
        else:
            roll_center = math.copysign(FAR_DISTANCE, height) * math.copysign(1.0, ray_y)
        k_y, k_z = c_y - a_y, c_z - a_z
        return CornerState(
            w_z - wheel_z0, lower_arm_angle, coupler + strut_extra, -coupler_rate / rise,
            math.atan2(w_y - p_y, w_z - p_z), -omega / rise,
            p_y, p_y - half_track0, side * ic_y, ic_z, roll_center,
            math.atan2(-k_y, k_z), p_y - a_y - k_y * (p_z - a_z) / k_z)

    def _wheel_height(self, lower_arm_angle: float) -> tuple[float, float]:
        """wheel_travel and d wheel_travel / d lower_arm_angle (for Newton)."""
        (o_y, o_z, c_y, c_z, crank, offset_squared, signed_offset, w1, w2, _, _,
         _, wheel_z0, _, _, arm_angle) = self._k
        arm = arm_angle + lower_arm_angle
        rel_y, rel_z = crank * math.cos(arm), crank * math.sin(arm)
        d_y, d_z = o_y + rel_y - c_y, o_z + rel_z - c_z
        r_squared = d_y * d_y + d_z * d_z
        coupler = math.sqrt(r_squared - offset_squared)
        e_y = (coupler * d_y - signed_offset * d_z) / r_squared
        e_z = (coupler * d_z + signed_offset * d_y) / r_squared
        omega = (rel_y * e_y + rel_z * e_z) / coupler
        return (o_z + rel_z + w1 * e_z + w2 * e_y - wheel_z0,
                rel_y + omega * (w1 * e_y - w2 * e_z))

    def wheel_travel_rate(self, lower_arm_angle: float) -> float:
        """Return d wheel_travel / d lower_arm_angle [m/rad] (> 0 over the travel range)."""
        return self._wheel_height(lower_arm_angle)[1]

    def state_at_wheel_travel(self, wheel_travel: float) -> CornerState:
        """Solve the corner at ``wheel_travel`` [m] (Newton on the closed form)."""
        low, high = self.wheel_travel_range
        if not low <= wheel_travel <= high:
            raise SuspensionError(f'wheel_travel = {wheel_travel!r} m: outside the travel '
                                  f'range [{low!r}, {high!r}] m')
        x = (wheel_travel - self._guess_mid) * self._guess_scale
        angle = 0.0
        for coefficient in self._guess_coefficients:
            angle = angle * x + coefficient
        low_angle, high_angle = self.lower_arm_angle_range
        for _ in range(MAX_NEWTON_STEPS):
            travel, rise = self._wheel_height(angle)
            step = (travel - wheel_travel) / rise
            angle = max(low_angle, min(high_angle, angle - step))
            if abs(step) <= NEWTON_TOLERANCE:
                break
        return self._state(angle)

    def state_at_strut_length(self, strut_length: float) -> CornerState:
        """
        Solve the corner at ``strut_length`` [m], closed form.

        L3 = strut_length - (design strut_length - design L3), then
        |AC|^2 = L3^2 + L4^2 = L1^2 + L2^2 - 2 L1 L2 cos(theta2) with theta2 < 0.
        """
        shortest, longest = self.strut_length_range
        if not shortest <= strut_length <= longest:
            raise SuspensionError(f'strut_length = {strut_length!r} m: outside the travel '
                                  f'range [{shortest!r}, {longest!r}] m')
        coupler = strut_length - self._k[11]
        ground, crank = self.ground_length, self.crank_length
        cosine = (ground * ground + crank * crank - coupler * coupler
                  - self._k[5]) / (2.0 * ground * crank)
        angle = -math.acos(max(-1.0, min(1.0, cosine))) - self.design_crank_angle
        low, high = self.lower_arm_angle_range
        return self._state(max(low, min(high, angle)))

    # -- NumPy paths ---------------------------------------------------------------
    def states(self, lower_arm_angle: ArrayLike) -> dict[str, Array]:
        """Vectorised :meth:`state`: a dict keyed by :data:`STATE_FIELDS`."""
        return self._states(_within('lower_arm_angle', lower_arm_angle,
                                    self.lower_arm_angle_range, 'rad'))

    def states_at_wheel_travel(self, wheel_travel: ArrayLike) -> dict[str, Array]:
        """Vectorised :meth:`state_at_wheel_travel`."""
        travel = _within('wheel_travel', wheel_travel, self.wheel_travel_range, 'm')
        angle = np.polynomial.polynomial.polyval(
            (travel - self._guess_mid) * self._guess_scale, self._guess_coefficients[::-1])
        for _ in range(MAX_NEWTON_STEPS):
            height, rise = self._wheel_heights(angle)
            step = (height - travel) / rise
            angle = np.clip(angle - step, *self.lower_arm_angle_range)
            if not np.any(np.abs(step) > NEWTON_TOLERANCE):
                break
        return self._states(angle)

    def states_at_strut_length(self, strut_length: ArrayLike) -> dict[str, Array]:
        """Vectorised :meth:`state_at_strut_length`."""
        strut = _within('strut_length', strut_length, self.strut_length_range, 'm')
        # theta2 from |AC|^2 = L3^2 + L4^2 = L1^2 + L2^2 - 2 L1 L2 cos(theta2), theta2 < 0.
        coupler = strut - self._k[11]
        ground, crank = self.ground_length, self.crank_length
        cosine = (ground * ground + crank * crank - coupler * coupler
                  - self._k[5]) / (2.0 * ground * crank)
        angle = -np.arccos(np.clip(cosine, -1.0, 1.0)) - self.design_crank_angle
        return self._states(np.clip(angle, *self.lower_arm_angle_range))

    def _knuckle(self, angle: Array) -> tuple[Array, ...]:
        """Evaluate the closed form on arrays: A - O, A, e3, L3, omega4 per unit arm rate."""
        (o_y, o_z, c_y, c_z, crank, offset_squared, signed_offset, *_,
         arm_angle) = self._k
        arm = arm_angle + angle
        rel_y = crank * np.cos(arm)
        rel_z = crank * np.sin(arm)
        a_y = o_y + rel_y
        a_z = o_z + rel_z
        d_y = a_y - c_y
        d_z = a_z - c_z
        r_squared = d_y * d_y + d_z * d_z
        coupler = np.sqrt(r_squared - offset_squared)
        e_y = (coupler * d_y - signed_offset * d_z) / r_squared
        e_z = (coupler * d_z + signed_offset * d_y) / r_squared
        omega = (rel_y * e_y + rel_z * e_z) / coupler
        return rel_y, rel_z, a_y, a_z, e_y, e_z, coupler, omega

    def _wheel_heights(self, angle: Array) -> tuple[Array, Array]:
        w1, w2, wheel_z0 = self._k[7], self._k[8], self._k[12]
        rel_y, _, _, a_z, e_y, e_z, _, omega = self._knuckle(angle)
        return (a_z + w1 * e_z + w2 * e_y - wheel_z0, rel_y + omega * (w1 * e_y - w2 * e_z))

    def _states(self, lower_arm_angle: Array) -> dict[str, Array]:
        shape = lower_arm_angle.shape
        angle = np.ravel(lower_arm_angle)
        out = np.empty((len(STATE_FIELDS), angle.size))
        for start in range(0, angle.size, CHUNK_SAMPLES):
            chunk = slice(start, start + CHUNK_SAMPLES)
            self._fill(angle[chunk], out[:, chunk])
        return {name: out[index].reshape(shape) for index, name in enumerate(STATE_FIELDS)}

    def _fill(self, angle: Array, out: Array) -> None:
        """Fill ``out`` (one row per STATE_FIELDS entry): the formulas of :meth:`_state`."""
        (o_y, o_z, c_y, c_z, _, _, signed_offset, w1, w2, p1, p2,
         strut_extra, wheel_z0, half_track0, side, _) = self._k
        rel_y, rel_z, a_y, a_z, e_y, e_z, coupler, omega = self._knuckle(angle)
        weight = omega * coupler
        w_y = a_y + w1 * e_y - w2 * e_z
        w_z = a_z + w1 * e_z + w2 * e_y
        p_y = a_y + p1 * e_y - p2 * e_z
        p_z = a_z + p1 * e_z + p2 * e_y
        rise = rel_y + omega * (w_y - a_y)
        along = (c_y - o_y) * e_y + (c_z - o_z) * e_z
        ray_y = (o_y - p_y) * weight + rel_y * along
        ray_z = (o_z - p_z) * weight + rel_z * along
        far = ~(ray_y * ray_y + ray_z * ray_z < FAR_SQUARED * weight * weight)
        with np.errstate(divide='ignore', invalid='ignore'):
            np.add(p_y, ray_y / weight, out=out[8])
            np.add(p_z, ray_z / weight, out=out[9])
            height = -p_y * ray_z
            np.divide(height, ray_y, out=out[10])
        if far.any():
            out[8][far], out[9][far] = _far_point(p_y[far], p_z[far], ray_y[far], ray_z[far],
                                                  weight[far])
        capped = ~(np.abs(height) <= FAR_DISTANCE * np.abs(ray_y))
        if capped.any():
            out[10][capped] = np.copysign(FAR_DISTANCE, height[capped]) * np.copysign(
                1.0, ray_y[capped])
        vertical = (ray_y == 0.0) & ~capped
        if vertical.any():
            out[10][vertical] = 0.0
        if side < 0.0:
            np.negative(out[8], out=out[8])
        k_y = c_y - a_y
        k_z = c_z - a_z
        out[0] = w_z - wheel_z0
        out[1] = angle
        out[2] = coupler + strut_extra
        out[3] = (signed_offset * omega - (rel_y * e_z - rel_z * e_y)) / rise
        out[4] = np.arctan2(w_y - p_y, w_z - p_z)
        out[5] = -omega / rise
        out[6] = p_y
        out[7] = p_y - half_track0
        out[11] = np.arctan2(-k_y, k_z)
        out[12] = p_y - a_y - k_y * (p_z - a_z) / k_z

    # -- positions for drawings and markers -----------------------------------------
    def points(self, lower_arm_angle: float) -> CornerPoints:
        """Positions of the hardpoints, instant and roll centre in vehicle axes [m]."""
        state = self.state(lower_arm_angle)
        (_, _, c_y, c_z, _, _, _, w1, w2, p1, p2, _, _, _, side, _) = self._k
        _, _, a_y, a_z, e_y, e_z, _, _ = (float(v) for v in self._knuckle(
            np.array(lower_arm_angle)))

        def knuckle(along: float, across: float) -> tuple[float, float]:
            return (side * (a_y + along * e_y - across * e_z), a_z + along * e_z + across * e_y)

        patch = knuckle(p1, p2)
        strut = state.strut_length
        return CornerPoints(
            self.hardpoints.lower_arm_inboard, (side * a_y, a_z), self.hardpoints.strut_top,
            (side * (c_y + strut * e_y), c_z + strut * e_z), knuckle(w1, w2), patch,
            (state.instant_center_y, state.instant_center_z),
            (0.0, patch[1] + state.roll_center_height))

    # -- validation over the travel range -------------------------------------------
    def _check_design(self) -> None:
        if not -math.pi < self.design_crank_angle < 0.0:
            raise SuspensionError(
                f'hardpoints.lower_ball_joint = {list(self.hardpoints.lower_ball_joint)!r}: '
                'the strut must shorten in bump, which needs the ball joint below the line '
                'lower_arm_inboard -> strut_top')
        if not self._wheel_height(0.0)[1] > 0.0:
            raise SuspensionError(
                f'hardpoints.wheel_center = {list(self.hardpoints.wheel_center)!r}: must rise '
                'when the outer end of the lower arm rises')

    def _failures(self, angle: Array) -> list[tuple[Array, str]]:
        """Each condition of the model that fails at ``angle``, with its reason."""
        theta2 = self.design_crank_angle + angle
        ground, crank = self.ground_length, self.crank_length
        r_squared = ground * ground + crank * crank - 2.0 * ground * crank * np.cos(theta2)
        assembled = r_squared - self.slider_offset ** 2 >= self._floor ** 2
        _, _, _, a_z, _, _, coupler, _ = self._knuckle(np.where(assembled, angle, 0.0))
        _, rise = self._wheel_heights(np.where(assembled, angle, 0.0))
        return [
            (~(np.sin(theta2) < 0.0), 'the lower arm lines up with strut_top and the strut '
                                      'stops changing length'),
            (~assembled, 'the ball joint comes within slider_offset of strut_top: the strut '
                         'cannot assemble'),
            (~(rise > 0.0), 'wheel_center stops moving up with the lower arm'),
            (~(self._k[3] - a_z > 0.0), 'the kingpin line lower_ball_joint -> strut_top turns '
                                        'horizontal'),
            (~(coupler + self._k[11] > 0.0), 'strut_bottom reaches strut_top'),
        ]

    def _range_end(self, direction: float, limit: float, label: str) -> float:
        """Lower-arm angle where wheel_travel = direction * limit, checking the way there."""
        # theta2 must stay within (-pi, 0) (checked), so half a turn bounds the search.
        angle = direction * math.pi * np.arange(1, RANGE_GRID + 1) / RANGE_GRID
        failures = self._failures(angle)
        bad = np.zeros(angle.shape, dtype=bool)
        for mask, _ in failures:
            bad |= mask
        stop = int(np.argmax(bad)) if bad.any() else angle.size
        reached = direction * self._wheel_heights(angle[:stop])[0]
        beyond = np.nonzero(reached >= limit)[0]
        if not beyond.size:
            best = float(reached.max()) if reached.size else 0.0
            reason = next(text for mask, text in failures if mask[stop])
            side = 'bump' if direction > 0.0 else 'rebound'
            raise SuspensionError(f'{label}: the corner reaches at most '
                                  f'{best:.6g} m of {side} before {reason}')
        index = int(beyond[0])
        low = 0.0 if index == 0 else float(angle[index - 1])
        high = float(angle[index])
        target = direction * limit
        while True:  # bisection to the last bit, so the range ends are exact
            middle = 0.5 * (low + high)
            if middle in (low, high):
                return high
            if (self._wheel_height(middle)[0] - target) * direction >= 0.0:
                high = middle
            else:
                low = middle

    def _fit_travel_guess(self) -> None:
        """Fit lower_arm_angle(wheel_travel): the start of the Newton iteration."""
        low, high = self.lower_arm_angle_range
        nodes = np.cos(np.pi * (np.arange(4 * GUESS_DEGREE) + 0.5) / (4 * GUESS_DEGREE))
        angle = 0.5 * (low + high) + 0.5 * (high - low) * nodes
        travel = self._wheel_heights(angle)[0]
        self._guess_mid = 0.5 * (self.travel.bump - self.travel.rebound)
        self._guess_scale = 2.0 / (self.travel.bump + self.travel.rebound)
        fit = np.polynomial.polynomial.polyfit((travel - self._guess_mid) * self._guess_scale,
                                               angle, GUESS_DEGREE)
        self._guess_coefficients = tuple(float(c) for c in fit[::-1])


def _far_point(p_y: Any, p_z: Any, ray_y: Any, ray_z: Any, weight: Any) -> tuple[Any, Any]:
    """
    Return the instant centre capped at :data:`FAR_DISTANCE` from the contact patch P.

    ``ray = (IC - P) * weight`` (homogeneous).  The point lies on the line
    from P towards the true IC; for parallel lines (weight = 0) on the inboard
    side; for coinciding lines (ray = 0, any point is an IC) at P.
    """
    inboard = np.where(ray_y > 0.0, -1.0, 1.0)
    toward = np.where(weight > 0.0, 1.0, np.where(weight < 0.0, -1.0, inboard))
    length = np.hypot(ray_y, ray_z)
    scale = np.divide(FAR_DISTANCE * toward, length, out=np.zeros(np.shape(length)),
                      where=length > 0.0)
    return p_y + scale * ray_y, p_z + scale * ray_z
