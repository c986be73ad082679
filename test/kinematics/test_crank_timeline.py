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

"""CrankTimeline: exact crank angle from integer nanoseconds, continuity on re-anchoring."""

from fractions import Fraction
import math

from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics.crank_timeline import (CrankTimeline, TickClock, TWO_PI_DENOMINATOR,
                                                TWO_PI_NUMERATOR)
import pytest

TWO_PI = Fraction(TWO_PI_NUMERATOR, TWO_PI_DENOMINATOR)


def exact_angle(initial, velocity, acceleration, elapsed_ns):
    """Return theta0 + w t + a t^2 / 2 wrapped to (-pi, pi], in exact arithmetic."""
    t = Fraction(elapsed_ns, 10**9)
    angle = Fraction(initial) + Fraction(velocity) * t + Fraction(acceleration) * t * t / 2
    reduced = angle - TWO_PI * math.floor(angle / TWO_PI)  # [0, 2 pi)
    if reduced > TWO_PI / 2:
        reduced -= TWO_PI
    return float(reduced)


def test_two_pi_fraction_is_two_pi():
    digits = '6.28318530717958647692528676655900576839433879875021164194988918461563281257241'
    assert abs(TWO_PI - Fraction(digits)) < Fraction(1, 10**75)


@settings(max_examples=300, deadline=None)
@given(initial=st.floats(-math.pi, math.pi, exclude_min=True),
       velocity=st.floats(-1e4, 1e4), acceleration=st.floats(-1e3, 1e3),
       elapsed_ns=st.integers(0, 30 * 86400 * 10**9))
def test_angle_is_exact_after_any_run_time(initial, velocity, acceleration, elapsed_ns):
    timeline = CrankTimeline(initial, velocity, acceleration)
    timeline.start(5 * 10**9)
    angle, omega, alpha = timeline.at(5 * 10**9 + elapsed_ns)
    expected = exact_angle(initial, velocity, acceleration, elapsed_ns)
    # Both are correctly rounded reductions up to the final addition: a few ulps of pi.
    assert abs(math.remainder(angle - expected, 2 * math.pi)) <= 4e-16 * math.pi
    assert -math.pi < angle <= math.pi
    assert omega == pytest.approx(velocity + acceleration * elapsed_ns * 1e-9, rel=1e-15,
                                  abs=1e-12)
    assert alpha == acceleration


def test_one_hour_at_15_rad_per_second_and_a_fast_crank_for_a_day():
    timeline = CrankTimeline(0.0, 15.0, 0.0)
    timeline.start(0)
    hour = 3600 * 10**9
    assert timeline.at(hour)[0] == pytest.approx(exact_angle(0.0, 15.0, 0.0, hour), abs=1e-15)
    fast = CrankTimeline(0.3, 1e4, 1.0)
    fast.start(0)
    day = 86400 * 10**9
    assert fast.at(day)[0] == pytest.approx(exact_angle(0.3, 1e4, 1.0, day), abs=1e-15)
    # The naive float evaluation is already off by far more than 1e-9 rad there.
    naive = math.remainder(0.3 + 1e4 * 86400.0 + 0.5 * 86400.0**2, 2 * math.pi)
    assert abs(math.remainder(naive - exact_angle(0.3, 1e4, 1.0, day), 2 * math.pi)) > 1e-9


def test_not_started_and_initial_angle():
    timeline = CrankTimeline(7.0, 2.0, 0.0)
    assert not timeline.started and timeline.anchor_ns is None
    timeline.start(42)
    assert timeline.started and timeline.anchor_ns == 42
    assert timeline.at(42) == (7.0 - 2 * math.pi, 2.0, 0.0)


def test_reanchor_for_a_parameter_change_keeps_the_angle_continuous():
    timeline = CrankTimeline(0.1, 15.0, 2.0)
    timeline.start(0)
    change = 3 * 10**9
    before = timeline.at(change)
    timeline.reanchor(change, change, velocity=-4.0)
    after = timeline.at(change)
    assert after[0] == pytest.approx(before[0], abs=1e-15)
    assert after[1] == -4.0 and after[2] == 2.0
    # Only acceleration changes: the velocity reached carries over.
    timeline.reanchor(change, change, acceleration=0.0)
    assert timeline.at(change + 10**9)[1] == -4.0
    assert timeline.at(change + 10**9)[0] == pytest.approx(
        math.remainder(after[0] - 4.0, 2 * math.pi), abs=1e-14)


def test_reanchor_after_a_backward_jump_resumes_from_the_last_sample():
    timeline = CrankTimeline(0.0, 1.0, 0.0)
    timeline.start(100 * 10**9)
    last = 101 * 10**9
    reached = timeline.at(last)
    timeline.reanchor(5 * 10**9, last)
    assert timeline.anchor_ns == 5 * 10**9
    assert timeline.at(5 * 10**9) == reached
    assert timeline.at(6 * 10**9)[0] == pytest.approx(2.0, abs=1e-15)


def test_reanchor_before_start_only_sets_the_rates():
    timeline = CrankTimeline(0.5, 1.0, 0.0)
    timeline.reanchor(0, 0, velocity=3.0, acceleration=1.0)
    timeline.start(0)
    assert timeline.at(10**9) == pytest.approx((4.0 - 2 * math.pi, 4.0, 1.0), abs=1e-15)


# --- TickClock: the timer drives' clock policy ---------------------------------------------
def test_tick_clock_waits_for_sim_time_then_starts():
    timeline = CrankTimeline(0.5, 2.0, 0.0)
    ticks = TickClock(timeline, sim_time=True)
    assert ticks.advance(0) is None and not timeline.started  # no /clock yet
    assert ticks.advance(1_000) == 0 and timeline.anchor_ns == 1_000
    assert TickClock(CrankTimeline(0.5, 2.0, 0.0), sim_time=False).advance(0) == 0


def test_tick_clock_skips_a_repeated_time_and_re_anchors_a_jump_back():
    timeline = CrankTimeline(0.5, 2.0, 0.0)
    ticks = TickClock(timeline, sim_time=False)
    assert ticks.advance(10_000_000) == 0
    assert ticks.advance(30_000_000) == 0
    angle_before = timeline.at(30_000_000)[0]
    assert ticks.advance(30_000_000) is None  # paused clock: no duplicate stamp
    assert ticks.advance(5_000_000) == 25_000_000
    assert ticks.last_ns == 5_000_000
    assert timeline.at(5_000_000)[0] == angle_before  # the crank goes on from where it was
    assert timeline.at(15_000_000)[0] == pytest.approx(angle_before + 2.0 * 0.01, abs=1e-15)


def test_tick_clock_resume_carries_the_last_tick_over_a_pause():
    timeline = CrankTimeline(0.0, 1.0, 0.0)
    ticks = TickClock(timeline, sim_time=False)
    ticks.resume(50)  # never ticked: nothing to carry
    assert not timeline.started
    ticks.advance(1_000_000_000)
    angle = timeline.at(1_000_000_000)[0]
    ticks.resume(9_000_000_000)
    assert ticks.last_ns == 9_000_000_000
    assert timeline.at(9_000_000_000)[0] == angle
