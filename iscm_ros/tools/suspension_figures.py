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
Figures of a MacPherson corner: the front view with its constructions, the sweep sheet.

Used by ``iscm-suspension --plot`` and for docs/images/macpherson_*.png::

    python -m iscm_ros.tools.suspension_figures config/macpherson.yaml docs/images

Object-oriented Matplotlib with an Agg canvas (no global backend, no window);
drawings in millimetres, vehicle axes y (left) to the right of the page, as
seen from the front of the car.
"""

from __future__ import annotations

import math
import os
import sys
from typing import Mapping, Optional, Sequence

from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.suspension import MacPhersonCorner
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
import numpy as np
from numpy.typing import NDArray

MM = 1.0e3
TYRE_WIDTH = 0.195
Array = NDArray[np.float64]


def _mm(point: Sequence[float]) -> Array:
    return MM * np.asarray(point, dtype=float)


def draw_corner(axes: Axes, corner: MacPhersonCorner, lower_arm_angle: float = 0.0,
                constructions: bool = True, alpha: float = 1.0, labels: bool = True) -> None:
    """Draw the corner at ``lower_arm_angle``: links, wheel, IC and RC construction lines."""
    points = corner.points(lower_arm_angle)
    o, a, c, s, w, p, ic, rc = (_mm(point) for point in points)
    axes.plot(*zip(o, a), color='tab:blue', lw=3, alpha=alpha, solid_capstyle='round')
    axis = (s - c) / np.linalg.norm(s - c)
    axes.plot(*zip(c, s), color='tab:green', lw=6, alpha=alpha, solid_capstyle='butt')
    axes.plot(*zip(c - 40 * axis, s), color='tab:green', lw=2, alpha=alpha)
    axes.add_patch(Polygon([a, s, w], closed=True, color='tab:orange', alpha=0.35 * alpha))
    axes.plot(*zip(a, s, w, a), color='tab:orange', lw=1.5, alpha=alpha)
    up = (w - p) / np.linalg.norm(w - p)
    across = np.array([up[1], -up[0]]) * MM * TYRE_WIDTH / 2
    radius = np.linalg.norm(w - p)
    tyre = [p + across, p - across, p - across + 2 * radius * up, p + across + 2 * radius * up]
    axes.add_patch(Polygon(tyre, closed=True, fill=False, ec='0.2', lw=1.5, alpha=alpha))
    axes.plot(*zip(p, p + 2 * radius * up), color='0.2', lw=0.8, ls='-.', alpha=alpha)
    for point in (o, c):
        axes.plot(*point, marker='s', ms=8, color='0.3', alpha=alpha)
    for point in (a, s, w, p):
        axes.plot(*point, marker='o', ms=5, color='k', alpha=alpha)
    if constructions:
        _constructions(axes, corner, lower_arm_angle, o, a, c, axis, p, ic, rc)
    if labels:
        for text, point, offset in (('O', o, (-14, 8)), ('A', a, (6, -14)), ('C', c, (6, 6)),
                                    ('S', s, (8, 0)), ('W', w, (8, 4)), ('P', p, (6, -14))):
            axes.annotate(text, point, xytext=offset, textcoords='offset points',
                          fontsize=11, fontweight='bold')


def _constructions(axes: Axes, corner: MacPhersonCorner, angle: float, o: Array, a: Array,
                   c: Array, axis: Array, p: Array, ic: Array, rc: Array) -> None:
    state = corner.state(angle)
    axes.plot(*zip(o, ic), color='tab:blue', lw=0.9, ls='--')
    axes.plot(*zip(c, ic), color='tab:green', lw=0.9, ls='--')
    axes.plot(*zip(p, ic), color='tab:red', lw=0.9, ls=':')
    axes.plot(*ic, marker='x', ms=10, mew=2, color='tab:purple')
    axes.annotate(f'IC ({ic[0]:.0f}, {ic[1]:.0f}) mm', ic, xytext=(6, 8),
                  textcoords='offset points', color='tab:purple')
    axes.plot(*rc, marker='D', ms=7, color='tab:red')
    axes.annotate(f'RC {MM * state.roll_center_height:.0f} mm', rc, xytext=(6, 8),
                  textcoords='offset points', color='tab:red')
    kingpin = (c - a) / np.linalg.norm(c - a)
    ground = a + kingpin * (p[1] - a[1]) / kingpin[1]
    axes.plot(*zip(c, ground), color='0.5', lw=0.9, ls='--')
    axes.annotate(f'KPI {math.degrees(state.kingpin_inclination):.1f}°, scrub '
                  f'{MM * state.scrub_radius:.0f} mm', ground, xytext=(-150, -22),
                  textcoords='offset points', color='0.35', fontsize=9)
    axes.annotate(f'camber {math.degrees(state.camber_angle):.2f}°', p + (0, 620),
                  xytext=(10, 0), textcoords='offset points', color='0.2', fontsize=9)
    normal = np.array([axis[1], -axis[0]])
    axes.plot(*zip(c - 40 * normal, c + 40 * normal), color='tab:green', lw=0.9)
    axes.axvline(0.0, color='0.4', lw=0.8, ls='-.')
    axes.annotate('centreline y = 0', (0.0, rc[1]), xytext=(4, 30), textcoords='offset points',
                  fontsize=8, color='0.4', rotation=90)


def save_corner_figure(path: str, corner: MacPhersonCorner) -> None:
    """Write the front view of the corner at design with its IC and RC constructions."""
    figure = Figure(figsize=(13, 5.2), dpi=110)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for angle in corner.lower_arm_angle_range:
        draw_corner(axes, corner, angle, constructions=False, alpha=0.25, labels=False)
    draw_corner(axes, corner, 0.0)
    ground = MM * corner.hardpoints.contact_patch[1]
    axes.axhline(ground, color='0.6', lw=1)
    axes.set_aspect('equal')
    axes.set_xlabel('y [mm] (ISO 8855, left)')
    axes.set_ylabel('z [mm]')
    axes.set_title(f'MacPherson corner ({corner.hardpoints.side}) as an ISCM: crank O-A, '
                   f'ground O-C, knuckle = coupler, L4 = {MM * corner.slider_offset:.1f} mm; '
                   'faint: full rebound and bump')
    axes.grid(True, lw=0.3)
    figure.tight_layout()
    figure.savefig(path)


SHEET = (('camber_angle', 'camber [deg]', math.degrees(1.0)),
         ('track_change', 'track change (half track) [mm]', MM),
         ('roll_center_height', 'roll-centre height [mm]', MM),
         ('motion_ratio', 'motion ratio [-]', 1.0),
         ('strut_length', 'strut length [mm]', MM))


def plot_sweep_sheet(path: str, corner: MacPhersonCorner, states: Mapping[str, Array],
                     title: Optional[str] = None) -> None:
    """Write the sweep sheet: five curves against wheel travel and the corner's front view."""
    figure = Figure(figsize=(13, 7.5), dpi=100)
    FigureCanvasAgg(figure)
    grid = figure.subplots(2, 3)
    travel = MM * states['wheel_travel']
    for axes, (name, label, factor) in zip(grid.flat, SHEET):
        axes.plot(factor * states[name], travel, color='tab:blue')
        axes.axhline(0.0, color='0.6', lw=0.8)
        axes.set_xlabel(label)
        axes.set_ylabel('wheel travel [mm] (bump +)')
        axes.grid(True, lw=0.3)
    drawing = grid.flat[5]
    draw_corner(drawing, corner, 0.0, constructions=False)
    for angle in corner.lower_arm_angle_range:
        draw_corner(drawing, corner, angle, constructions=False, alpha=0.25, labels=False)
    drawing.set_aspect('equal')
    drawing.set_title('front view: design, rebound, bump', fontsize=10)
    drawing.grid(True, lw=0.3)
    design = corner.state(0.0)
    figure.suptitle(title or (
        f'MacPherson corner ({corner.hardpoints.side}): camber '
        f'{math.degrees(design.camber_angle):.2f}°, KPI '
        f'{math.degrees(design.kingpin_inclination):.1f}°, scrub '
        f'{MM * design.scrub_radius:.0f} mm, roll centre {MM * design.roll_center_height:.0f} '
        'mm at design'))
    figure.tight_layout()
    figure.savefig(path)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write macpherson_corner.png and macpherson_sweep.png of a parameter file into DIR."""
    params_file, folder = argv if argv is not None else sys.argv[1:]
    config, _ = load_corner_file(params_file)
    corner = config.corner
    save_corner_figure(os.path.join(folder, 'macpherson_corner.png'), corner)
    travel = np.linspace(-corner.travel.rebound, corner.travel.bump, 161)
    plot_sweep_sheet(os.path.join(folder, 'macpherson_sweep.png'), corner,
                     corner.states_at_wheel_travel(travel))
    return 0


if __name__ == '__main__':
    sys.exit(main())
