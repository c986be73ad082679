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
Figures of the ISCM: mechanism drawing, sweep plots, revolution animation.

Used by :mod:`iscm_ros.tools.sweep` (``--plot``, ``--animate``) and for the
images in ``docs/images``.  Only the object-oriented Matplotlib API is used
(:class:`matplotlib.figure.Figure` with an Agg canvas), so importing this
module neither selects nor changes a global backend and never opens a
window.  Everything is computed in SI units; drawings are in millimetres
and plots show degrees and millimetres where the axis label says so.

Positions follow :mod:`iscm_ros.kinematics.points`: O = (0, 0), C = (L1, 0),
A = L2 (cos th2, sin th2), B = C + L4 (cos th4, sin th4), and the coupler
direction B -> A is th3 = th4 + s 90 deg with s the branch sign.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Optional, Sequence

from iscm_ros.kinematics import Geometry, MechanismState, solve_state, solve_states
from iscm_ros.kinematics.points import mechanism_points, MechanismPoints
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Arc, Circle, Polygon
import numpy as np
from numpy.typing import NDArray

MM = 1.0e3
"""Metres to millimetres, for drawing only."""

LINK_COLORS = {1: '0.35', 2: 'tab:blue', 3: 'tab:orange', 4: 'tab:green'}
NUMERICAL_POINTS = 40
"""About this many numerical-solver markers per plot panel."""

Array = NDArray[np.float64]
_MIN_ARC = math.radians(6.0)


def _in_millimetres(points: MechanismPoints) -> tuple[Array, ...]:
    """O, A, B, C [mm] and the unit vectors B->A (e) and C->B (u), as arrays."""
    return (*(MM * np.array(p) for p in (points.o, points.a, points.b, points.c)),
            np.array(points.coupler_direction), np.array(points.slider_direction))


def _sizes(geometry: Geometry) -> dict[str, float]:
    """Drawing sizes [m] scaled to the mechanism (paper: 8 x 4 mm block)."""
    scale = geometry.ground_length + geometry.crank_length
    return {
        'block_length': 0.16 * scale,
        'block_height': min(0.07 * scale, 0.55 * geometry.slider_offset),
        'strut_extension': 0.12 * scale,
        'dimension_gap': 0.06 * scale,
        'ground': 0.03 * scale,
    }


def _dimension_offset(geometry: Geometry) -> float:
    """Distance [m] of the L3 dimension line from the coupler axis."""
    sizes = _sizes(geometry)
    return 0.5 * sizes['block_height'] + sizes['dimension_gap']


def mechanism_extent(geometry: Geometry, margin: float = 0.08
                     ) -> tuple[float, float, float, float]:
    """
    Bounding box [m] of everything drawn over one crank revolution.

    Parameters
    ----------
    geometry:
        A validated geometry.
    margin:
        Extra border, as a fraction of L1 + L2.

    Returns
    -------
    tuple of float
        ``(xmin, xmax, ymin, ymax)`` in metres, fixed over a revolution so
        that animation frames share one view.

    """
    theta2 = np.linspace(-math.pi, math.pi, 721)
    states = solve_states(geometry, theta2)
    theta4 = states['slider_angle']
    theta3 = theta4 + geometry.branch_sign * 0.5 * math.pi
    u = np.stack([np.cos(theta4), np.sin(theta4)], axis=-1)
    e = np.stack([np.cos(theta3), np.sin(theta3)], axis=-1)
    a = geometry.crank_length * np.stack([np.cos(theta2), np.sin(theta2)], axis=-1)
    b = np.array([geometry.ground_length, 0.0]) + geometry.slider_offset * u
    sizes = _sizes(geometry)
    reach = sizes['strut_extension']
    offset = _dimension_offset(geometry)
    points = np.concatenate([
        a, b, a + reach * e, b - reach * e, a + offset * u, b + offset * u,
        np.array([[0.0, -2.2 * sizes['ground']], [0.0, 2.2 * sizes['ground']],
                  [geometry.ground_length, -2.2 * sizes['ground']],
                  [geometry.ground_length, 2.2 * sizes['ground']]]),
    ])
    pad = margin * (geometry.ground_length + geometry.crank_length)
    lower = points.min(axis=0) - pad
    upper = points.max(axis=0) + pad
    return float(lower[0]), float(upper[0]), float(lower[1]), float(upper[1])


