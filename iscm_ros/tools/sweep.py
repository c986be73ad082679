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
iscm-sweep: sample the ISCM over time; CSV, plots (paper Figs. 7-10), GIF.

Usage::

    iscm-sweep [--params-file FILE] [--duration SECONDS] [--samples N]
               [--solver closed-form|numerical] [--csv PATH] [--mcap PATH]
               [--plot PATH] [--animate PATH] [--json]

The mechanism and its crank motion come from the same ROS 2 parameter file
as ``iscm_node`` (defaults without one: the paper's L1 = 30 mm,
L2 = 10 mm, L4 = 5 mm, omega2 = 15 rad/s).  Samples are at
``t_i = i * duration / (N - 1)``, i = 0 .. N - 1, with the crank at
``theta2(t) = theta2(0) + omega2 t + alpha2 t^2 / 2``.  ``--mcap``: the samples as
iscm_node publishes them (joint_states and the six Float64 topics, stamped t_i;
:mod:`iscm_ros.tools.mcap_output`), for Foxglove, PlotJuggler, ``ros2 bag``.  A summary of the
geometry and its limit positions goes to stdout (``--json``: as JSON, SI
only).  Bad input exits with status 2 and one ``iscm-sweep: error: ...``
line on stderr; a runtime failure (solver, missing Matplotlib) with 1.

ROS-free.  Matplotlib is imported only for ``--plot`` / ``--animate``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Callable, Mapping, Optional, Sequence

from iscm_ros import parameters
from iscm_ros.interface import (FLOAT_TOPICS, JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS,
                                UNITS)
from iscm_ros.kinematics import (crank_motion, Extreme, Geometry, limit_positions, solve_states,
                                 STATE_FIELDS)
from iscm_ros.tools.cli import (EXIT_OK, figures_module, OneLineParser, run_command, ToolFailure,
                                UsageError, value_ranges, write_csv_rows, write_output)
import numpy as np
from numpy.typing import NDArray

PROG = 'iscm-sweep'
SOLVERS = ('closed-form', 'numerical')
CSV_FIELDS = ('time',) + STATE_FIELDS
CSV_HEADER = ','.join(CSV_FIELDS)
MAX_SAMPLES = 10_000_000
ANIMATION_FRAMES = 48

Array = NDArray[np.float64]
States = Mapping[str, Array]

OUTPUT_FIELDS = STATE_FIELDS[3:]


def build_parser() -> argparse.ArgumentParser:
    """
    Build the argument parser of ``iscm-sweep``.

    Returns
    -------
    argparse.ArgumentParser
        The parser; its errors raise :class:`UsageError`.

    """
    parser = OneLineParser(
        prog=PROG,
        description='Sample the inverted slider-crank mechanism over time and write '
                    'CSV, plots (Silva et al. 2013, Figs. 7-10) and an animation.')
    parser.add_argument('--params-file', metavar='FILE',
                        help='ROS 2 parameter YAML of iscm_node (default: built-in '
                             'defaults, the paper geometry at 15 rad/s)')
    parser.add_argument('--duration', type=float, default=0.5, metavar='SECONDS',
                        help='time span sampled, > 0 [s] (default: 0.5)')
    parser.add_argument('--samples', type=int, default=501, metavar='N',
                        help='number of samples, >= 2, t_i = i*duration/(N-1) '
                             '(default: 501)')
    parser.add_argument('--solver', choices=SOLVERS, default='closed-form',
                        help='solver for the CSV and summary (default: closed-form)')
    parser.add_argument('--csv', metavar='PATH', help='write one row per sample (SI)')
    parser.add_argument('--mcap', metavar='PATH',
                        help="write the samples as iscm_node's topics, stamped t_i (MCAP)")
    parser.add_argument('--plot', metavar='PATH',
                        help='write a PNG of paper Figs. 7-10 (closed form vs numerical)')
    parser.add_argument('--animate', metavar='PATH',
                        help='write an animated GIF of one crank revolution')
    parser.add_argument('--json', action='store_true',
                        help='print the summary as JSON (SI units only)')
    return parser


def load_config(path: Optional[str]) -> tuple[parameters.NodeConfig, list[str]]:
    """
    Load and validate the node parameters, as ``iscm_node`` would.

    Parameters
    ----------
    path:
        A ROS 2 parameter file, or None for the defaults.

    Returns
    -------
    tuple
        The validated configuration and the unknown-parameter warnings.

    Raises
    ------
    UsageError
        For a missing, unreadable or malformed file or an invalid value.

    """
    if path is None:
        return parameters.build_config({}), []
    try:
        values = parameters.load_parameter_file(path)
        config = parameters.build_config(values)
    except parameters.ConfigError as error:
        raise UsageError(str(error)) from None
    return config, parameters.unknown_parameter_warnings([str(name) for name in values])


