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

"""Tests of the drive-input timeout: the age of the last accepted input as OK / WARN / ERROR."""

from iscm_ros.drives import ERROR_TIMEOUT_FACTOR, input_age, Level
import pytest

S = 1_000_000_000  # ns


@pytest.mark.parametrize('age_ns, level', [
    (0, Level.OK), (S // 2, Level.OK), (S // 2 + 1, Level.WARN),
    (3 * S // 2, Level.WARN), (3 * S // 2 + 1, Level.ERROR), (3600 * S, Level.ERROR)])
def test_the_level_follows_the_age_of_the_last_input(age_ns, level):
    start, last = 5 * S, 7 * S
    status = input_age(last + age_ns, last, start, timeout=0.5)
    assert status.level is level
    assert status.age == pytest.approx(age_ns * 1e-9, abs=1e-9)
    assert status.message.startswith(f'last input {age_ns * 1e-9:.3f} s ago')
    assert 'drive.timeout = 0.5 s' in status.message


def test_before_any_input_the_age_runs_from_the_start():
    status = input_age(9 * S, None, 5 * S, timeout=1.0)
    assert status.level is Level.ERROR and status.age == pytest.approx(4.0)
    assert status.message.startswith('no input for 4.000 s since start')
    assert input_age(5 * S, None, 5 * S, timeout=1.0).level is Level.OK


def test_the_levels_are_the_diagnostics_bytes_and_error_is_three_timeouts():
    assert (Level.OK, Level.WARN, Level.ERROR) == (0, 1, 2)
    assert ERROR_TIMEOUT_FACTOR == 3.0


def test_a_clock_behind_the_last_input_is_age_zero():
    assert input_age(S, 2 * S, 0, timeout=0.5) == (Level.OK, 0.0, input_age(S, S, 0, 0.5)[2])