def _ground_symbol(ax: Axes, point: Array, size: float, side: float = -1.0) -> None:
    """Draw a hatched ground triangle at a pivot, below (``side`` < 0) or above (mm)."""
    x, y = point
    down = math.copysign(size, side)
    base, bottom = y + 1.6 * down, y + 2.2 * down
    ax.add_patch(Polygon([(x, y), (x - size, base), (x + size, base)], closed=True,
                         facecolor='0.85', edgecolor='0.3', lw=0.8, zorder=1))
    ax.add_patch(Polygon([(x - 1.6 * size, base), (x + 1.6 * size, base),
                          (x + 1.6 * size, bottom), (x - 1.6 * size, bottom)],
                         closed=True, facecolor='none', edgecolor='0.3', hatch='////',
                         lw=0.0, zorder=1))
    ax.plot([x - 1.6 * size, x + 1.6 * size], [base, base], color='0.3', lw=0.8, zorder=1)


def _angle_arc(ax: Axes, center: Array, radius: float, start: float, stop: float,
               text: str, color: str, label_at: float = 0.5) -> None:
    """
    Arrowed arc from ``start`` to ``stop`` [rad] about ``center`` (mm), labelled.

    The label sits outside the arc at the fraction ``label_at`` of the way
    from ``start`` to ``stop``.  Arcs under :data:`_MIN_ARC` are skipped.
    """
    if abs(stop - start) < _MIN_ARC:
        return  # too small to draw legibly (e.g. theta2 = 0)
    low, high = (start, stop) if stop >= start else (stop, start)
    ax.add_patch(Arc(tuple(center), 2.0 * radius, 2.0 * radius, theta1=math.degrees(low),
                     theta2=math.degrees(high), color=color, lw=1.0, zorder=3))
    tip = center + radius * np.array([math.cos(stop), math.sin(stop)])
    ahead = 1.0 if stop >= start else -1.0
    tangent = ahead * np.array([-math.sin(stop), math.cos(stop)])
    ax.annotate('', xy=tuple(tip), xytext=tuple(tip - 0.05 * radius * tangent),
                arrowprops={'arrowstyle': '-|>', 'color': color, 'lw': 1.0,
                            'mutation_scale': 8, 'shrinkA': 0, 'shrinkB': 0}, zorder=3)
    middle = start + label_at * (stop - start)
    label = center + 1.45 * radius * np.array([math.cos(middle), math.sin(middle)])
    ax.text(label[0], label[1], text, color=color, ha='center', va='center',
            fontsize=10, zorder=5)


def _link_number(ax: Axes, point: Array, number: int, toward: Optional[Array] = None,
                 distance: float = 11.0) -> None:
    """Circled link number near ``point`` (mm), pushed ``distance`` points along ``toward``."""
    direction = np.zeros(2) if toward is None else toward / np.linalg.norm(toward)
    ax.annotate(str(number), xy=tuple(point), xytext=tuple(distance * direction),
                textcoords='offset points', ha='center', va='center', fontsize=8,
                color=LINK_COLORS[number], zorder=6,
                bbox={'boxstyle': 'circle,pad=0.2', 'fc': 'white',
                      'ec': LINK_COLORS[number], 'lw': 0.8})


def _segment_distance(point: Array, start: Array, end: Array) -> float:
    """Distance from ``point`` to the segment ``start``-``end``."""
    along = end - start
    fraction = float(np.clip((point - start) @ along / (along @ along), 0.0, 1.0))
    return float(np.linalg.norm(point - start - fraction * along))