def sample_times(duration: float, samples: int) -> Array:
    """
    Sample times ``t_i = i * duration / (samples - 1)``, i = 0 .. samples - 1.

    Parameters
    ----------
    duration:
        Time span [s], finite and > 0.
    samples:
        Number of samples, 2 .. :data:`MAX_SAMPLES`.

    Returns
    -------
    numpy.ndarray
        The times [s], from 0 to ``duration``.

    Raises
    ------
    UsageError
        For an invalid ``duration`` or ``samples``.

    """
    if not math.isfinite(duration) or duration <= 0.0:
        raise UsageError(f'--duration = {duration!r} s: must be finite and > 0')
    if not 2 <= samples <= MAX_SAMPLES:
        raise UsageError(f'--samples = {samples!r}: must be within [2, {MAX_SAMPLES}]')
    return np.arange(samples, dtype=np.float64) * duration / (samples - 1)


def crank_inputs(config: parameters.NodeConfig, times: Array) -> tuple[Array, Array, Array]:
    """
    Crank angle, velocity and acceleration at ``times`` (constant alpha2).

    Parameters
    ----------
    config:
        Validated parameters (initial angle, velocity, acceleration).
    times:
        Sample times [s].

    Returns
    -------
    tuple of numpy.ndarray
        theta2 [rad] (unwrapped), omega2 [rad/s], alpha2 [rad/s^2], each of
        the shape of ``times``.

    """
    theta2, omega2, alpha2 = crank_motion(config.initial_crank_angle, config.crank_velocity,
                                          config.crank_acceleration, times)
    shape = np.shape(times)
    return (np.broadcast_to(theta2, shape).astype(np.float64),
            np.broadcast_to(omega2, shape).astype(np.float64),
            np.full(shape, alpha2, dtype=np.float64))


def _numerical_solver() -> Callable[..., dict[str, Array]]:
    """Import the multibody solver (deferred: it is only needed on demand)."""
    from iscm_ros.kinematics.multibody import solve_numerical_array
    return solve_numerical_array


def solve(geometry: Geometry, theta2: Array, omega2: Array, alpha2: Array,
          solver: str = 'closed-form') -> dict[str, Array]:
    """
    Solve the mechanism at each crank state with the chosen solver.

    Parameters
    ----------
    geometry:
        A validated geometry.
    theta2, omega2, alpha2:
        Crank angle [rad], velocity [rad/s] and acceleration [rad/s^2].
    solver:
        ``'closed-form'`` (:func:`iscm_ros.kinematics.solve_states`) or
        ``'numerical'`` (:func:`iscm_ros.kinematics.multibody.solve_numerical_array`).

    Returns
    -------
    dict of str to numpy.ndarray
        One array per name in :data:`iscm_ros.kinematics.STATE_FIELDS`.

    Raises
    ------
    ToolFailure
        If the numerical solver fails.

    """
    if solver == 'closed-form':
        return solve_states(geometry, theta2, omega2, alpha2)
    if solver != 'numerical':
        raise ValueError(f'solver = {solver!r}: must be one of {SOLVERS}')
    try:
        states = _numerical_solver()(geometry, theta2, omega2, alpha2)
    except (RuntimeError, ValueError, np.linalg.LinAlgError) as error:
        raise ToolFailure(f'numerical solver failed: {error}') from None
    return {name: np.asarray(states[name], dtype=np.float64) for name in STATE_FIELDS}


def write_csv(path: str, times: Array, states: States) -> None:
    """
    Write one row per sample with :data:`CSV_HEADER`, floats at full precision.

    Parameters
    ----------
    path:
        Output file.
    times:
        Sample times [s].
    states:
        State arrays keyed by :data:`iscm_ros.kinematics.STATE_FIELDS` (SI).

    """
    write_csv_rows(path, CSV_HEADER, [times] + [states[name] for name in STATE_FIELDS])


def write_mcap(path: str, config: parameters.NodeConfig, times: Array, states: States) -> None:
    """Write the samples as iscm_node's state topics (:mod:`iscm_ros.tools.mcap_output`)."""
    from iscm_ros.tools.mcap_output import write_state_mcap
    write_state_mcap(path, times, states, FLOAT_TOPICS, config.joint_names,
                     JOINT_POSITION_FIELDS, JOINT_VELOCITY_FIELDS)


