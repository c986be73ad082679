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
Shared pieces of the suspension tests: the shipped corner and an independent pose solver.

:class:`PoseSolver` does not use the ISCM: it places the knuckle as a rigid
body (translation of A, rotation psi) by solving its constraints with
scipy.optimize.root -- the ball joint on the lower arm (driven by the arm
angle or by the wheel travel) and strut_top on the knuckle's strut line --
and measures every output on the solved pose with its own formula.
"""

import math
from pathlib import Path

from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.suspension import Hardpoints
import numpy as np
from scipy.optimize import root

REPO = Path(__file__).resolve().parents[2]
CONFIG = str(REPO / 'config' / 'macpherson.yaml')


def shipped_corner():
    """Return the corner of config/macpherson.yaml."""
    return load_corner_file(CONFIG)[0].corner


def rotation(angle):
    return np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])


class PoseSolver:
    """Rigid knuckle pose from the constraints, in vehicle axes, no ISCM."""

    def __init__(self, hardpoints: Hardpoints):
        self.points = {name: np.array(getattr(hardpoints, name), dtype=float) for name in (
            'lower_arm_inboard', 'lower_ball_joint', 'strut_top', 'strut_bottom',
            'wheel_center', 'contact_patch')}
        self.o = self.points['lower_arm_inboard']
        self.a0 = self.points['lower_ball_joint']
        self.c = self.points['strut_top']
        self.side = 1.0 if hardpoints.contact_patch[0] > 0 else -1.0

    def place(self, pose, name):
        """Knuckle point ``name`` at pose (A_y, A_z, psi)."""
        return pose[:2] + rotation(pose[2]) @ (self.points[name] - self.a0)

    def _strut_residual(self, pose):
        s = self.place(pose, 'strut_bottom')
        axis = rotation(pose[2]) @ (self.points['strut_bottom'] - self.c)
        return axis[0] * (self.c[1] - s[1]) - axis[1] * (self.c[0] - s[0])

    def _solve(self, residual, guess):
        solution = root(residual, guess, method='hybr', tol=1e-14)
        # 'hybr' may stop short of its tol at round-off; the residual is what counts.
        assert np.max(np.abs(residual(solution.x))) < 1e-13, solution.message
        return solution.x

    def at_arm_angle(self, angle, guess=None):
        """Pose with the lower arm turned by ``angle`` (positive raises its outer end)."""
        target = self.o + rotation(self.side * angle) @ (self.a0 - self.o)

        def residual(pose):
            return [pose[0] - target[0], pose[1] - target[1], self._strut_residual(pose)]

        return self._solve(residual, np.r_[self.a0, 0.0] if guess is None else guess)

    def at_wheel_travel(self, travel, guess=None):
        """Pose with wheel_center raised by ``travel``."""
        arm = np.linalg.norm(self.a0 - self.o)
        height = self.points['wheel_center'][1] + travel

        def residual(pose):
            return [np.linalg.norm(pose[:2] - self.o) - arm,
                    self.place(pose, 'wheel_center')[1] - height, self._strut_residual(pose)]

        return self._solve(residual, np.r_[self.a0, 0.0] if guess is None else guess)

    def measure(self, pose):
        """Measure the outputs on a pose, each with its own formula, in vehicle axes."""
        a = pose[:2]
        w = self.place(pose, 'wheel_center')
        p = self.place(pose, 'contact_patch')
        s = self.place(pose, 'strut_bottom')
        kingpin = self.c - a
        ground_y = a[0] + kingpin[0] * (p[1] - a[1]) / kingpin[1]
        return {
            'wheel_travel': w[1] - self.points['wheel_center'][1],
            'strut_length': float(np.linalg.norm(s - self.c)),
            'camber_angle': math.atan2(self.side * (w[0] - p[0]), w[1] - p[1]),
            'half_track': abs(p[0]),
            'track_change': abs(p[0]) - abs(self.points['contact_patch'][0]),
            'kingpin_inclination': math.atan2(-self.side * kingpin[0], kingpin[1]),
            'scrub_radius': self.side * (p[0] - ground_y),
        }