def _point_label(ax: Axes, point: Array, text: str, away: Array,
                 distance: float = 10.0) -> None:
    """Label a joint ``distance`` points from ``point`` (mm) in direction ``away``."""
    direction = away / np.linalg.norm(away)
    ax.annotate(text, xy=tuple(point), xytext=tuple(distance * direction),
                textcoords='offset points', ha='center', va='center',
                fontsize=11, fontweight='bold', zorder=6)


def draw_mechanism(ax: Axes, geometry: Geometry, crank_angle: float,
                   labels: bool = True) -> MechanismState:
    """
    Draw the ISCM at one crank angle on ``ax`` (axes in millimetres).

    Draws the ground O-C (link 1), crank O-A (2), coupler B-A (3) with its
    strut line extended beyond A and B, slider arm C-B (4), the slider block
    at B, the joints and the path of A.  With ``labels``, also the joint
    names O, A, B, C, the link numbers 1-4, the angles theta2 (at O) and
    theta4 (at C) and the L3 dimension along the coupler.

    Parameters
    ----------
    ax:
        Matplotlib axes; its aspect is set equal and its limits to
        :func:`mechanism_extent`.
    geometry:
        A validated geometry.
    crank_angle:
        theta2 [rad].
    labels:
        Whether to draw names, link numbers and annotations.

    Returns
    -------
    MechanismState
        The state drawn (closed form).

    """
    state = solve_state(geometry, crank_angle)
    points = mechanism_points(geometry, state)
    sizes = {name: MM * value for name, value in _sizes(geometry).items()}
    o, a, b, c, e, u = _in_millimetres(points)
    crank = MM * geometry.crank_length

    ax.add_patch(Circle((0.0, 0.0), crank, fill=False, ls=':', lw=0.8, color='0.6',
                        zorder=0))
    # Ground symbols on the side away from the slider arm (mirrored branches).
    _ground_symbol(ax, o, sizes['ground'], -geometry.branch_sign)
    _ground_symbol(ax, c, sizes['ground'], -geometry.branch_sign)
    ax.plot([o[0], c[0]], [o[1], c[1]], color=LINK_COLORS[1], lw=2.5,
            solid_capstyle='round', zorder=2)
    reach = sizes['strut_extension']
    for start, end in ((a, a + reach * e), (b, b - reach * e)):
        ax.plot([start[0], end[0]], [start[1], end[1]], color=LINK_COLORS[3], lw=1.2,
                ls='--', zorder=1)
    ax.plot([b[0], a[0]], [b[1], a[1]], color=LINK_COLORS[3], lw=3.0,
            solid_capstyle='butt', zorder=2)
    ax.plot([o[0], a[0]], [o[1], a[1]], color=LINK_COLORS[2], lw=3.5,
            solid_capstyle='round', zorder=3)
    ax.plot([c[0], b[0]], [c[1], b[1]], color=LINK_COLORS[4], lw=3.5,
            solid_capstyle='round', zorder=3)
    half_length = 0.5 * sizes['block_length'] * e
    half_height = 0.5 * sizes['block_height'] * u
    corners = [b + half_length + half_height, b - half_length + half_height,
               b - half_length - half_height, b + half_length - half_height]
    ax.add_patch(Polygon(corners, closed=True, facecolor='#b7e3b7',
                         edgecolor=LINK_COLORS[4], lw=1.2, alpha=0.9, zorder=4))
    for joint in (o, a, c):
        ax.add_patch(Circle(tuple(joint), 0.35 * sizes['ground'], facecolor='white',
                            edgecolor='black', lw=1.2, zorder=5))
    ax.plot([b[0]], [b[1]], marker='o', ms=3, color='black', zorder=5)

    if labels:
        _annotate(ax, geometry, state, points, sizes)

    xmin, xmax, ymin, ymax = mechanism_extent(geometry)
    ax.set_xlim(MM * xmin, MM * xmax)
    ax.set_ylim(MM * ymin, MM * ymax)
    ax.set_aspect('equal')
    ax.set_xlabel('x [mm]')
    ax.set_ylabel('y [mm]')
    ax.grid(True, lw=0.3, alpha=0.5)
    return state


