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

"""The strut-force command's rules, the held road height and the skyhook law."""

import math

from iscm_ros.drives.strut_force import (HeldRoadHeight, semi_active_force, skyhook_force,
                                         StrutForceCommand)
import pytest

MS = 1_000_000


def test_a_command_is_held_for_the_timeout_then_dropped():
    command = StrutForceCommand(timeout=0.1, max_force=5000.0, semi_active=False)
    assert command.force(0, 0.0) == 0.0 and not command.timed_out(0)  # none yet: passive
    assert command.offer(1200.0, 10 * MS)
    assert command.force(10 * MS, 0.0) == 1200.0
    assert command.force(110 * MS, 0.0) == 1200.0  # age 0.1 s: still held
    assert command.timed_out(111 * MS) and command.force(111 * MS, 0.0) == 0.0
    assert command.offer(-300.0, 200 * MS) and command.force(200 * MS, 0.0) == -300.0


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf])
def test_non_finite_commands_are_refused_and_change_nothing(value):
    command = StrutForceCommand(0.1, 5000.0, False)
    command.offer(700.0, 0)
    assert not command.offer(value, 50 * MS)
    assert command.refused == 1 and command.accepted == 1
    assert command.force(90 * MS, 0.0) == 700.0
    assert command.force(101 * MS, 0.0) == 0.0  # its age was not refreshed


def test_commands_are_clamped_and_counted():
    command = StrutForceCommand(0.1, 1000.0, False)
    assert command.offer(-4000.0, 0) and command.clamped == 1
    assert command.force(0, 0.0) == -1000.0
    command.set_limits(0.1, 500.0, False)  # a lower clamp applies to the command in force
    assert command.force(0, 0.0) == -500.0


def test_semi_active_gives_only_what_a_damper_could():
    assert semi_active_force(800.0, -0.1) == 800.0  # pushes while the strut shortens
    assert semi_active_force(800.0, 0.1) == 0.0
    assert semi_active_force(-800.0, 0.1) == -800.0
    assert semi_active_force(-800.0, 0.0) == 0.0
    command = StrutForceCommand(0.1, 5000.0, True)
    command.offer(800.0, 0)
    assert command.force(0, 0.2) == 0.0 and command.force(0, -0.2) == 800.0


def test_latency_is_receipt_to_first_applying_step():
    command = StrutForceCommand(0.1, 5000.0, False)
    assert math.isnan(command.latency_p99())
    command.offer(1.0, 0, steady_ns=5 * MS)
    command.force(0, 0.0, steady_ns=6 * MS)
    command.force(0, 0.0, steady_ns=9 * MS)  # the same command again: no new latency
    assert command.latency_p99() == pytest.approx(1e-3)


def test_the_held_road_height_refuses_bad_values():
    road = HeldRoadHeight()
    assert road.height(3.0) == 0.0
    assert road.offer(0.02) and road.height(5.0) == 0.02 and road.rate(5.0) == 0.0
    for value in (math.nan, math.inf, 1.5, -1.01):
        assert not road.offer(value)
    assert road.refused == 4 and road.height(6.0) == 0.02


def test_skyhook_force():
    assert skyhook_force(2000.0, 0.1, 0.3, False) == -200.0
    assert skyhook_force(2000.0, 0.1, 0.3, True) == -200.0  # the strut extends: a damper pulls
    assert skyhook_force(2000.0, 0.1, -0.3, True) == 0.0
