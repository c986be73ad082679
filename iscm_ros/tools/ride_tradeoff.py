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
iscm-ride-tradeoff: comfort against road holding, passive dampers and skyhook gains.

Usage::

    iscm-ride-tradeoff --params-file config/quarter_car_iso.yaml [--duration S]
                       [--dampers 0.33,0.5,1,2] [--gains 1000,2000,4000,8000]
                       [--bases 0.33,1] [--json] [--plot PNG]

Runs the road plant of ``macpherson_node`` (:class:`~iscm_ros.ride.plant.RidePlant`, the
same fixed 1 ms steps) on the file's road, ROS-free and in process:

* passive: the file's damper (``damper.bump``/``damper.rebound``) scaled by each of
  ``--dampers``;
* skyhook: on each passive base of ``--bases``, ``iscm-skyhook``'s law
  (:func:`~iscm_ros.drives.strut_force.skyhook_force`), ideal and semi-active, at each of
  ``--gains``, the force of each step computed from the state the step starts in: what
  the loop over DDS gives while the controller answers within a tick (the node publishes
  the state of t_k at the tick of t_k and steps t_k -> t_k+1 at the next tick with the
  command in force then).

Each run starts at rest and is measured from t = 1 s to ``--duration``: the body
acceleration RMS [m/s^2] (comfort) and the dynamic tyre load RMS, std of the tyre force
[N] (road holding), with that load over the static one.  Prints a table (``--json``: the
rows); ``--plot``: body acceleration RMS against dynamic tyre load RMS, one curve per
family (needs Matplotlib).  Bad input: one line, status 2; a run that leaves the travel
range: one line, status 1.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Optional, Sequence

from iscm_ros.drives.strut_force import skyhook_force
from iscm_ros.ride import QuarterCar
from iscm_ros.ride.plant import RidePlant
from iscm_ros.tools.cli import (EXIT_OK, OneLineParser, run_command, ToolFailure, UsageError,
                                write_output)
from iscm_ros.tools.ride import load_quarter_car
import numpy as np

PROG = 'iscm-ride-tradeoff'
STEP = 0.001
SETTLE = 1.0
MAX_DURATION = 600.0