def _annotate(ax: Axes, geometry: Geometry, state: MechanismState, points: MechanismPoints,
              sizes: Mapping[str, float]) -> None:
    """Joint names, link numbers, theta2, theta4 and the L3 dimension (mm)."""
    o, a, b, c, e, u = _in_millimetres(points)
    crank = MM * geometry.crank_length
    offset = MM * geometry.slider_offset
    theta2 = math.atan2(a[1], a[0])

    # Joint names: O and C below-outside, A away from the coupler's far end,
    # B beyond the block (away from C).
    sign = geometry.branch_sign
    _point_label(ax, o, 'O', np.array([-1.0, 0.6 * sign]))
    _point_label(ax, c, 'C', np.array([1.0, -0.6 * sign]), distance=15.0)
    _point_label(ax, a, 'A', a / np.linalg.norm(a) + 0.6 * e, distance=12.0)
    corner = b + 0.5 * sizes['block_height'] * u - 0.5 * sizes['block_length'] * e
    _point_label(ax, corner, 'B', u - e, distance=8.0)

    # Link numbers 1-4 as in the paper.
    _link_number(ax, 0.62 * (o + c), 1, np.array([0.0, -1.0]))
    normal2 = np.array([-a[1], a[0]]) / crank
    _link_number(ax, 0.55 * a, 2, -normal2 if normal2 @ (c - o) > 0 else normal2)
    gap = MM * _dimension_offset(geometry)
    # Link 3's number between the coupler and its dimension line, where it
    # is farthest from the ground link O-C.
    candidates = [b + f * (a - b) + 0.5 * gap * u for f in np.linspace(0.3, 0.7, 9)]
    _link_number(ax, max(candidates, key=lambda p: _segment_distance(p, o, c)), 3)
    normal4 = np.array([-u[1], u[0]])
    _link_number(ax, c + 0.4 * offset * u, 4, normal4 if normal4[0] <= 0 else -normal4)

    # theta2 at O from the +x axis (along O-C); theta4 at C from a +x reference.
    sweep2 = theta2 % (2.0 * math.pi)
    _angle_arc(ax, o, 0.45 * crank, 0.0, sweep2, r'$\theta_2$', LINK_COLORS[2])
    reference = 1.6 * offset
    ax.plot([c[0], c[0] + reference], [c[1], c[1]], color='0.4', lw=0.8, ls='--', zorder=1)
    _angle_arc(ax, c, 0.75 * offset, 0.0, state.slider_angle, r'$\theta_4$',
               LINK_COLORS[4], label_at=0.3)

    # L3 dimension B-A, offset away from C (outside the block).
    start, end = b + gap * u, a + gap * u
    for foot, head in ((b + 0.5 * sizes['block_height'] * u, start), (a, end)):
        tip = head + 0.25 * sizes['dimension_gap'] * u
        ax.plot([foot[0], tip[0]], [foot[1], tip[1]], color='0.3', lw=0.6, zorder=2)
    ax.annotate('', xy=tuple(end), xytext=tuple(start),
                arrowprops={'arrowstyle': '<|-|>', 'color': '0.3', 'lw': 0.8,
                            'mutation_scale': 8, 'shrinkA': 0, 'shrinkB': 0}, zorder=2)
    middle = 0.5 * (start + end)
    angle = (math.degrees(math.atan2(e[1], e[0])) + 90.0) % 180.0 - 90.0
    # The text's own 'up' is +-u: put its bottom (or top) edge on the u side.
    up = np.array([-math.sin(math.radians(angle)), math.cos(math.radians(angle))])
    ax.annotate(r'$L_3$', xy=tuple(middle), xytext=tuple(3.0 * u),
                textcoords='offset points', ha='center',
                va='bottom' if up @ u > 0.0 else 'top', rotation=angle,
                rotation_mode='anchor', fontsize=10, color='0.2', zorder=5)


def _new_figure(width: float, height: float, dpi: float = 100.0,
                layout: Optional[str] = None) -> Figure:
    """Create a Figure with its own Agg canvas (no pyplot, no global backend)."""
    figure = Figure(figsize=(width, height), dpi=dpi, layout=layout)
    FigureCanvasAgg(figure)
    return figure


