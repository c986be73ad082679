"""
The crank angle as a function of clock time, exact however long it runs.

theta2(t) = theta2(t0) + omega2 (t - t0) + alpha2 (t - t0)^2 / 2 is evaluated
from an anchor (t0 in integer nanoseconds) on every call, never integrated
step by step.  The two motion terms are summed and reduced modulo 2 pi in
exact rational arithmetic (the float parameters are exact binary fractions,
the elapsed time an integer of nanoseconds, 2 pi a 320-bit fraction), so the
only errors are the last two roundings (the reduced phase, then theta2(t0) +
phase): a crank at 10^4 rad/s is still right to 1e-15 rad after a day, where a
float product would have lost 1e-8.
Re-anchoring keeps the angle continuous across parameter changes and backward
clock jumps.  ROS-free.
"""

from __future__ import annotations

from typing import Optional

from iscm_ros.kinematics import wrap_angle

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
        self._angle = wrap_angle(initial_angle)
        self._anchor_ns: Optional[int] = None
        self._set_rates(velocity, acceleration)

    def _set_rates(self, velocity: float, acceleration: float) -> None:
        self._velocity = velocity
        self._acceleration = acceleration
        # omega2 = wn / wd and alpha2 = an / ad exactly (binary fractions); the motion term
        # omega2 dt + alpha2 dt^2 / 2 over a common denominator, dt = n / 10^9 s:
        #   (2 wn ad 10^9 n + an wd n^2) / (2 wd ad 10^18)
        wn, wd = velocity.as_integer_ratio()
        an, ad = acceleration.as_integer_ratio()
        self._linear = 2 * wn * ad * _NS_PER_S
        self._quadratic = an * wd
        self._denominator = 2 * wd * ad * _NS_PER_S * _NS_PER_S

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
        numerator = (self._linear + self._quadratic * elapsed_ns) * elapsed_ns
        # numerator / denominator mod 2 pi, with 2 pi = TWO_PI_NUMERATOR / TWO_PI_DENOMINATOR.
        phase = ((numerator * TWO_PI_DENOMINATOR) % (self._denominator * TWO_PI_NUMERATOR)
                 / (self._denominator * TWO_PI_DENOMINATOR))
        return (wrap_angle(self._angle + phase),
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
        if self._anchor_ns is not None:
            self._angle, current_velocity, _ = self.at(at_ns)
            self._anchor_ns = now_ns
            if velocity is None:
                new_velocity = current_velocity
        self._set_rates(new_velocity, new_acceleration)
