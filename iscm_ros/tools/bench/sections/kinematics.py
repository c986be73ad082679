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

"""Timing of the kinematics: closed form (scalar and NumPy) and the numerical solver."""

from __future__ import annotations

import math
import timeit
from typing import Any, Callable

from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import kinematics_rows
import numpy as np

VECTOR_SAMPLES = 1_000_000


def best_time(function: Callable[[], Any], number: int, repeat: int) -> float:
    """Return the best seconds per call over ``repeat`` rounds of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def bench_kinematics(geometry: Any = None, crank_velocity: float = 15.0) -> dict[str, float]:
    """Time the ISCM state: scalar, vectorised and numerical."""
    from iscm_ros.kinematics import Geometry
    from iscm_ros.kinematics import solve_state, solve_states
    from iscm_ros.kinematics.multibody import MultibodySolver

    geometry = geometry or Geometry()
    angles = [0.001 * k for k in range(1000)]

    def scalar() -> None:
        for angle in angles:
            solve_state(geometry, angle, crank_velocity, 0.0)

    scalar_s = best_time(scalar, number=10, repeat=5) / len(angles)

    samples = np.linspace(0.0, 200.0 * math.pi, VECTOR_SAMPLES)
    solve_states(geometry, samples[:1000], crank_velocity, 0.0)  # first-call costs
    vector_s = best_time(lambda: solve_states(geometry, samples, crank_velocity, 0.0),
                         number=1, repeat=5)

    solver = MultibodySolver(geometry)
    step = crank_velocity / 1000.0  # consecutive 1 kHz samples: the warm-start case
    solver.solve(0.0, crank_velocity, 0.0)
    position = [0.0]

    def numerical() -> None:
        position[0] += step
        solver.solve(position[0], crank_velocity, 0.0)

    numerical_s = best_time(numerical, number=100, repeat=5)
    return {
        'scalar_us': scalar_s * 1e6,
        'vectorised_states_per_s': VECTOR_SAMPLES / vector_s,
        'numerical_us': numerical_s * 1e6,
        'numerical_over_scalar': numerical_s / scalar_s,
    }


SECTION = Section('kinematics', lambda settings: bench_kinematics(), kinematics_rows, order=10)