def _extreme(extreme: Optional[Extreme]) -> Optional[dict[str, float]]:
    """Convert an Extreme to a plain dict (None stays None)."""
    if extreme is None:
        return None
    return {'value': extreme.value, 'crank_angle': extreme.crank_angle}


def build_summary(config: parameters.NodeConfig, times: Array, states: States,
                  solver: str, duration: Optional[float] = None) -> dict[str, Any]:
    """
    Summarise the geometry, its limit positions and the sweep (SI units).

    Parameters
    ----------
    config:
        Validated parameters.
    times:
        Sample times [s].
    states:
        Solved states at ``times``.
    solver:
        Name of the solver used for ``states``.
    duration:
        Time span requested [s]; by default the last sample time.

    Returns
    -------
    dict
        JSON-ready: ``geometry``, ``crank_motion``, ``sweep``,
        ``limit_positions`` (names as :class:`iscm_ros.kinematics.limits.LimitPositions`,
        each ``{'value', 'crank_angle'}`` or None) and ``sweep_range`` (min and
        max of each output field with their times).

    """
    geometry = config.geometry
    limits = limit_positions(geometry)
    ranges = value_ranges(states, OUTPUT_FIELDS, times, 'time')
    return {
        'geometry': {
            'ground_length': geometry.ground_length,
            'crank_length': geometry.crank_length,
            'slider_offset': geometry.slider_offset,
            'assembly_branch': geometry.assembly_branch,
        },
        'crank_motion': {
            'initial_crank_angle': config.initial_crank_angle,
            'crank_velocity': config.crank_velocity,
            'crank_acceleration': config.crank_acceleration,
        },
        'sweep': {'duration': float(times[-1] if duration is None else duration),
                  'samples': int(times.size),
                  'solver': solver},
        'limit_positions': {
            name: _extreme(getattr(limits, name)) for name in (
                'min_coupler_length', 'max_coupler_length', 'min_slider_angle',
                'max_slider_angle', 'paper_min_coupler_length',
                'paper_max_coupler_length')},
        'sweep_range': ranges,
    }


def _quantity(value: float, field: str) -> str:
    """'0.0193649 m (19.3649 mm)': SI value, a human unit in parentheses."""
    unit, human_unit, factor = UNITS[field]
    return f'{value:.6g} {unit} ({factor * value:.6g} {human_unit})'


def format_summary(summary: Mapping[str, Any]) -> str:
    """
    Render :func:`build_summary` as human-readable text (SI, human units in parentheses).

    Parameters
    ----------
    summary:
        As returned by :func:`build_summary`.

    Returns
    -------
    str
        Several lines, without a trailing newline.

    """
    geometry, motion = summary['geometry'], summary['crank_motion']
    sweep, limits = summary['sweep'], summary['limit_positions']
    lines = [
        f"{PROG}: {sweep['samples']} samples over {sweep['duration']:g} s, "
        f"{sweep['solver']} solver",
        'geometry:',
        f"  L1 ground_length    {_quantity(geometry['ground_length'], 'coupler_length')}",
        f"  L2 crank_length     {_quantity(geometry['crank_length'], 'coupler_length')}",
        f"  L4 slider_offset    {_quantity(geometry['slider_offset'], 'coupler_length')}",
        f"  assembly_branch     {geometry['assembly_branch']}",
        'crank motion:',
        f"  theta2(0)           {_quantity(motion['initial_crank_angle'], 'crank_angle')}",
        f"  omega2              {_quantity(motion['crank_velocity'], 'crank_velocity')}",
        '  alpha2              '
        f"{_quantity(motion['crank_acceleration'], 'crank_acceleration')}",
    ]
    groups = (
        ('limit positions, true extremes over a revolution:',
         ('min_coupler_length', 'max_coupler_length', 'min_slider_angle',
          'max_slider_angle')),
        ("limit positions, paper's Eq. 22-26 (crank collinear with coupler; "
         'not the extremes):', ('paper_min_coupler_length', 'paper_max_coupler_length')),
    )
    for title, names in groups:
        lines.append(title)
        for name in names:
            field = 'slider_angle' if name.endswith('slider_angle') else 'coupler_length'
            label = name.replace('paper_', '').replace('_', ' ')
            extreme = limits[name]
            if extreme is None:
                reason = 'the slider turns fully' if field == 'slider_angle' else 'undefined'
                lines.append(f'  {label:<19} none ({reason})')
                continue
            lines.append(f"  {label:<19} {_quantity(extreme['value'], field)} at theta2 = "
                         f"{_quantity(extreme['crank_angle'], 'crank_angle')}")
    lines.append(f"sweep range, t = 0 .. {sweep['duration']:g} s:")
    for name, extent in summary['sweep_range'].items():
        lines.append(f"  {name:<28} min {_quantity(extent['min'], name)} at "
                     f"t = {extent['min_time']:.6g} s, max {_quantity(extent['max'], name)} "
                     f"at t = {extent['max_time']:.6g} s")
    return '\n'.join(lines)


