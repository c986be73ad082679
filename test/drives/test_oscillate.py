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

"""Tests of the sine drive: values, exact derivatives against finite differences, NumPy path."""

import math

from hypothesis import given, settings, strategies as st
from iscm_ros.drives import sine_motion, sine_motions
import numpy as np
import pytest


def test_the_sine_takes_its_extremes_and_centre_where_it_should():
    offset, amplitude, frequency = 0.2, 0.5, 2.0
    assert sine_motion(offset, amplitude, frequency, 0.0) == (0.2, amplitude * 4 * math.pi, 0.0)
    top = sine_motion(offset, amplitude, frequency, 0.125)  # a quarter period
    assert top[0] == pytest.approx(0.7) and top[1] == pytest.approx(0.0, abs=1e-12)
    assert top[2] == pytest.approx(-amplitude * (4 * math.pi) ** 2)


@settings(deadline=None)  # correctness, not timing: the machine is shared
@given(st.floats(-3.0, 3.0), st.floats(0.0, 2.0), st.floats(0.0, 50.0), st.floats(0.0, 100.0))
def test_the_derivatives_match_central_differences(offset, amplitude, frequency, time):
    step = 1e-6
    before, now, after = (sine_motion(offset, amplitude, frequency, t)
                          for t in (time - step, time, time + step))
    scale = (abs(offset) + amplitude) * (1.0 + 2 * math.pi * frequency) ** 2 + 1e-12
    assert now[1] == pytest.approx((after[0] - before[0]) / (2 * step), abs=1e-6 * scale)
    assert now[2] == pytest.approx((after[1] - before[1]) / (2 * step), abs=1e-4 * scale)


def test_zero_amplitude_or_frequency_holds_the_offset():
    assert sine_motion(0.3, 0.0, 5.0, 1.234) == (0.3, 0.0, -0.0)
    assert sine_motion(0.3, 0.7, 0.0, 1.234) == (0.3, 0.0, -0.0)


def test_the_numpy_path_agrees_with_the_scalar_path():
    times = np.linspace(0.0, 3.0, 303).reshape(3, 101)
    arrays = sine_motions(-0.01, 0.02, 1.7, times)
    assert all(array.shape == (3, 101) for array in arrays)
    for index, time in np.ndenumerate(times):
        scalar = sine_motion(-0.01, 0.02, 1.7, float(time))
        assert [array[index] for array in arrays] == pytest.approx(scalar, rel=1e-15, abs=1e-18)
