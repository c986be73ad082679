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
The quarter car as a real-time plant: fixed steps on a time grid, a force per step.

:class:`RidePlant` holds a :class:`~iscm_ros.ride.simulate.RideState` on the grid
t_k = k ``step`` and advances it one step at a time to the time it is asked for, with the
strut force the caller gives for each step (held over it, as an actuator's command
is).  A step is one classical Runge-Kutta step (RK4, four right-hand sides) of the
contact branch the step starts in when nothing switches inside it; when the tyre force
changes sign over the step (lift-off or landing), the arm leaves the travel range, or
the road has a breakpoint inside (a step's jump, a bump's ends), the step is redone by
:meth:`RideIntegrator.advance <iscm_ros.ride.simulate.RideIntegrator.advance>`, which
locates the event inside the step and restarts there: no step straddles a switch of
the equations, so the fixed step stays exact across lift-off.  The road is any
:class:`~iscm_ros.ride.road.Road` of the plant's time (t = 0 at the plant's start),
evaluated at the stages, not sampled and held.

Leaving the travel range raises nothing: the plant keeps its last valid state,
stops, and says why in :attr:`RidePlant.failure` (one line, the library's).
:meth:`RidePlant.set_model` (a spring, damper or tyre change) and
:meth:`RidePlant.set_road` apply from the next step; the state does not move.  ROS-free.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple, Optional

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.fused import FusedRhs
from iscm_ros.ride.params import RideError
from iscm_ros.ride.road import Road
from iscm_ros.ride.simulate import CONTACT_SLACK, initial_state, RideIntegrator, RideState

#: A request this close below a grid time [s] still reaches it (clock rounding).
GRID_SLACK = 1.0e-9


class PlantOutput(NamedTuple):
    """The outputs at one grid time (SI; forces positive extending / up)."""

    time: float
    body_heave: float
    body_velocity: float
    body_acceleration: float
    arm_angle: float
    arm_rate: float
    road_height: float
    tyre_force: float
    strut_force: float
    """spring + damper + the applied actuator force."""
    applied_force: float
    contact: bool


class RidePlant:
    """
    A :class:`QuarterCar` stepped on a fixed grid, from rest on ``road`` at ``force``.

    Attributes
    ----------
    state:
        The last valid :class:`RideState` (on the grid).
    failure:
        None while running; the one-line reason once the wheel has left the travel range.
    exact_steps:
        Steps redone by the event-locating integrator (lift-off, landing, breakpoints).

    """

    def __init__(self, model: QuarterCar, road: Road, step: float,
                 force: float = 0.0) -> None:
        if not (math.isfinite(step) and step > 0.0):
            raise RideError(f'ride.step = {step!r} s: must be > 0.0')
        self.model, self.road, self.step = model, road, step
        self._integrator = RideIntegrator(model)
        self._rhs = FusedRhs(model)
        # The right-hand side at the current state under the last applied force (the
        # output, and the next step's first stage when the force stays): (force, values).
        self._at_state: Optional[tuple[float, tuple[float, ...], float]] = None
        self.steps = 0
        self.state = initial_state(model, road, 0.0, force)
        self.applied_force = force
        self.failure: Optional[str] = None
        self.exact_steps = 0

    def set_model(self, model: QuarterCar) -> None:
        """Use ``model`` from the next step on (same corner and masses); the state stays."""
        self.model = model
        self._integrator = RideIntegrator(model)
        self._rhs = FusedRhs(model)
        self._at_state = None

    def set_road(self, road: Road) -> None:
        """Use ``road`` from the next step on (the same plant time)."""
        self.road = road
        self._at_state = None

    def strut_velocity(self, state: RideState) -> float:
        """Return dL/dt [m/s] of ``state`` (positive extending)."""
        return self._rhs.strut_rate(state.arm_angle) * state.arm_rate

    def steps_due(self, time: float) -> int:
        """Return how many steps reach the last grid time at or before ``time`` [s]."""
        if self.failure is not None:
            return 0
        return max(0, int(math.floor((time + GRID_SLACK) / self.step)) - self.steps)

    def advance_to(self, time: float, force: Callable[[RideState], float]) -> int:
        """
        Step up to the last grid time at or before ``time`` [s]; return the steps taken.

        ``force(state)`` gives the actuator force [N] held over the step that starts at
        ``state``.  Stops (and sets :attr:`failure`) when the wheel leaves the travel range.
        """
        due = self.steps_due(time)
        for _ in range(due):
            applied = force(self.state)
            end = (self.steps + 1) * self.step
            try:
                self.state = self._step(self.state, end, applied)
            except RideError as error:
                self.failure = str(error)
                return 0
            self.steps += 1
            self.applied_force = applied
        return due

    def output(self) -> PlantOutput:
        """Return the outputs at the current state (the force applied over the last step)."""
        state, road, force = self.state, self.road, self.applied_force
        t = state.time
        cached = self._at_state
        if cached is not None and cached[0] == force:
            values, r = cached[1], cached[2]
        else:
            r = road.height(t)
            values = self._rhs.evaluate(state.arm_angle, state.body_heave, state.body_velocity,
                                        state.arm_rate, r, road.rate(t), force, None)
        acceleration, _, tyre, unclipped, strut = values
        # In the branch the state is in, the tyre force is the clipped one (>= 0 in contact,
        # 0 off the road), as the library's outputs have it.
        return PlantOutput(t, state.body_heave, state.body_velocity, acceleration,
                           state.arm_angle, state.arm_rate, r, max(tyre, 0.0), strut, force,
                           state.contact)

    # --- one step -------------------------------------------------------------------------
    def _step(self, state: RideState, end: float, force: float) -> RideState:
        road, rhs = self.road, self._rhs
        cached = self._at_state
        self._at_state = None
        if any(state.time < b < end for b in road.breakpoints):
            return self._exact(state, end, force)
        first = cached[1][:2] if cached is not None and cached[0] == force else None
        y = rk4(rhs, road, state, end - state.time, force, first)
        low, high = self.model.corner.lower_arm_angle_range
        if not (math.isfinite(y[0]) and low < y[1] < high):
            return self._exact(state, end, force)
        r1 = y[4]
        values = rhs.evaluate(y[1], y[0], y[2], y[3], r1, y[5], force, state.contact)
        unclipped = values[3]
        slack = CONTACT_SLACK * self.model.static_tyre_force
        if (unclipped < -slack) if state.contact else (unclipped > slack):
            return self._exact(state, end, force)
        if not state.contact or unclipped >= 0.0:  # the branch's values are the outputs'
            self._at_state = (force, values, r1)
        return RideState(end, y[0], y[1], y[2], y[3], state.contact)

    def _exact(self, state: RideState, end: float, force: float) -> RideState:
        self.exact_steps += 1
        return self._integrator.advance(state, end, self.road, force)[0]


def rk4(accelerations: Callable[..., tuple[float, float]], road: Road, state: RideState,
        dt: float, force: float, first: Optional[tuple[float, float]] = None
        ) -> tuple[float, float, float, float, float, float]:
    """
    One RK4 step of ``dt`` [s] in ``state``'s contact branch.

    Return (h, theta, h', theta') at the end and the road's height and rate there.

    ``accelerations(theta, h, h', theta', r, r', force, contact)`` is the right-hand side
    (:class:`~iscm_ros.ride.fused.FusedRhs` or ``QuarterCar.accelerations``); ``first``, when
    known, its value at ``state`` (the first stage).
    """
    height, rate = road.height, road.rate
    contact = state.contact
    t0 = state.time
    h, a, hv, av = state.body_heave, state.arm_angle, state.body_velocity, state.arm_rate
    half = 0.5 * dt
    tm, t1 = t0 + half, t0 + dt
    rm, r1, qm, q1 = height(tm), height(t1), rate(tm), rate(t1)
    k1h, k1a = first if first is not None else accelerations(
        a, h, hv, av, height(t0), rate(t0), force, contact)
    h2, a2, hv2, av2 = h + half * hv, a + half * av, hv + half * k1h, av + half * k1a
    k2h, k2a = accelerations(a2, h2, hv2, av2, rm, qm, force, contact)
    h3, a3, hv3, av3 = h + half * hv2, a + half * av2, hv + half * k2h, av + half * k2a
    k3h, k3a = accelerations(a3, h3, hv3, av3, rm, qm, force, contact)
    h4, a4, hv4, av4 = h + dt * hv3, a + dt * av3, hv + dt * k3h, av + dt * k3a
    k4h, k4a = accelerations(a4, h4, hv4, av4, r1, q1, force, contact)
    sixth = dt / 6.0
    return (h + sixth * (hv + 2.0 * hv2 + 2.0 * hv3 + hv4),
            a + sixth * (av + 2.0 * av2 + 2.0 * av3 + av4),
            hv + sixth * (k1h + 2.0 * k2h + 2.0 * k3h + k4h),
            av + sixth * (k1a + 2.0 * k2a + 2.0 * k3a + k4a), r1, q1)
