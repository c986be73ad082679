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
iscm-ride: the MacPherson quarter car over a road -- static, modes, history, metrics.

Usage::

    iscm-ride --params-file FILE [--duration S] [--rate HZ] [--csv PATH] [--json]
              [--plot PNG] [--frequency-response PNG] [--mcap PATH]

Reads the ROS 2 parameter file of ``macpherson_node`` (the corner's ``hardpoints.*``,
``travel.*`` and the ride's ``quarter_car.*``, ``spring.*``, ``damper.*``, ``tyre.*``,
``road.*``; docs/ride.md), starts at rest in the static equilibrium and integrates
:mod:`iscm_ros.ride` for ``--duration`` seconds, sampling at t = k / rate.  ``--csv``:
one row per sample (header :data:`CSV_HEADER`, SI), written to a temporary file and
renamed, so a failed run leaves none.  ``--plot``: the history (road, heave, travel,
forces); ``--frequency-response``: body-acceleration and tyre-load transmissibility;
``--mcap``: the history as the topics macpherson_node publishes in road mode
(:func:`write_mcap`).
Prints a summary, as JSON with ``--json``.  Bad input exits with status 2 and one
``iscm-ride: error: ...`` line; a run that leaves the travel range (or a missing
Matplotlib) with 1, naming the time and the travel.  ROS-free (``--mcap`` uses the
node's ROS-free sample rule, :func:`iscm_ros.node.corner_sample.corner_sample`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Optional, Sequence

from iscm_ros.ride import (check_covers, HISTORY_FIELDS, QuarterCar, RideError, RideHistory,
                           simulate, static_equilibrium)
from iscm_ros.ride.linear import linear_modes, ride_rate, wheel_rate
from iscm_ros.ride.metrics import ride_metrics
from iscm_ros.tools.cli import (EXIT_OK, figures_module, OneLineParser, run_command, ToolFailure,
                                UsageError, write_csv_rows, write_output)
from iscm_ros.tools.quarter_car_file import load_quarter_car

PROG = 'iscm-ride'
CSV_HEADER = ','.join(HISTORY_FIELDS)
DEFAULT_DURATION = 5.0
DEFAULT_RATE = 1000.0
MAX_DURATION = 3600.0
MAX_RATE = 1.0e5
MAX_SAMPLES = 10_000_000


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``iscm-ride``; its errors raise UsageError."""
    parser = OneLineParser(prog=PROG, description='Ride of a MacPherson quarter car on the '
                           'exact corner kinematics: static, modes, time history, metrics.')
    parser.add_argument('--params-file', metavar='FILE', required=True,
                        help='ROS 2 parameter YAML of macpherson_node with the ride sections, '
                             'e.g. config/quarter_car.yaml')
    parser.add_argument('--duration', type=float, default=DEFAULT_DURATION, metavar='S',
                        help=f'simulated time [s] (default: {DEFAULT_DURATION})')
    parser.add_argument('--rate', type=float, default=DEFAULT_RATE, metavar='HZ',
                        help=f'output samples per second [Hz] (default: {DEFAULT_RATE})')
    parser.add_argument('--csv', metavar='PATH', help='write the time history (SI)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON (SI)')
    parser.add_argument('--plot', metavar='PNG', help='draw the time history')
    parser.add_argument('--mcap', metavar='PATH',
                        help="write the history as macpherson_node's road-mode topics (MCAP)")
    parser.add_argument('--frequency-response', metavar='PNG',
                        help='draw body-acceleration and tyre-load transmissibility')
    return parser


def check_options(args: argparse.Namespace) -> None:
    """Refuse a duration or rate outside their rules."""
    if not (math.isfinite(args.duration) and 0.0 < args.duration <= MAX_DURATION):
        raise UsageError(f'--duration = {args.duration!r} s: must be > 0 and <= '
                         f'{MAX_DURATION!r}')
    if not (math.isfinite(args.rate) and 0.0 < args.rate <= MAX_RATE):
        raise UsageError(f'--rate = {args.rate!r} Hz: must be > 0 and <= {MAX_RATE!r}')
    if args.duration * args.rate > MAX_SAMPLES:
        raise UsageError(f'--duration = {args.duration!r} s at --rate = {args.rate!r} Hz: '
                         f'more than {MAX_SAMPLES} samples')


def build_summary(model: QuarterCar, history: RideHistory) -> dict[str, Any]:
    """Return the JSON summary: static, modes, wheel_rate, ride_rate, metrics (SI)."""
    rest = static_equilibrium(model)
    metrics = ride_metrics(history, model)
    return {
        'static': {'body_heave': rest.body_heave, 'wheel_travel': rest.wheel_travel,
                   'strut_length': rest.strut_length, 'spring_force': rest.spring_force,
                   'tyre_force': rest.tyre_force},
        'modes': [{'frequency': float(mode.frequency),
                   'damping_ratio': float(mode.damping_ratio)} for mode in linear_modes(model)],
        'wheel_rate': wheel_rate(model, rest),
        'ride_rate': ride_rate(model, rest),
        'metrics': {key: float(value) for key, value in metrics._asdict().items()},
    }


def format_summary(summary: dict[str, Any], duration: float, rate: float) -> str:
    """Render :func:`build_summary` as text (SI)."""
    rest, metrics = summary['static'], summary['metrics']
    lines = [f'{PROG}: {duration:g} s at {rate:g} Hz',
             'static: ' + ', '.join(f'{key} = {value:.6g}' for key, value in rest.items())]
    lines += [f"mode {index + 1}: {mode['frequency']:.4f} Hz, damping ratio "
              f"{mode['damping_ratio']:.4f}" for index, mode in enumerate(summary['modes'])]
    lines.append(f"wheel_rate = {summary['wheel_rate']:.6g} N/m, ride_rate = "
                 f"{summary['ride_rate']:.6g} N/m")
    lines += [f'{key} = {value:.6g}' for key, value in metrics.items()]
    return '\n'.join(lines)


def _figures() -> Any:
    """Import :mod:`iscm_ros.tools.ride_figures` (and Matplotlib) on demand."""
    return figures_module('ride_figures')


def write_mcap(path: str, model: QuarterCar, history: RideHistory) -> int:
    """
    Write ``history`` as macpherson_node's road-mode ticks (stamps = the simulated times).

    Per sample: ``joint_states`` (the node's joint names, positions and velocities) and a
    Float64 per corner and ride topic, computed by the node's own sample rule from the
    corner state at the sample's wheel travel moving at -strut_velocity / motion_ratio.
    Returns the messages written.
    """
    import numpy as np

    from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_JOINT_NAMES,
                                    MACPHERSON_RIDE_TOPICS)
    from iscm_ros.node.corner_sample import (corner_sample, JOINT_POSITION_FIELDS,
                                             JOINT_VELOCITY_FIELDS)
    from iscm_ros.tools.mcap_output import write_state_mcap

    corner = model.corner
    design_camber = corner.state_at_wheel_travel(0.0).camber_angle
    samples = []
    for travel, strut_velocity in zip(history.wheel_travel, history.strut_velocity):
        state = corner.state_at_wheel_travel(float(travel))
        samples.append(corner_sample(corner, design_camber, state,
                                     -float(strut_velocity) / state.motion_ratio))
    fields = type(samples[0])._fields
    states = {name: np.array([sample[i] for sample in samples]) for i, name in
              enumerate(fields)}
    states.update({name: getattr(history, name) for name in MACPHERSON_RIDE_TOPICS})
    return write_state_mcap(path, history.time, states,
                            MACPHERSON_FLOAT_TOPICS + MACPHERSON_RIDE_TOPICS,
                            MACPHERSON_JOINT_NAMES, JOINT_POSITION_FIELDS,
                            JOINT_VELOCITY_FIELDS)


def run(args: argparse.Namespace) -> int:
    """Run a parsed ``iscm-ride`` command line; raise UsageError/ToolFailure."""
    check_options(args)
    model, road, warnings = load_quarter_car(args.params_file)
    for warning in warnings:
        print(f'warning: {warning}', file=sys.stderr)
    try:
        check_covers(road, args.duration)
    except RideError as error:
        raise UsageError(str(error)) from None
    try:
        history = simulate(model, road, args.duration, args.rate)
    except RideError as error:
        raise ToolFailure(str(error)) from None
    summary = build_summary(model, history)
    if args.csv:
        write_output(lambda path: write_csv_rows(path, CSV_HEADER, list(history)), args.csv)
    if args.mcap:
        write_output(lambda path: write_mcap(path, model, history), args.mcap)
    if args.plot:
        figures = _figures()
        write_output(lambda path: figures.plot_history(path, history, model), args.plot)
    if args.frequency_response:
        figures = _figures()
        write_output(lambda path: figures.plot_frequency_response(path, model),
                     args.frequency_response)
    print(json.dumps(summary, indent=2) if args.json else
          format_summary(summary, args.duration, args.rate))
    return EXIT_OK


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``iscm-ride``: 0 ok, 2 bad input, 1 runtime failure."""
    return run_command(PROG, build_parser(), run, argv)


if __name__ == '__main__':
    sys.exit(main())