def _geometry_caption(geometry: Geometry) -> str:
    """'L1 = 30 mm, L2 = 10 mm, L4 = 5 mm, positive branch'."""
    return (f'$L_1$ = {MM * geometry.ground_length:g} mm, '
            f'$L_2$ = {MM * geometry.crank_length:g} mm, '
            f'$L_4$ = {MM * geometry.slider_offset:g} mm, '
            f'{geometry.assembly_branch} branch')


def save_mechanism_figure(path: str, geometry: Geometry,
                          crank_angle: float = math.radians(45)) -> None:
    """
    Save a labelled drawing of the mechanism at ``crank_angle`` as an image.

    Parameters
    ----------
    path:
        Output file; the format follows its extension (PNG, SVG, PDF...).
    geometry:
        A validated geometry.
    crank_angle:
        theta2 [rad], 45 deg by default (the paper's multibody example).

    """
    figure = _new_figure(7.0, 4.6, dpi=120.0)
    ax = figure.add_subplot(1, 1, 1)
    state = draw_mechanism(ax, geometry, crank_angle, labels=True)
    ax.set_title(f'Inverted slider-crank at $\\theta_2$ = {math.degrees(crank_angle):.0f}°: '
                 f'$\\theta_4$ = {math.degrees(state.slider_angle):.2f}°, '
                 f'$L_3$ = {MM * state.coupler_length:.2f} mm\n'
                 + _geometry_caption(geometry), fontsize=10)
    figure.tight_layout()
    figure.savefig(path)


#: Panels of the sweep plot: (state field, axis label, factor from SI).
SWEEP_PANELS = (
    ('slider_angle', r'slider angle $\theta_4$ [deg]', 180.0 / math.pi),
    ('coupler_length', r'coupler length $L_3$ [mm]', MM),
    ('slider_angular_velocity', r'slider ang. velocity $\omega_4$ [rad/s]', 1.0),
    ('coupler_velocity', r'coupler velocity $\dot L_3$ [mm/s]', MM),
    ('slider_angular_acceleration', r'slider ang. accel. $\alpha_4$ [rad/s$^2$]', 1.0),
    ('coupler_acceleration', r'coupler accel. $\ddot L_3$ [mm/s$^2$]', MM),
)


#: Which figure of Silva et al. (2013) each panel of :data:`SWEEP_PANELS` redraws.
SWEEP_PAPER_FIGURES = ('paper Fig. 7(a)', 'paper Fig. 8', 'paper Fig. 9(a)',
                       'paper Fig. 9(b)', 'paper Fig. 10(a)', 'paper Fig. 10(b)')


def numerical_stride(samples: int, points: int = NUMERICAL_POINTS) -> int:
    """
    Sample stride giving about ``points`` numerical markers over ``samples``.

    Parameters
    ----------
    samples:
        Number of sweep samples (>= 2).
    points:
        Wanted number of markers.

    Returns
    -------
    int
        k >= 1; the markers are at samples 0, k, 2k, ...

    """
    return max(1, round((samples - 1) / points))


def _continuous(field: str, values: Array) -> Array:
    """Unwrap angles so that a plotted curve has no 2 pi jumps."""
    return np.unwrap(values) if field == 'slider_angle' else values


