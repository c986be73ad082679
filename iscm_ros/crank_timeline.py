"""
The crank angle as a function of clock time, without drift.

theta2(t) = theta2(t0) + omega2 (t - t0) + alpha2 (t - t0)^2 / 2 is evaluated
from an anchor (t0 in integer nanoseconds) on every call, never integrated
step by step, so the error does not grow with run time.  Re-anchoring keeps
the angle continuous across parameter changes and backward clock jumps.
ROS-free.
"""

from __future__ import annotations

from typing import Optional

from iscm_ros.kinematics import crank_motion, wrap_angle


class CrankTimeline:
    """Anchored constant-acceleration crank motion on an integer-ns clock."""

    def __init__(self, initial_angle: float, velocity: float, acceleration: float) -> None:
        self._angle = wrap_angle(initial_angle)
        self._velocity = velocity
        self._acceleration = acceleration
        self._anchor_ns: Optional[int] = None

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
        """Crank (angle [rad, unwrapped], velocity, acceleration) at ``now_ns``."""
        elapsed = (now_ns - self._anchor_ns) * 1e-9
        return crank_motion(self._angle, self._velocity, self._acceleration, elapsed)

    def reanchor(self, now_ns: int, at_ns: int,
                 velocity: Optional[float] = None,
                 acceleration: Optional[float] = None) -> None:
        """
        Move the anchor to ``now_ns`` carrying the state reached at ``at_ns``.

        ``at_ns == now_ns`` for a parameter change (continuous angle, new
        rates from now on); for a backward clock jump ``at_ns`` is the last
        sample's time, so the crank resumes from where it was.
        """
        if self._anchor_ns is not None:
            angle, current_velocity, _ = self.at(at_ns)
            self._angle = wrap_angle(angle)
            self._velocity = current_velocity
            self._anchor_ns = now_ns
        if velocity is not None:
            self._velocity = velocity
        if acceleration is not None:
            self._acceleration = acceleration
