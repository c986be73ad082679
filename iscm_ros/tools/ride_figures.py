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
Figures of the quarter car: the model, a time history, the frequency response.

Used by ``iscm-ride --plot`` / ``--frequency-response`` and for docs/images/ride_*.png::

    python -m iscm_ros.tools.ride_figures config/quarter_car.yaml docs/images

Object-oriented Matplotlib on an Agg canvas (no global backend, no window).
"""

from __future__ import annotations

import math
import os
import sys
from typing import Optional, Sequence

from iscm_ros.ride import QuarterCar, RideHistory, static_equilibrium
from iscm_ros.ride.linear import frequency_response, linearise
from iscm_ros.tools.suspension_figures import draw_corner
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

MM = 1.0e3


def _save(figure: Figure, path: str) -> None:
    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=110)


def plot_history(path: str, history: RideHistory, model: QuarterCar) -> None:
    """Draw road and heave, wheel travel, strut forces and tyre force against time."""
    figure = Figure(figsize=(9.0, 8.0), layout='constrained')
    axes = figure.subplots(4, 1, sharex=True)
    t = history.time
    axes[0].plot(t, MM * history.road_height, label='road height', color='0.4')
    axes[0].plot(t, MM * history.body_heave, label='body heave')
    axes[0].set_ylabel('mm')
    axes[1].plot(t, MM * history.wheel_travel, color='tab:green', label='wheel travel')
    axes[1].set_ylabel('mm')
    for name, colour in (('strut_force', 'k'), ('spring_force', 'tab:blue'),
                         ('damper_force', 'tab:red')):
        axes[2].plot(t, getattr(history, name) / 1e3, color=colour,
                     label=name.replace('_', ' '))
    axes[2].set_ylabel('kN')
    axes[3].plot(t, history.tyre_force / 1e3, color='tab:purple', label='tyre force')
    axes[3].axhline(model.static_tyre_force / 1e3, color='0.6', ls=':', label='static')
    axes[3].set_ylabel('kN')
    axes[3].set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right', fontsize='small')
    figure.suptitle('MacPherson quarter car: time history')
    _save(figure, path)


def plot_frequency_response(path: str, model: QuarterCar) -> None:
    """Draw |h''/r''| and |dF_t| / (k_t |r|) from 0.1 to 50 Hz, with the modes marked."""
    linear = linearise(model)
    frequencies = np.geomspace(0.1, 50.0, 600)
    body, tyre = frequency_response(linear, frequencies)
    figure = Figure(figsize=(8.0, 6.0), layout='constrained')
    axes = figure.subplots(2, 1, sharex=True)
    axes[0].loglog(frequencies, body)
    axes[0].set_ylabel('body acc. / road acc. [-]')
    axes[1].loglog(frequencies, tyre, color='tab:purple')
    axes[1].set_ylabel('dyn. tyre load / (k_t road) [-]')
    axes[1].set_xlabel('frequency [Hz]')
    values = np.linalg.eigvals(linear.a)
    for frequency in sorted(abs(v) / (2.0 * math.pi) for v in values if v.imag > 0.0):
        for ax in axes:
            ax.axvline(frequency, color='0.6', ls=':')
    for ax in axes:
        ax.grid(True, which='both', alpha=0.3)
    figure.suptitle('Transmissibility of the road input (linearised, mean damper)')
    _save(figure, path)


def save_model_figure(path: str, model: QuarterCar) -> None:
    """Draw the corner at rest with the quarter car's masses, strut force and tyre."""
    rest = static_equilibrium(model)
    corner = model.corner
    points = corner.points(rest.arm_angle)
    figure = Figure(figsize=(7.0, 7.5), layout='constrained')
    axes = figure.add_subplot()
    draw_corner(axes, corner, rest.arm_angle, constructions=False)
    side = corner.hardpoints.side_sign
    o, a = np.array(points.lower_arm_inboard) * MM, np.array(points.lower_ball_joint) * MM
    w, p = np.array(points.wheel_center) * MM, np.array(points.contact_patch) * MM
    c = np.array(points.strut_top) * MM
    middle = 0.5 * (o + a)
    axes.plot(*middle, 's', color='tab:blue', ms=9)
    axes.annotate('m_a, I_a', middle, (middle[0] - side * 60, middle[1] - 70),
                  arrowprops={'arrowstyle': '-'})
    axes.plot(*w, 'o', color='tab:orange', ms=11)
    axes.annotate('m_u, I_u (knuckle, wheel)', w, (w[0] + side * 40, w[1] + 120),
                  arrowprops={'arrowstyle': '-'})
    axes.annotate('body m_b: heave h\n(O, C on the body)', c, (c[0] - side * 330, c[1] + 60),
                  arrowprops={'arrowstyle': '-'})
    axes.annotate('F = k (L_free - L) - c dL/dt + F_ext\nalong the strut',
                  0.5 * (c + np.array(points.strut_bottom) * MM),
                  (c[0] - side * 420, c[1] - 200), arrowprops={'arrowstyle': '-'})
    ground = p[1] - 0.0
    zig = np.array([[p[0], ground - 5 - 10 * k] for k in range(7)])
    zig[1:-1:2, 0] += 12
    zig[2:-1:2, 0] -= 12
    axes.plot(zig[:, 0], zig[:, 1], color='k', lw=1.2)
    axes.axhline(ground - 75, color='0.3', lw=2)
    axes.annotate('tyre k_t, c_t: F_t >= 0 (vertical, at the contact patch)\nroad r(t)',
                  (p[0], ground - 40), (p[0] - side * 520, ground - 130),
                  arrowprops={'arrowstyle': '-'})
    axes.set_aspect('equal')
    axes.set_xlabel('y [mm]')
    axes.set_ylabel('z [mm]')
    axes.set_title('MacPherson quarter car: q = (h, lower-arm angle)')
    axes.grid(True, alpha=0.3)
    _save(figure, path)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write docs/images/ride_model.png, ride_history.png, ride_frequency_response.png."""
    from iscm_ros.ride import simulate
    from iscm_ros.tools.ride import load_quarter_car

    args = sys.argv[1:] if argv is None else list(argv)
    if len(args) != 2:
        print('usage: python -m iscm_ros.tools.ride_figures PARAMS_FILE OUTPUT_DIR',
              file=sys.stderr)
        return 2
    model, road, _ = load_quarter_car(args[0])
    save_model_figure(os.path.join(args[1], 'ride_model.png'), model)
    plot_frequency_response(os.path.join(args[1], 'ride_frequency_response.png'), model)
    plot_history(os.path.join(args[1], 'ride_history.png'), simulate(model, road, 2.0, 1000.0),
                 model)
    return 0


if __name__ == '__main__':
    sys.exit(main())
