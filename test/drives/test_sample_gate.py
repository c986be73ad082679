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

"""Tests of the drive's sample gate: every refuse class, counts, wrapping, the WARN throttle."""

import math

from hypothesis import given, settings, strategies as st
from iscm_ros.drives import Refusal, Sample, SampleGate, WarningThrottle
import pytest

MS = 1_000_000  # ns
NAMES = ['other_joint', 'coupler_joint']


def coupler_gate():
    """Return a coupler gate: L3 within [0.02, 0.04] m, at most 1 m/s."""
    return SampleGate('coupler_joint', 0.02, 0.04, max_rate=1.0)


def primed(gate, stamp_ns=10 * MS, position=0.03):
    """``gate`` after one accepted sample."""
    assert gate.offer(stamp_ns, NAMES, [0.0, position]).sample is not None
    return gate


def test_a_good_sample_is_accepted_with_its_velocity():
    gate = coupler_gate()
    verdict = gate.offer(5 * MS, NAMES, [9.0, 0.03], [7.0, 0.25])
    assert verdict == (Sample(5 * MS, 0.03, 0.25), None, '')
    assert gate.offer(6 * MS, NAMES, [9.0, 0.0305]).sample == Sample(6 * MS, 0.0305, None)
    assert gate.accepted == 2 and gate.last == Sample(6 * MS, 0.0305, None)
    assert set(gate.refused.values()) == {0}


@pytest.mark.parametrize('reason, names, positions, velocities', [
    (Refusal.WRONG_LENGTH, NAMES, [0.03], ()),
    (Refusal.WRONG_LENGTH, NAMES, [], ()),
    (Refusal.WRONG_LENGTH, NAMES, [0.0, 0.03], [0.1]),
    (Refusal.WRONG_LENGTH, NAMES, [0.0, 0.03], [0.1, 0.2, 0.3]),
    (Refusal.JOINT_MISSING, ['crank_joint'], [0.03], ()),
    (Refusal.JOINT_MISSING, [], [], ()),
    (Refusal.NOT_FINITE, NAMES, [0.0, math.nan], ()),
    (Refusal.NOT_FINITE, NAMES, [0.0, math.inf], ()),
    (Refusal.NOT_FINITE, NAMES, [0.0, 0.03], [0.0, -math.inf]),
    (Refusal.NOT_FINITE, NAMES, [0.0, 0.03], [0.0, math.nan]),
    (Refusal.OUT_OF_RANGE, NAMES, [0.0, 0.0199], ()),
    (Refusal.OUT_OF_RANGE, NAMES, [0.0, 0.0401], ()),
])
def test_each_malformed_sample_is_refused_and_counted(reason, names, positions, velocities):
    gate = primed(coupler_gate())
    verdict = gate.offer(20 * MS, names, positions, velocities)
    assert verdict.sample is None and verdict.refusal is reason
    assert verdict.detail.startswith(f'{reason.value}: ')
    assert gate.refused[reason] == 1 and sum(gate.refused.values()) == 1
    assert gate.last == Sample(10 * MS, 0.03, None) and gate.accepted == 1


def test_other_joints_may_be_anything():
    verdict = coupler_gate().offer(1, NAMES, [math.nan, 0.03], [math.inf, 0.0])
    assert verdict.sample == Sample(1, 0.03, 0.0)


@pytest.mark.parametrize('stamp_ns, reason', [
    (10 * MS, Refusal.DUPLICATE), (10 * MS - 1, Refusal.OUT_OF_ORDER),
    (0, Refusal.OUT_OF_ORDER)])
def test_a_stamp_not_after_the_last_accepted_is_refused(stamp_ns, reason):
    gate = primed(coupler_gate())
    assert gate.offer(stamp_ns, NAMES, [0.0, 0.03]).refusal is reason
    assert gate.refused[reason] == 1
    assert gate.offer(10 * MS + 1, NAMES, [0.0, 0.03]).sample is not None


