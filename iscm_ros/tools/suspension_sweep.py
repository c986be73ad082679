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
iscm-suspension: sweep a MacPherson corner over wheel travel; CSV, damper table, plot.

Usage::

    iscm-suspension --params-file FILE [--travel-min M] [--travel-max M]
                    [--samples N] [--csv PATH] [--mcap PATH] [--plot PATH]
                    [--table PATH] [--json]

The corner is read from the ROS 2 parameter file of ``macpherson_node``
(``hardpoints.*``, ``travel.*``, ``drive.*``; docs/suspension.md) and solved
through the ISCM (:mod:`iscm_ros.suspension`) at N wheel travels evenly
spaced over [travel-min, travel-max] (default [-travel.rebound,
travel.bump]).  ``--csv``: one row per sample, SI.  ``--mcap``: the samples as
macpherson_node's Float64 topics (those of its outputs a sweep has: all but
strut_velocity), sample k stamped k * ``MCAP_PERIOD_S`` as if swept at 100 Hz.  ``--table``: a
data-logger conversion table, N rows evenly spaced in strut length.
``--plot``: camber, track change, roll-centre height, motion ratio and strut
length against wheel travel.  A summary (design values, ranges, mean motion
ratio) goes to stdout, as JSON with ``--json``.  Bad input exits with status
2 and one ``iscm-suspension: error: ...`` line on stderr; a missing
Matplotlib with 1.  ROS-free.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Mapping, Optional, Sequence

from iscm_ros.parameters.corner import CornerConfig, load_corner_file
from iscm_ros.suspension import (HARDPOINT_NAMES, MacPhersonCorner, STATE_FIELDS, SuspensionError,
                                 Travel)
from iscm_ros.tools.cli import (EXIT_OK, figures_module, OneLineParser, run_command, UsageError,
                                value_ranges, write_csv_rows, write_output)
import numpy as np
from numpy.typing import NDArray

PROG = 'iscm-suspension'
CSV_HEADER = ','.join(STATE_FIELDS)
TABLE_FIELDS = ('strut_length', 'wheel_travel', 'lower_arm_angle', 'camber_angle',
                'motion_ratio')
TABLE_HEADER = ','.join(TABLE_FIELDS)
DEFAULT_SAMPLES = 161
#: Simulated time between two samples in ``--mcap`` [s]: a sweep at 100 Hz.
MCAP_PERIOD_S = 0.01
MAX_SAMPLES = 10_000_000

