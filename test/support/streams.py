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
Checks of received streams that a busy machine cannot fail (no ROS import).

A listener on a loaded host may lose the odd message or get it late; the node's timer may
tick late.  None of that is a bug, so these checks assert what the node guarantees --
every value received is right, in order, the stamps on the node's period -- and allow
exactly the messages the listener is seen to have lost, never a fixed share.
"""

from __future__ import annotations

import statistics
from typing import Optional, Sequence

#: How far past the last match the next value of a stream may match: the ticks the
#: listener lost of either stream in between (a wrong value matches nowhere near).
MAX_SKIP = 20


def lost_ticks(stamps_ns: Sequence[int], period_ns: float) -> int:
    """
    Count the ticks missing between received stamps of a stream on a ``period_ns`` timer.

    A gap of k periods between two received stamps hides k - 1 ticks (rounded: a tick
    that came late is not lost).
    """
    return sum(max(0, round((later - earlier) / period_ns) - 1)
               for earlier, later in zip(stamps_ns, stamps_ns[1:]))


def median_period(stamps_ns: Sequence[int]) -> float:
    """Return the median interval between consecutive stamps [s] (lost and late ticks aside)."""
    return statistics.median(later - earlier
                             for earlier, later in zip(stamps_ns, stamps_ns[1:])) * 1e-9


def one_period_intervals(stamps_ns: Sequence[int], nominal_ns: float) -> list[int]:
    """
    Return the intervals [ns] between received stamps that span one ``nominal_ns`` period.

    A timer on a period grid that runs late skips the ticks it missed (the phase is kept),
    and a listener may lose the odd message: an interval of k periods then hides k - 1
    ticks.  An interval is one period when ``round(interval / nominal_ns) <= 1``.
    """
    intervals = [later - earlier for earlier, later in zip(stamps_ns, stamps_ns[1:])]
    return [interval for interval in intervals if round(interval / nominal_ns) <= 1]


def assert_period(stamps_ns: Sequence[int], period_s: float, rel: float = 0.1,
                  share: float = 0.1) -> None:
    """
    Assert that ``stamps_ns`` tick every ``period_s``: the median one-period interval.

    A tick is late, never early, by however long a loaded host makes it; a late tick
    lengthens the interval before it as much as it shortens the one after, so the median
    of the one-period intervals is the period within ``rel`` (10 %: 1 ms at 100 Hz; the
    intervals of a tick late by over half a period count as two, so a loaded host biases
    the median low by a few %) -- a timer at another period is off by more, or (at a
    multiple) has no one-period interval at all.  At least ``share`` of the intervals must
    be one period.  The exact period is proven on a stepped /clock (test_sim_*).
    """
    intervals = len(stamps_ns) - 1
    singles = one_period_intervals(stamps_ns, period_s * 1e9)
    assert len(singles) >= share * intervals, (
        f'{len(singles)} of {intervals} intervals are one period of {period_s * 1e3} ms')
    median = statistics.median(singles) * 1e-9
    assert abs(median - period_s) <= rel * period_s, (
        f'one-period intervals {median * 1e3:.4f} ms (median of {len(singles)}), not '
        f'{period_s * 1e3} ms')


def match_in_order(series: Sequence[float], values: Sequence[float], tolerance: float = 0.0,
                   rel: float = 0.0, max_skip: int = MAX_SKIP) -> list[Optional[int]]:
    """
    Return, for each value, the index of the ``series`` entry it equals (None: no entry).

    The first match may be anywhere; each later one is searched from the entry after the
    previous match, at most ``max_skip`` entries on.  Equal means within ``tolerance``
    plus ``rel`` times the entry's magnitude.
    """
    indices: list[Optional[int]] = []
    start: Optional[int] = None
    for value in values:
        window = range(len(series)) if start is None \
            else range(start, min(len(series), start + max_skip + 1))
        found = next((i for i in window
                      if abs(series[i] - value) <= tolerance + rel * abs(series[i])), None)
        indices.append(found)
        if found is not None:
            start = found + 1
    return indices


def assert_in_order(series: Sequence[float], values: Sequence[float], allowed: int,
                    minimum: int, tolerance: float = 0.0, rel: float = 0.0,
                    label: str = '') -> int:
    """
    Assert that ``values`` are entries of ``series`` in order, all but ``allowed``.

    ``allowed`` is what the listener is seen to have lost of ``series`` (lost_ticks).
    At either end up to MAX_SKIP values more may match nothing: the two streams were not
    cut at the same tick (messages in flight when the listener cleared them).
    ``minimum`` matches must be found.  Returns the number matched.
    """
    indices = match_in_order(series, values, tolerance, rel)
    matched = [index for index in indices if index is not None]
    first = next((k for k, index in enumerate(indices) if index is not None), len(indices))
    last = max((k for k, index in enumerate(indices) if index is not None), default=-1)
    inner_misses = sum(index is None for index in indices[first:last + 1])
    assert len(matched) >= minimum, (label, len(matched), minimum, len(values))
    assert first <= MAX_SKIP + allowed and len(values) - 1 - last <= MAX_SKIP + allowed, (
        f'{label}: {first} values before the first match, {len(values) - 1 - last} after '
        f'the last (of {len(values)})')
    assert inner_misses <= allowed, (
        f'{label}: {inner_misses} values between the first and the last match equal no '
        f'entry in order; the listener lost only {allowed}')
    return len(matched)
