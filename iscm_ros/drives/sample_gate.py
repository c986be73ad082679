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
The gate of a driven joint: accept or refuse each incoming sample, with a reason code.

A sample is one JointState-like message: header stamp [ns], ``name``, ``position``,
``velocity`` (empty = no velocity).  It is refused, in this order of checks, when

==================  ============================================================
reason              condition
==================  ============================================================
``wrong_length``    ``position`` not as long as ``name``, or ``velocity`` neither
                    empty nor as long as ``name`` (JointState's rule)
``joint_missing``   ``drive.joint`` not in ``name``
``not_finite``      the joint's position or velocity is NaN or inf
``duplicate``       stamp equal to the last accepted one
``out_of_order``    stamp older than the last accepted one
``out_of_range``    position outside the caller's [lower, upper] (the coupler's
                    [min, max] length, the wheel-travel limits, ...)
``too_fast``        |position - last accepted| / (stamp - last stamp) > ``max_rate``
                    (``drive.max_rate``, joint units per second); a true step is
                    accepted at the latest |step| / max_rate after the last sample
==================  ============================================================

A revolute joint that turns fully is given ``period`` = 2 pi: its jump is measured the
short way round and the accepted position is unwrapped (continuous) for the estimator.
The gate counts refusals per reason for the diagnostics; :class:`WarningThrottle` keeps
the WARN log to one line per period.  Pure (the caller passes every clock value); ROS-free.
"""

from __future__ import annotations

from enum import Enum
import math
from typing import NamedTuple, Optional, Sequence


class Refusal(str, Enum):
    """Why a sample was refused; the value is the diagnostics key."""

    WRONG_LENGTH = 'wrong_length'
    JOINT_MISSING = 'joint_missing'
    NOT_FINITE = 'not_finite'
    DUPLICATE = 'duplicate'
    OUT_OF_ORDER = 'out_of_order'
    OUT_OF_RANGE = 'out_of_range'
    TOO_FAST = 'too_fast'


class Sample(NamedTuple):
    """An accepted sample of the driven joint."""

    stamp_ns: int
    """Header stamp [ns]."""
    position: float
    """Position [rad or m]; unwrapped (continuous) when the gate has a period."""
    velocity: Optional[float]
    """The message's velocity [rad/s or m/s], None when it carries none."""


class Verdict(NamedTuple):
    """What the gate decided: the sample, or the reason and a one-line detail."""

    sample: Optional[Sample]
    refusal: Optional[Refusal]
    detail: str


def _refused(refusal: Refusal, detail: str) -> Verdict:
    return Verdict(None, refusal, f'{refusal.value}: {detail}')


class SampleGate:
    """
    Accepts the samples of one joint; counts the refused ones per :class:`Refusal`.

    ``lower`` <= position <= ``upper`` (either may be infinite), ``max_rate`` > 0 in
    joint units per second, ``period`` for a joint whose positions wrap (2 pi).
    """

    def __init__(self, joint: str, lower: float, upper: float, max_rate: float,
                 period: Optional[float] = None) -> None:
        self.joint = joint
        self.lower = lower
        self.upper = upper
        self.max_rate = max_rate
        self.period = period
        self.last: Optional[Sample] = None
        self.accepted = 0
        self.refused = {reason: 0 for reason in Refusal}

    def offer(self, stamp_ns: int, names: Sequence[str], positions: Sequence[float],
              velocities: Sequence[float] = ()) -> Verdict:
        """Judge one message; on acceptance it becomes the last accepted sample."""
        verdict = self._judge(stamp_ns, names, positions, velocities)
        if verdict.sample is None:
            self.refused[verdict.refusal] += 1
        else:
            self.accepted += 1
            self.last = verdict.sample
        return verdict

    def _judge(self, stamp_ns: int, names: Sequence[str], positions: Sequence[float],
               velocities: Sequence[float]) -> Verdict:
        count = len(names)
        if len(positions) != count or len(velocities) not in (0, count):
            return _refused(Refusal.WRONG_LENGTH,
                            f'{count} names, {len(positions)} positions, '
                            f'{len(velocities)} velocities')
        try:
            index = names.index(self.joint)
        except ValueError:
            return _refused(Refusal.JOINT_MISSING, f'no joint {self.joint!r} in {list(names)!r}')
        position = float(positions[index])
        velocity = float(velocities[index]) if velocities else None
        if not math.isfinite(position) or (velocity is not None and not math.isfinite(velocity)):
            return _refused(Refusal.NOT_FINITE,
                            f'{self.joint} position {position!r}, velocity {velocity!r}')
        last = self.last
        if last is not None and stamp_ns <= last.stamp_ns:
            reason = Refusal.DUPLICATE if stamp_ns == last.stamp_ns else Refusal.OUT_OF_ORDER
            return _refused(reason, f'stamp {stamp_ns} ns, last accepted {last.stamp_ns} ns')
        if not self.lower <= position <= self.upper:
            return _refused(Refusal.OUT_OF_RANGE, f'{self.joint} = {position!r} outside '
                            f'[{self.lower!r}, {self.upper!r}]')
        if last is None:
            return Verdict(Sample(stamp_ns, position, velocity), None, '')
        step = position - last.position
        if self.period is not None:
            step = math.remainder(step, self.period)
        rate = abs(step) / ((stamp_ns - last.stamp_ns) * 1e-9)
        if rate > self.max_rate:
            return _refused(Refusal.TOO_FAST, f'{self.joint} moved {step!r} in '
                            f'{stamp_ns - last.stamp_ns} ns: {rate:.6g} /s > drive.max_rate '
                            f'= {self.max_rate!r} /s')
        continuous = last.position + step if self.period is not None else position
        return Verdict(Sample(stamp_ns, continuous, velocity), None, '')


class WarningThrottle:
    """
    At most one WARN line per ``period_ns``; says how many were held back meanwhile.

    Pure: the caller passes its clock (steady time is best).
    """

    def __init__(self, period_ns: int) -> None:
        self.period_ns = period_ns
        self._last_ns: Optional[int] = None
        self._suppressed = 0

    def due(self, now_ns: int) -> Optional[int]:
        """Return None to stay silent, else the number of warnings suppressed since the last."""
        if self._last_ns is not None and now_ns - self._last_ns < self.period_ns:
            self._suppressed += 1
            return None
        suppressed, self._suppressed, self._last_ns = self._suppressed, 0, now_ns
        return suppressed
