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
The crank angle as a function of clock time, exact however long it runs.

theta2(t) = theta2(t0) + omega2 (t - t0) + alpha2 (t - t0)^2 / 2 is evaluated
from an anchor (t0 in integer nanoseconds) on every call, never integrated
step by step.  All three terms are summed, reduced modulo 2 pi and wrapped in
exact rational arithmetic (the float parameters are exact binary fractions, the
elapsed time an integer of nanoseconds, 2 pi a 320-bit fraction), so the only
error is the final rounding: a crank at 10^4 rad/s is still right to 1e-15 rad
after a day, where a float product would have lost 1e-8.
Re-anchoring keeps the angle continuous across parameter changes and backward
clock jumps.  ROS-free.
"""

from __future__ import annotations

from typing import Optional

from iscm_ros.kinematics.closed_form import wrap_angle

_PI_BITS = 320


def _arctan_inverse(x: int, one: int) -> int:
    """Return atan(1/x) scaled by ``one``, by its Taylor series in integers."""
    total = term = one // x
    x_squared = x * x
    n = 1
    while term:
        term //= x_squared
        n += 2
        total += -(term // n) if n % 4 == 3 else term // n
    return total


def _two_pi_fraction(bits: int = _PI_BITS) -> tuple[int, int]:
    """Return 2 pi as numerator / 2^bits (Machin: pi = 16 atan(1/5) - 4 atan(1/239))."""
    guard = 32
    one = 1 << (bits + guard)
    pi = 16 * _arctan_inverse(5, one) - 4 * _arctan_inverse(239, one)
    return (2 * pi) >> guard, 1 << bits


TWO_PI_NUMERATOR, TWO_PI_DENOMINATOR = _two_pi_fraction()
_NS_PER_S = 1_000_000_000


class CrankTimeline:
    """Anchored constant-acceleration crank motion on an integer-ns clock."""

    def __init__(self, initial_angle: float, velocity: float, acceleration: float) -> None:
        self._anchor_ns: Optional[int] = None
        self._set_motion(wrap_angle(initial_angle), velocity, acceleration)

    def _set_motion(self, angle: float, velocity: float, acceleration: float) -> None:
        self._angle = angle
        self._velocity = velocity
        self._acceleration = acceleration
        # theta0 = tn / td, omega2 = wn / wd and alpha2 = an / ad exactly (binary fractions);
        # theta0 + omega2 dt + alpha2 dt^2 / 2 over one denominator, dt = n / 10^9 s:
        #   (2 tn wd ad 10^18 + (2 wn ad 10^9 + an wd n) n td) / (2 td wd ad 10^18)
        tn, td = angle.as_integer_ratio()
        wn, wd = velocity.as_integer_ratio()
        an, ad = acceleration.as_integer_ratio()
        motion_denominator = 2 * wd * ad * _NS_PER_S * _NS_PER_S
        self._constant = tn * motion_denominator
        self._linear = 2 * wn * ad * _NS_PER_S * td
        self._quadratic = an * wd * td
        self._denominator = motion_denominator * td
        self._full_turn = self._denominator * TWO_PI_NUMERATOR

    @property
    def started(self) -> bool:
        """Return True once :meth:`start` has fixed t0."""
        return self._anchor_ns is not None

    @property
    def anchor_ns(self) -> Optional[int]:
        """Clock time t0 of the current anchor [ns], None before start."""
        return self._anchor_ns

    def start(self, now_ns: int) -> None:
        """Anchor theta2(t0) = the initial angle at clock time ``now_ns``."""
        self._anchor_ns = now_ns

    def at(self, now_ns: int) -> tuple[float, float, float]:
        """
        Crank (angle [rad], velocity, acceleration) at ``now_ns``.

        The angle is wrapped to (-pi, pi] and exact up to its final rounding.
        """
        elapsed_ns = now_ns - self._anchor_ns
        numerator = self._constant + (self._linear + self._quadratic * elapsed_ns) * elapsed_ns
        # numerator / denominator mod 2 pi (2 pi = TWO_PI_NUMERATOR / TWO_PI_DENOMINATOR),
        # wrapped to (-pi, pi] while still exact, then rounded once.
        turns = (numerator * TWO_PI_DENOMINATOR) % self._full_turn
        if 2 * turns > self._full_turn:
            turns -= self._full_turn
        return (turns / (self._denominator * TWO_PI_DENOMINATOR),
                self._velocity + self._acceleration * (elapsed_ns * 1e-9),
                self._acceleration)

    def reanchor(self, now_ns: int, at_ns: int,
                 velocity: Optional[float] = None,
                 acceleration: Optional[float] = None) -> None:
        """
        Move the anchor to ``now_ns`` carrying the state reached at ``at_ns``.

        ``at_ns == now_ns`` for a parameter change (continuous angle, new
        rates from now on); for a backward clock jump ``at_ns`` is the last
        sample's time, so the crank resumes from where it was.
        """
        new_velocity = self._velocity if velocity is None else velocity
        new_acceleration = self._acceleration if acceleration is None else acceleration
        angle = self._angle
        if self._anchor_ns is not None:
            angle, current_velocity, _ = self.at(at_ns)
            self._anchor_ns = now_ns
            if velocity is None:
                new_velocity = current_velocity
        self._set_motion(angle, new_velocity, new_acceleration)


class TickClock:
    """
    Steps a :class:`CrankTimeline` with a node clock, one timer tick at a time.

    What both timer-driven nodes do with the clock: anchor the timeline at the first tick
    (under sim time, once /clock has started: time 0 means none yet), publish nothing
    for a repeated time (a paused sim clock would repeat stamps), and re-anchor after a
    backward jump (a looping bag) so the motion continues from the last tick's state.
    """

    def __init__(self, timeline: CrankTimeline, sim_time: bool) -> None:
        self.timeline = timeline
        self.sim_time = sim_time
        #: The clock of the last tick that produced a sample [ns], None before the first.
        self.last_ns: Optional[int] = None

    def advance(self, now_ns: int) -> Optional[int]:
        """
        Take the clock ``now_ns`` of a tick: None for nothing to publish, else the jump back.

        The jump back is ``last_ns - now_ns`` [ns] when the clock went backwards (the
        timeline is re-anchored there), 0 otherwise.
        """
        timeline, last_ns = self.timeline, self.last_ns
        jumped_back_ns = 0
        if not timeline.started:
            if self.sim_time and now_ns == 0:
                return None
            timeline.start(now_ns)
        elif now_ns <= last_ns:
            if now_ns == last_ns:
                return None
            jumped_back_ns = last_ns - now_ns
            timeline.reanchor(now_ns, last_ns)
        self.last_ns = now_ns
        return jumped_back_ns

    def resume(self, now_ns: int) -> None:
        """After a pause (an inactive managed node): go on at ``now_ns`` from the last tick."""
        if self.timeline.started and self.last_ns is not None:
            self.timeline.reanchor(now_ns, self.last_ns)
            self.last_ns = now_ns