Array = NDArray[np.float64]
States = Mapping[str, Array]


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``iscm-suspension``; its errors raise UsageError."""
    parser = OneLineParser(prog=PROG, description='Sweep a MacPherson strut corner over '
                           'wheel travel: camber, track, roll centre, motion ratio, strut length.')
    parser.add_argument('--params-file', metavar='FILE', required=True,
                        help='ROS 2 parameter YAML of macpherson_node (hardpoints.*, '
                             'travel.*), e.g. config/macpherson.yaml')
    parser.add_argument('--travel-min', type=float, metavar='M',
                        help='lowest wheel travel swept [m] (default: -travel.rebound)')
    parser.add_argument('--travel-max', type=float, metavar='M',
                        help='highest wheel travel swept [m] (default: travel.bump)')
    parser.add_argument('--samples', type=int, default=DEFAULT_SAMPLES, metavar='N',
                        help=f'samples of the sweep and rows of the table, >= 2 '
                             f'(default: {DEFAULT_SAMPLES})')
    parser.add_argument('--csv', metavar='PATH', help='write one row per sample (SI)')
    parser.add_argument('--mcap', metavar='PATH',
                        help="write the samples as macpherson_node's Float64 topics, one "
                             f'sample per {MCAP_PERIOD_S * 1e3:g} ms (MCAP)')
    parser.add_argument('--plot', metavar='PATH', help='write the sweep sheet as PNG')
    parser.add_argument('--table', metavar='PATH',
                        help='write the damper-potentiometer conversion table (CSV, evenly '
                             'spaced in strut length)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON (SI)')
    return parser


def sweep_corner(config: CornerConfig, travel_min: Optional[float],
                 travel_max: Optional[float]) -> tuple[MacPhersonCorner, float, float]:
    """
    Return the corner validated over the configured travel and the sweep range, and the range.

    A sweep beyond a configured limit widens the range the corner is checked
    over; if the corner cannot reach it, the error names the option.
    """
    corner = config.corner
    low = -corner.travel.rebound if travel_min is None else travel_min
    high = corner.travel.bump if travel_max is None else travel_max
    for option, value in (('--travel-min', low), ('--travel-max', high)):
        if not math.isfinite(value):
            raise UsageError(f'{option} = {value!r} m: must be finite')
    if not low < high:
        raise UsageError(f'--travel-min = {low!r} m, --travel-max = {high!r} m: need '
                         '--travel-min < --travel-max')
    bump, rebound = max(corner.travel.bump, high), max(corner.travel.rebound, -low)
    if (bump, rebound) != (corner.travel.bump, corner.travel.rebound):
        try:
            corner = MacPhersonCorner(
                corner.hardpoints, Travel(bump, rebound),
                bump_label=f'--travel-max = {high!r} m', rebound_label=f'--travel-min = {low!r} m')
        except SuspensionError as error:
            raise UsageError(str(error)) from None
    return corner, low, high


def build_summary(config: CornerConfig, corner: MacPhersonCorner, states: States,
                  travel_min: float, travel_max: float) -> dict[str, Any]:
    """Design values, the ISCM of the corner, output ranges and the mean motion ratio."""
    travel = states['wheel_travel']
    ranges = value_ranges(states, STATE_FIELDS, travel, 'wheel_travel')
    strut = states['strut_length']
    return {
        'side': corner.hardpoints.side,
        'hardpoints': {name: list(getattr(corner.hardpoints, name)) for name in HARDPOINT_NAMES},
        'travel': {'bump': config.corner.travel.bump, 'rebound': config.corner.travel.rebound},
        'iscm': {'ground_length': corner.ground_length, 'crank_length': corner.crank_length,
                 'slider_offset': corner.slider_offset,
                 'assembly_branch': corner.assembly_branch,
                 'design_crank_angle': corner.design_crank_angle},
        'design': corner.state(0.0)._asdict(),
        'sweep': {'travel_min': travel_min, 'travel_max': travel_max,
                  'samples': int(travel.size)},
        'ranges': ranges,
        # the mean of -dL/dx over the sweep is exactly -(L(max) - L(min)) / (max - min)
        'mean_motion_ratio': float(-(strut[-1] - strut[0]) / (travel[-1] - travel[0])),
    }


#: How the summary shows each output: unit label and factor from SI.
DISPLAY = {'wheel_travel': ('mm', 1e3), 'lower_arm_angle': ('deg', math.degrees(1.0)),
           'strut_length': ('mm', 1e3), 'motion_ratio': ('-', 1.0),
           'camber_angle': ('deg', math.degrees(1.0)),
           'camber_gain': ('deg/m', math.degrees(1.0)), 'half_track': ('mm', 1e3),
           'track_change': ('mm', 1e3), 'instant_center_y': ('mm', 1e3),
           'instant_center_z': ('mm', 1e3), 'roll_center_height': ('mm', 1e3),
           'kingpin_inclination': ('deg', math.degrees(1.0)), 'scrub_radius': ('mm', 1e3)}


def format_summary(summary: Mapping[str, Any]) -> str:
    """Render :func:`build_summary` as text (SI and, in parentheses, mm / deg)."""
    iscm, sweep = summary['iscm'], summary['sweep']
    lines = [f"{PROG}: {summary['side']} corner, {sweep['samples']} samples over wheel travel "
             f"{sweep['travel_min']:g} .. {sweep['travel_max']:g} m",
             f"ISCM: L1 = {iscm['ground_length']:.6g} m, L2 = {iscm['crank_length']:.6g} m, "
             f"L4 = {iscm['slider_offset']:.6g} m, {iscm['assembly_branch']} branch, "
             f"theta2 at design = {math.degrees(iscm['design_crank_angle']):.4f} deg",
             f"{'output':<20} {'design':>24} {'min':>12} {'max':>12}"]
    for name in STATE_FIELDS:
        unit, factor = DISPLAY[name]
        value, extent = summary['design'][name], summary['ranges'][name]
        lines.append(f'{name:<20} {value:>11.6g} ({factor * value:>9.4f} {unit:<5})'
                     f" {factor * extent['min']:>12.4f} {factor * extent['max']:>12.4f}")
    lines.append(f"mean motion ratio    {summary['mean_motion_ratio']:.6g}")
    return '\n'.join(lines)


def _figures() -> Any:
    """Import :mod:`iscm_ros.tools.suspension_figures` (and Matplotlib) on demand."""
    return figures_module('suspension_figures')


def write_mcap(path: str, states: States) -> None:
    """Write the sweep as macpherson_node's Float64 topics, sample k at k * MCAP_PERIOD_S."""
    from iscm_ros.interface import MACPHERSON_FLOAT_TOPICS
    from iscm_ros.tools.mcap_output import write_state_mcap
    topics = [name for name in MACPHERSON_FLOAT_TOPICS if name in STATE_FIELDS]
    times = np.arange(states['wheel_travel'].size) * MCAP_PERIOD_S
    write_state_mcap(path, times, states, topics)


def run(args: argparse.Namespace) -> int:
    """Run a parsed ``iscm-suspension`` command line; raise UsageError/ToolFailure."""
    if not 2 <= args.samples <= MAX_SAMPLES:
        raise UsageError(f'--samples = {args.samples!r}: must be within [2, {MAX_SAMPLES}]')
    try:
        config, warnings = load_corner_file(args.params_file)
    except SuspensionError as error:
        raise UsageError(str(error)) from None
    for warning in warnings:
        print(f'warning: {warning}', file=sys.stderr)
    corner, low, high = sweep_corner(config, args.travel_min, args.travel_max)
    travel = np.linspace(low, high, args.samples)
    states = corner.states_at_wheel_travel(travel)
    summary = build_summary(config, corner, states, low, high)
    if args.csv:
        columns = [states[name] for name in STATE_FIELDS]
        write_output(lambda path: write_csv_rows(path, CSV_HEADER, columns), args.csv)
    if args.mcap:
        write_output(lambda path: write_mcap(path, states), args.mcap)
    if args.table:
        lengths = np.linspace(states['strut_length'].min(), states['strut_length'].max(),
                              args.samples)
        table = corner.states_at_strut_length(lengths)
        rows = [table[name] for name in TABLE_FIELDS]
        write_output(lambda path: write_csv_rows(path, TABLE_HEADER, rows), args.table)
    if args.plot:
        figures = _figures()
        write_output(lambda path: figures.plot_sweep_sheet(path, corner, states), args.plot)
    print(json.dumps(summary, indent=2) if args.json else format_summary(summary))
    return EXIT_OK


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``iscm-suspension``: 0 ok, 2 bad input, 1 runtime failure."""
    return run_command(PROG, build_parser(), run, argv)


if __name__ == '__main__':
    sys.exit(main())