def _figures() -> Any:
    """Import :mod:`iscm_ros.tools.figures` (and Matplotlib) on demand."""
    return figures_module('figures', '--plot and --animate need matplotlib and pillow')


def _references(summary: Mapping[str, Any]) -> dict[str, dict[str, list[float]]]:
    """Horizontal reference lines of the plot: the limit positions."""
    limits = summary['limit_positions']

    def values(*names: str) -> list[float]:
        return [limits[name]['value'] for name in names if limits[name] is not None]

    references = {
        'coupler_length': {
            'true min / max': values('min_coupler_length', 'max_coupler_length'),
            "paper's Eq. 26": values('paper_min_coupler_length', 'paper_max_coupler_length'),
        },
        'slider_angle': {'true min / max': values('min_slider_angle', 'max_slider_angle')},
    }
    return {field: {label: v for label, v in lines.items() if v}
            for field, lines in references.items()}


def save_plot(path: str, config: parameters.NodeConfig, times: Array,
              summary: Mapping[str, Any]) -> None:
    """
    Write the Figs. 7-10 grid: closed-form curves, numerical markers.

    Parameters
    ----------
    path:
        Output PNG.
    config:
        Validated parameters.
    times:
        Sample times [s].
    summary:
        From :func:`build_summary` (for the limit-position reference lines).

    """
    figures = _figures()
    geometry = config.geometry
    theta2, omega2, alpha2 = crank_inputs(config, times)
    closed_form = solve(geometry, theta2, omega2, alpha2, 'closed-form')
    every = slice(None, None, figures.numerical_stride(times.size))
    numerical = solve(geometry, theta2[every], omega2[every], alpha2[every], 'numerical')
    title = (f'Silva et al. (DINAME 2013) Figs. 7-10: $\\omega_2$ = '
             f'{config.crank_velocity:g} rad/s, $\\alpha_2$ = '
             f'{config.crank_acceleration:g} rad/s$^2$, $\\theta_2(0)$ = '
             f'{math.degrees(config.initial_crank_angle):g}°')
    figures.plot_sweep(path, geometry, times, closed_form, times[every], numerical,
                       reference_lines=_references(summary), title=title)


def run(args: argparse.Namespace) -> int:
    """
    Run a parsed ``iscm-sweep`` command line.

    Parameters
    ----------
    args:
        From :func:`build_parser`.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    UsageError, ToolFailure
        On bad input or a runtime failure.

    """
    config, warnings = load_config(args.params_file)
    for warning in warnings:
        print(f'warning: {warning}', file=sys.stderr)
    times = sample_times(args.duration, args.samples)
    theta2, omega2, alpha2 = crank_inputs(config, times)
    states = solve(config.geometry, theta2, omega2, alpha2, args.solver)
    summary = build_summary(config, times, states, args.solver, args.duration)
    if args.csv:
        write_output(lambda path: write_csv(path, times, states), args.csv)
    if args.mcap:
        write_output(lambda path: write_mcap(path, config, times, states), args.mcap)
    if args.plot:
        write_output(lambda path: save_plot(path, config, times, summary), args.plot)
    if args.animate:
        figures = _figures()
        write_output(lambda path: figures.save_revolution_animation(
            path, config.geometry, config.initial_crank_angle,
            direction=-1.0 if config.crank_velocity < 0.0 else 1.0,
            frames=ANIMATION_FRAMES), args.animate)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_summary(summary))
    return EXIT_OK


def main(argv: Optional[Sequence[str]] = None) -> int:
    """
    Entry point of the ``iscm-sweep`` console script.

    Parameters
    ----------
    argv:
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        0 on success, 2 on bad input, 1 on a runtime failure; errors are
        reported as one ``iscm-sweep: error: ...`` line on stderr.

    """
    return run_command(PROG, build_parser(), run, argv)


if __name__ == '__main__':
    sys.exit(main())
