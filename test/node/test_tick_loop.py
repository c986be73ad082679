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

"""TickLoop: the spin loop's own tick timers, on a clock the test steps (no ROS)."""

from iscm_ros.node.tick_loop import TickLoop
import pytest

PERIOD_NS = 1_000_000  # 1 kHz


class SteppedClock:
    """A CLOCK_MONOTONIC stand-in: time moves only when the test says so."""

    def __init__(self) -> None:
        self.now_ns = 5_000_000_000

    def __call__(self) -> int:
        return self.now_ns


@pytest.fixture
def clock() -> SteppedClock:
    return SteppedClock()


def test_a_timer_fires_once_per_period_from_one_period_after_creation(clock):
    loop = TickLoop(clock)
    calls = []
    loop.create_timer(PERIOD_NS * 1e-9, lambda: calls.append(clock.now_ns))
    start = clock.now_ns
    assert loop.run_due() == pytest.approx(1e-3)
    assert calls == []
    clock.now_ns += PERIOD_NS - 1
    assert loop.run_due() == pytest.approx(1e-9)
    assert calls == []
    for tick in range(1, 4):
        clock.now_ns = start + tick * PERIOD_NS
        assert loop.run_due() == pytest.approx(1e-3)
    assert calls == [start + tick * PERIOD_NS for tick in range(1, 4)]


def test_a_late_tick_skips_the_missed_ones_and_keeps_the_phase(clock):
    loop = TickLoop(clock)
    calls = []
    loop.create_timer(PERIOD_NS * 1e-9, lambda: calls.append(clock.now_ns))
    start = clock.now_ns
    clock.now_ns = start + 3 * PERIOD_NS + 400_000  # ticks 1, 2 and 3 are due: one call
    assert loop.run_due() == pytest.approx(0.6e-3)
    assert len(calls) == 1
    clock.now_ns = start + 4 * PERIOD_NS  # back on the grid
    loop.run_due()
    assert len(calls) == 2


def test_a_callback_knows_how_late_after_its_last_deadline_it_runs(clock):
    # What a self-timed tick subtracts to step to the time it was due at.
    loop = TickLoop(clock)
    lates = []
    timer = loop.create_timer(PERIOD_NS * 1e-9, lambda: lates.append(timer.late_ns))
    start = clock.now_ns
    for now_ns in (start + PERIOD_NS, start + 2 * PERIOD_NS + 150_000,
                   start + 5 * PERIOD_NS + 400_000):  # on time, late, three periods on
        clock.now_ns = now_ns
        loop.run_due()
    assert lates == [0, 150_000, 400_000]


def test_a_callback_reads_its_lateness_against_the_deadline_it_fired_for(clock):
    # A stall between the loop's reading and the callback's shifts both readings alike.
    loop = TickLoop(clock)
    lates = []

    def tick():
        clock.now_ns += 700_000  # the host stalls the callback 0.7 ms before it reads
        lates.append(loop.now_ns() - timer.deadline_ns)
    timer = loop.create_timer(PERIOD_NS * 1e-9, tick)
    start = clock.now_ns
    for now_ns in (start + PERIOD_NS, start + 2 * PERIOD_NS + 150_000,
                   start + 5 * PERIOD_NS + 400_000):
        clock.now_ns = now_ns
        loop.run_due()
    assert lates == [700_000, 850_000, 1_100_000]


def test_destroyed_timers_never_fire_and_destroying_twice_is_harmless(clock):
    loop = TickLoop(clock)
    calls = []
    first = loop.create_timer(1e-3, lambda: calls.append('first'))
    second = loop.create_timer(1e-3, lambda: calls.append('second'))

    def destroy_both() -> None:  # a callback that stops itself and the next timer
        loop.destroy_timer(third)
        loop.destroy_timer(second)

    loop.destroy_timer(first)
    third = loop.create_timer(1e-3, destroy_both)
    loop.destroy_timer(first)
    clock.now_ns += PERIOD_NS
    loop.run_due()
    assert calls == ['second']  # second ran before third destroyed it
    clock.now_ns += 10 * PERIOD_NS
    assert loop.run_due() is None
    assert calls == ['second']


def test_a_callback_that_destroys_a_later_timer_stops_it_in_the_same_pass(clock):
    loop = TickLoop(clock)
    calls = []
    loop.create_timer(1e-3, lambda: loop.destroy_timer(later))
    later = loop.create_timer(1e-3, lambda: calls.append('later'))
    clock.now_ns += PERIOD_NS
    loop.run_due()
    assert calls == []


@pytest.mark.parametrize('period', [0.0, -1e-3, float('nan')])
def test_a_period_that_is_not_positive_is_refused(clock, period):
    with pytest.raises(ValueError, match='must be > 0'):
        TickLoop(clock).create_timer(period, lambda: None)