def test_order_is_judged_against_the_last_accepted_not_the_last_refused():
    gate = primed(coupler_gate())
    assert gate.offer(30 * MS, NAMES, [0.0, math.nan]).refusal is Refusal.NOT_FINITE
    assert gate.offer(20 * MS, NAMES, [0.0, 0.03]).sample is not None


def test_a_jump_faster_than_max_rate_is_refused():
    gate = primed(coupler_gate())
    # 1 m/s over 1 ms is 1 mm: just below passes, just above is refused.
    verdict = gate.offer(11 * MS, NAMES, [0.0, 0.03 + 1.001e-3])
    assert verdict.refusal is Refusal.TOO_FAST and 'drive.max_rate = 1.0 /s' in verdict.detail
    assert gate.offer(11 * MS, NAMES, [0.0, 0.03 + 0.999e-3]).sample is not None


def test_a_true_step_is_accepted_once_max_rate_allows_it():
    gate = primed(coupler_gate())
    step = 0.0049  # m: at 1 m/s allowed after 4.9 ms
    refused = [stamp for stamp in range(11 * MS, 20 * MS, MS)
               if gate.offer(stamp, NAMES, [0.0, 0.03 + step]).sample is None]
    assert refused == list(range(11 * MS, 15 * MS, MS))
    assert gate.refused[Refusal.TOO_FAST] == 4 and gate.accepted == 1 + 5


def test_a_wrapping_joint_jumps_the_short_way_and_stays_continuous():
    gate = SampleGate('crank_joint', -math.inf, math.inf, max_rate=1000.0, period=2 * math.pi)
    positions = [3.1, -3.1, -2.9, 3.0]  # across +-pi twice, 0.08..0.38 rad per ms
    samples = [gate.offer((k + 1) * MS, ['crank_joint'], [x]).sample for k, x in
               enumerate(positions)]
    assert all(samples)
    continuous = [sample.position for sample in samples]
    assert continuous == pytest.approx([3.1, 2 * math.pi - 3.1, 2 * math.pi - 2.9, 3.0],
                                       abs=1e-12)
    # Without the period the same input is a 6.2 rad jump.
    flat = SampleGate('crank_joint', -math.inf, math.inf, max_rate=1000.0)
    flat.offer(MS, ['crank_joint'], [3.1])
    assert flat.offer(2 * MS, ['crank_joint'], [-3.1]).refusal is Refusal.TOO_FAST


@settings(deadline=None)  # correctness, not timing: the machine is shared
@given(st.lists(st.tuples(st.integers(-5, 20), st.floats(allow_nan=True, allow_infinity=True),
                          st.booleans()), max_size=40))
def test_accepted_samples_are_finite_in_range_ordered_and_slow(offers):
    gate = coupler_gate()
    stamp = 0
    accepted = []
    for step, position, with_velocity in offers:
        stamp += step * MS
        verdict = gate.offer(stamp, NAMES, [0.0, position], [0.0, 0.1] if with_velocity else [])
        assert (verdict.sample is None) != (verdict.refusal is None)
        if verdict.sample is not None:
            accepted.append(verdict.sample)
    assert gate.accepted == len(accepted)
    assert gate.accepted + sum(gate.refused.values()) == len(offers)
    for sample in accepted:
        assert 0.02 <= sample.position <= 0.04
    for before, after in zip(accepted, accepted[1:]):
        assert after.stamp_ns > before.stamp_ns
        rate = abs(after.position - before.position) / ((after.stamp_ns - before.stamp_ns) * 1e-9)
        assert rate <= 1.0


def test_the_throttle_logs_once_per_period_and_counts_the_rest():
    throttle = WarningThrottle(period_ns=1000 * MS)
    answers = [throttle.due(t * MS) for t in (0, 1, 2, 999, 1000, 1500, 2600, 2601)]
    assert answers == [0, None, None, None, 3, None, 1, None]