def plot_sweep(path: str, geometry: Geometry, times: Array,
               closed_form: Mapping[str, Array], numerical_times: Array,
               numerical: Mapping[str, Array],
               reference_lines: Optional[Mapping[str, Mapping[str, Sequence[float]]]] = None,
               title: str = '') -> None:
    """
    Save the 3 x 2 grid of paper Figs. 7-10 as an image.

    Left column: slider angle, angular velocity and acceleration; right
    column: coupler length, velocity and acceleration; all vs time.
    Closed-form values are drawn as lines, the numerical solver's as
    markers.

    Parameters
    ----------
    path:
        Output file (PNG by extension).
    geometry:
        The geometry swept (for the caption).
    times:
        Sample times [s] of ``closed_form``.
    closed_form:
        State arrays keyed by state field (SI), from
        :func:`iscm_ros.kinematics.solve_states`.
    numerical_times:
        Times [s] of ``numerical``.
    numerical:
        State arrays from the multibody solver at ``numerical_times``.
    reference_lines:
        Optional horizontal reference lines, ``{field: {label: (value, ...)}}``
        with values in SI (e.g. the limit positions of the coupler length).
    title:
        First line of the figure title.

    """
    figure = _new_figure(11.0, 10.0, dpi=100.0, layout='constrained')
    axes = figure.subplots(3, 2, sharex=True)
    legend: dict[str, Any] = {}
    for index, (field, label, factor) in enumerate(SWEEP_PANELS):
        ax = axes[index // 2][index % 2]
        curve = _continuous(field, closed_form[field])
        ax.plot(times, factor * curve, color='tab:blue', lw=1.6,
                label='closed form (kinematics)')
        points = numerical[field]
        if field == 'slider_angle':
            # Put each numerical angle on the branch of the curve at that time.
            nearest = np.interp(numerical_times, times, curve)
            points = points + 2.0 * math.pi * np.round((nearest - points) / (2.0 * math.pi))
        ax.plot(numerical_times, factor * points, ls='none', marker='o', ms=4.5,
                mfc='none', mec='tab:red', mew=1.0, label='numerical (multibody)')
        styles = (('0.3', '--'), ('tab:purple', ':'), ('tab:brown', '-.'))
        lines = (reference_lines or {}).get(field, {})
        for (name, values), (color, style) in zip(lines.items(), styles):
            for number, value in enumerate(values):
                ax.axhline(factor * value, color=color, ls=style, lw=1.0,
                           label=name if number == 0 else None)
        for handle, text in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(text, handle)
        ax.set_title(SWEEP_PAPER_FIGURES[index], fontsize=9, loc='left')
        ax.set_ylabel(label)
        ax.grid(True, lw=0.4, alpha=0.6)
        if index >= 4:
            ax.set_xlabel('time t [s]')
    caption = _geometry_caption(geometry)
    figure.suptitle(f'{title}\n{caption}' if title else caption, fontsize=11)
    figure.legend(list(legend.values()), list(legend.keys()), loc='outside lower center',
                  ncol=len(legend), fontsize=9, frameon=False)
    figure.savefig(path)


def save_revolution_animation(path: str, geometry: Geometry, initial_angle: float = 0.0,
                              direction: float = 1.0, frames: int = 48,
                              fps: float = 12.0) -> None:
    """
    Save an animated GIF of one crank revolution.

    Parameters
    ----------
    path:
        Output GIF file.
    geometry:
        A validated geometry.
    initial_angle:
        theta2 of the first frame [rad].
    direction:
        Sense of rotation: > 0 counter-clockwise, < 0 clockwise.
    frames:
        Frames per revolution (the last frame is one step before the first,
        so the GIF loops smoothly).
    fps:
        Frames per second of the GIF.

    """
    if frames < 2:
        raise ValueError(f'frames = {frames!r}: need at least 2')
    sense = -1.0 if direction < 0 else 1.0
    figure = _new_figure(5.6, 3.6, dpi=100.0)
    ax = figure.add_subplot(1, 1, 1)
    angles = initial_angle + sense * 2.0 * math.pi * np.arange(frames) / frames

    def update(frame: int) -> list:
        ax.clear()
        theta2 = float(angles[frame])
        state = draw_mechanism(ax, geometry, theta2, labels=True)
        ax.set_title(f'$\\theta_2$ = {math.degrees(theta2) % 360.0:5.1f}°   '
                     f'$\\theta_4$ = {math.degrees(state.slider_angle):6.1f}°   '
                     f'$L_3$ = {MM * state.coupler_length:5.2f} mm', fontsize=9)
        return []

    update(0)
    figure.tight_layout()
    animation = FuncAnimation(figure, update, frames=frames, blit=False, repeat=False)
    animation.save(path, writer=PillowWriter(fps=fps))