def _numbers(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: comma-separated numbers') from None
    if not values or not all(math.isfinite(v) and v >= 0.0 for v in values):
        raise argparse.ArgumentTypeError(f'{text!r}: finite numbers >= 0')
    return values


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser; its errors raise UsageError."""
    parser = OneLineParser(prog=PROG, description='Comfort vs road holding of the ride plant: '
                           'passive dampers and skyhook gains on the same road.')
    parser.add_argument('--params-file', metavar='FILE', required=True,
                        help='the quarter car and its road, e.g. config/quarter_car_iso.yaml')
    parser.add_argument('--duration', type=float, default=20.0, metavar='S',
                        help='simulated seconds per run (default 20; measured from 1 s)')
    parser.add_argument('--dampers', type=_numbers, default=[0.33, 0.5, 1.0, 1.5, 2.0],
                        help="passive: scales of the file's damper (default 0.33,0.5,1,1.5,2)")
    parser.add_argument('--bases', type=_numbers, default=[0.33, 1.0],
                        help='skyhook: damper scales it runs over (default 0.33,1)')
    parser.add_argument('--gains', type=_numbers, default=[1000.0, 2000.0, 4000.0, 8000.0],
                        help='skyhook gains [N s/m] (default 1000,2000,4000,8000)')
    parser.add_argument('--json', action='store_true', help='print the rows as JSON (SI)')
    parser.add_argument('--plot', metavar='PNG', help='draw the trade-off')
    return parser


def scaled(model: QuarterCar, scale: float) -> QuarterCar:
    """Return ``model`` with both damper coefficients times ``scale``."""
    from dataclasses import replace
    p = model.parameters
    return QuarterCar(model.corner, replace(p, damper_bump=p.damper_bump * scale,
                                            damper_rebound=p.damper_rebound * scale))


def run_once(model: QuarterCar, road: Any, duration: float, gain: float = 0.0,
             semi_active: bool = False) -> dict[str, float]:
    """Run the plant for ``duration`` [s]; return the two RMS figures after SETTLE."""
    plant = RidePlant(model, road, STEP)
    steps = int(round(duration / STEP))
    acceleration, tyre = np.empty(steps), np.empty(steps)
    for k in range(steps):
        state = plant.state
        force = skyhook_force(gain, state.body_velocity, plant.strut_velocity(state),
                              semi_active) if gain else 0.0
        if plant.advance_to((k + 1) * STEP, lambda state: force) != 1:
            raise ToolFailure(plant.failure or f'the plant stopped at t = {k * STEP!r} s')
        out = plant.output()
        acceleration[k], tyre[k] = out.body_acceleration, out.tyre_force
    window = slice(int(SETTLE / STEP), steps)
    load = float(np.std(tyre[window]))
    return {'body_acceleration_rms': float(np.sqrt(np.mean(acceleration[window] ** 2))),
            'tyre_load_rms': load, 'tyre_load_ratio': load / model.static_tyre_force}


def tradeoff(model: QuarterCar, road: Any, duration: float, dampers: Sequence[float],
             bases: Sequence[float], gains: Sequence[float]) -> list[dict[str, Any]]:
    """Return one row per run: family, damper scale, gain and the figures."""
    p = model.parameters
    rows = []
    for scale in dampers:
        rows.append({'family': 'passive', 'damper_scale': scale, 'gain': 0.0,
                     'damper_bump': p.damper_bump * scale,
                     'damper_rebound': p.damper_rebound * scale,
                     **run_once(scaled(model, scale), road, duration)})
    for base in bases:
        for semi_active in (False, True):
            family = f"skyhook {'semi-active' if semi_active else 'ideal'} on {base:g}x damper"
            for gain in gains:
                rows.append({'family': family, 'damper_scale': base, 'gain': gain,
                             'damper_bump': p.damper_bump * base,
                             'damper_rebound': p.damper_rebound * base,
                             **run_once(scaled(model, base), road, duration, gain,
                                        semi_active)})
    return rows


def format_rows(rows: list[dict[str, Any]]) -> str:
    """Return the rows as a Markdown table."""
    lines = ['| run | damper bump/rebound [N s/m] | gain [N s/m] | body acc. RMS [m/s^2] | '
             'tyre load RMS [N] (/ static) |', '|---|---|---|---|---|']
    for row in rows:
        lines.append(f"| {row['family']} | {row['damper_bump']:.0f} / "
                     f"{row['damper_rebound']:.0f} | {row['gain']:.0f} | "
                     f"{row['body_acceleration_rms']:.3f} | {row['tyre_load_rms']:.0f} "
                     f"({row['tyre_load_ratio']:.3f}) |")
    return '\n'.join(lines)


def plot(rows: list[dict[str, Any]], path: str) -> None:
    """Draw body acceleration RMS against tyre load RMS, one curve per family."""
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except ImportError:
        raise ToolFailure('--plot needs Matplotlib (pip install matplotlib)') from None
    figure, axes = plt.subplots(figsize=(7.0, 5.0))
    for family in dict.fromkeys(row['family'] for row in rows):
        members = [row for row in rows if row['family'] == family]
        axes.plot([r['tyre_load_rms'] for r in members],
                  [r['body_acceleration_rms'] for r in members], 'o-', label=family)
        for r in members:
            label = f"{r['damper_scale']:g}x" if family == 'passive' else f"{r['gain']:g}"
            axes.annotate(label, (r['tyre_load_rms'], r['body_acceleration_rms']),
                          fontsize=7, textcoords='offset points', xytext=(3, 3))
    axes.set_xlabel('dynamic tyre load RMS [N] (road holding: lower is better)')
    axes.set_ylabel('body acceleration RMS [m/s$^2$] (comfort: lower is better)')
    axes.set_title('Passive dampers and skyhook gains on the same road')
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    write_output(lambda: figure.savefig(path, dpi=120), path)
    plt.close(figure)


def run(args: argparse.Namespace) -> int:
    """Run the trade-off; print it."""
    if not (math.isfinite(args.duration) and SETTLE < args.duration <= MAX_DURATION):
        raise UsageError(f'--duration = {args.duration!r} s: must be > {SETTLE} and <= '
                         f'{MAX_DURATION}')
    model, road, warnings = load_quarter_car(args.params_file)
    for warning in warnings:
        print(f'{PROG}: warning: {warning}', file=sys.stderr)
    if not all(scale > 0.0 for scale in args.dampers + args.bases):
        raise UsageError('--dampers/--bases: scales must be > 0')
    rows = tradeoff(model, road, args.duration, args.dampers, args.bases, args.gains)
    if args.plot:
        plot(rows, args.plot)
    print(json.dumps(rows, indent=2) if args.json else format_rows(rows))
    return EXIT_OK


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``iscm-ride-tradeoff``: 0 ok, 2 bad input, 1 runtime failure."""
    return run_command(PROG, build_parser(), run, argv)


if __name__ == '__main__':
    sys.exit(main())
