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
iscm-bench, quarter_car section (the ride library): 10 s of ISO 8608 C at 20 m/s, 1 kHz out.

What ``iscm-ride --params-file config/quarter_car_iso.yaml --duration 10`` computes
(static equilibrium, the run from rest, the history at t = k / 1000), timed in this
process: CPU seconds of the process (``time.process_time``: one thread, so one core)
and wall seconds, the best of :data:`REPEATS` runs after one warm-up (first-call
costs: imports, the road's FFT).  Target (issue 20): <= 0.5 s, i.e. >= 20x real time.

Self-contained: :func:`measure_ride` returns the figures, :func:`ride_rows` the table
rows (:func:`~iscm_ros.tools.bench.targets.make_row`), :func:`ride_errors` none, and the
module ends with its :data:`SECTION` (order 55; the bench finds it in ``sections/``).
``python -m iscm_ros.tools.bench.sections.quarter_car`` measures and prints the rows as JSON.
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any, Optional

from iscm_ros.tools.bench.files import default_params_file
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import make_row, passes, Row

DURATION = 10.0
RATE = 1000.0
REPEATS = 5
TARGET = ('<= 0.5 s', 0.5)


def default_ride_file() -> str:
    """config/quarter_car_iso.yaml of the source tree, else of the installed share."""
    return default_params_file('quarter_car_iso.yaml')


def measure_ride(settings: Optional[dict[str, Any]] = None) -> dict[str, Any]:
    """Time the ISO run (CPU and wall seconds, best of REPEATS) and count its steps."""
    from iscm_ros.ride import RideIntegrator, simulate
    from iscm_ros.tools.quarter_car_file import load_quarter_car

    path = (settings or {}).get('ride_params_file') or default_ride_file()
    model, road, _ = load_quarter_car(path)
    simulate(model, road, 1.0, RATE)  # warm-up
    cpu, wall, integrator = [], [], None
    for _ in range(REPEATS):
        integrator = RideIntegrator(model)
        start_cpu, start_wall = time.process_time(), time.perf_counter()
        simulate(model, road, DURATION, RATE, integrator)
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start_wall)
    return {'params_file': path, 'cpu_s': min(cpu), 'wall_s': min(wall),
            'real_time_factor': DURATION / min(cpu), 'segments': integrator.segments,
            'method': integrator.method, 'rtol': integrator.rtol}


def ride_rows(data: dict[str, Any]) -> list[Row]:
    """Rows of the section: CPU seconds (with the target), wall seconds, real-time factor."""
    text, limit = TARGET
    subject = 'iscm_ros.ride.simulate'
    figure = f'10 s ISO 8608 C at 20 m/s, 1 kHz output ({data["method"]}, rtol {data["rtol"]:g})'
    return [
        make_row('quarter_car', subject, figure + ', CPU', 'cpu_s', data['cpu_s'], 's',
                 f"{data['cpu_s']:.3f}", target=text,
                 passed=passes(text, data['cpu_s'], limit)),
        make_row('quarter_car', subject, figure + ', wall', 'wall_s', data['wall_s'], 's',
                 f"{data['wall_s']:.3f}"),
        make_row('quarter_car', subject, 'real-time factor (CPU)', 'real_time_factor',
                 data['real_time_factor'], 'x', f"{data['real_time_factor']:.1f}",
                 target='>= 20 x', passed=passes('>= 20 x', data['real_time_factor'], 20.0)),
    ]


def ride_errors(data: dict[str, Any]) -> list[str]:
    """Return no errors: the section has no runs that can fail to be measured."""
    return []


SECTION = Section('quarter_car', measure_ride, ride_rows, ride_errors, order=55)


def main(argv: Optional[list[str]] = None) -> int:
    """Measure and print the rows as JSON (optional argument: a ride parameter file)."""
    args = sys.argv[1:] if argv is None else argv
    data = measure_ride({'ride_params_file': args[0]} if args else None)
    print(json.dumps(ride_rows(data), indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
