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
Time integration of the quarter car with scipy's solvers (LSODA by default).

State y = (h, theta, h', theta') and a contact flag.  In contact the tyre force is the
unclipped F_t0 + k_t (r - dz_P) + c_t (r' - z_P') (a smooth right-hand side); off the
road it is 0.  Each run of the solver stops at the first located event -- the tyre
force crossing 0 downwards (lift-off) or, off the road, upwards (landing) -- and
restarts from the event state with the flag switched, so no step straddles the switch.
It also stops at the road's breakpoints (a step's jump, a bump's ends) and at the
travel limits, where the run ends with :class:`~iscm_ros.ride.params.RideError` naming
the time and the travel.  Outputs at given times come from the solver's dense output.
The damper's bump/rebound switch (dL/dt = 0) is continuous in force and is left to the
step-size control.

The solver class (:data:`SOLVERS`) is driven step by step here rather than through
:func:`scipy.integrate.solve_ivp`: its per-step event and ``t_eval`` bookkeeping is
Python, and dropping it saved 20 % of the CPU for RK45 and 7 % for LSODA on a 10 s ISO
road (measured, docs/ride.md), for the same steps.  The defaults
(LSODA, rtol 1e-7, atol 1e-9 m / 1e-8 rad / 1e-7 m/s / 1e-6 rad/s) were chosen by
measurement against the independent Newton-Euler solution (test/ride): the cheapest
setting within 1e-6 m and 1e-5 F_t0 over the 10 s ISO road and the lift-off bump
(RK45 needs rtol 1e-8 and 1.6x the CPU, DOP853 more).  ROS-free.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple, Optional, Sequence

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.fused import right_hand_side, tyre_function
from iscm_ros.ride.params import RideError
from iscm_ros.ride.road import ConstantRoad, Road
from iscm_ros.ride.static import static_equilibrium
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import BDF, DOP853, LSODA, Radau, RK23, RK45
from scipy.optimize import brentq

Array = NDArray[np.float64]
#: Default relative tolerance of the solver, and absolute ones per state component
#: (h [m], theta [rad], h' [m/s], theta' [rad/s]).
DEFAULT_RTOL = 1.0e-7
DEFAULT_ATOL = (1.0e-9, 1.0e-8, 1.0e-7, 1.0e-6)
DEFAULT_METHOD = 'LSODA'
#: |tyre force| below this fraction of F_t0 at a restart keeps the flag it had.
CONTACT_SLACK = 1.0e-9
#: scipy solver classes by ``method`` name (explicit ones and LSODA; the problem is not stiff).
SOLVERS = {'RK23': RK23, 'RK45': RK45, 'DOP853': DOP853, 'LSODA': LSODA, 'Radau': Radau,
           'BDF': BDF}
#: Absolute time tolerance of a located event [s], and the double's rounding.
EVENT_XTOL = 1.0e-13
EPS = 2.220446049250313e-16
#: CSV columns and :class:`RideHistory` fields, in order.
HISTORY_FIELDS = ('time', 'road_height', 'body_heave', 'body_velocity', 'body_acceleration',
                  'wheel_travel', 'strut_length', 'strut_velocity', 'strut_force',
                  'spring_force', 'damper_force', 'tyre_force', 'camber_angle', 'half_track')


class RideState(NamedTuple):
    """The quarter car at one time (SI): heave, arm angle, their rates, tyre contact."""

    time: float
    body_heave: float
    arm_angle: float
    """The corner's lower_arm_angle (relative to the body) [rad]."""
    body_velocity: float
    arm_rate: float
    contact: bool

    @property
    def vector(self) -> list[float]:
        """(h, theta, h', theta'): the solver's state."""
        return [self.body_heave, self.arm_angle, self.body_velocity, self.arm_rate]


class RideHistory(NamedTuple):
    """Outputs at the sample times, one array each (:data:`HISTORY_FIELDS`, SI)."""

    time: Array
    road_height: Array
    body_heave: Array
    body_velocity: Array
    body_acceleration: Array
    wheel_travel: Array
    strut_length: Array
    strut_velocity: Array
    strut_force: Array
    spring_force: Array
    damper_force: Array
    tyre_force: Array
    camber_angle: Array
    half_track: Array


def initial_state(model: QuarterCar, road: Road, time: float = 0.0,
                  force: float = 0.0) -> RideState:
    """Return the car at rest in its static equilibrium on the road height at ``time``."""
    rest = static_equilibrium(model, road.height(time), force)
    return RideState(time, rest.body_heave, rest.arm_angle, 0.0, 0.0, True)


class RideIntegrator:
    """
    Advances a :class:`RideState` to a later time under a road and a strut force.

    The external strut ``force`` [N, positive extending] is held constant over each
    :meth:`advance`; the road is any :class:`~iscm_ros.ride.road.Road`
    (:meth:`step` holds a height and rate over the step, as a node with sampled inputs
    does).  Lift-off, landing and the road's breakpoints inside the interval are
    located exactly; leaving the travel range raises :class:`RideError`.
    """

    def __init__(self, model: QuarterCar, rtol: float = DEFAULT_RTOL,
                 atol: Sequence[float] = DEFAULT_ATOL, method: str = DEFAULT_METHOD,
                 max_step: float = math.inf) -> None:
        if method not in SOLVERS:
            raise RideError(f'method = {method!r}: must be one of {", ".join(SOLVERS)}')
        self.model = model
        self.rtol, self.atol, self.method, self.max_step = rtol, list(atol), method, max_step
        self.segments = 0
        """Solver runs so far (one per event and breakpoint interval)."""
        self.events = 0
        """Lift-offs and landings located so far."""

    def step(self, state: RideState, dt: float, road_height: float, road_rate: float = 0.0,
             force: float = 0.0) -> RideState:
        """Advance ``state`` by ``dt`` [s] with the road height and rate held (a tick)."""
        road = ConstantRoad(road_height, road_rate, state.time)
        return self.advance(state, state.time + dt, road, force)[0]

    def advance(self, state: RideState, end: float, road: Road, force: float = 0.0,
                sample_times: Optional[Array] = None) -> tuple[RideState, Array, Array]:
        """
        Integrate from ``state`` to time ``end``; return the end state and the samples.

        ``sample_times`` (ascending, within (state.time, end]): the states there,
        returned as (times, 4 x n states, contact flags per sample) -- times and a
        (5, n) array whose rows are h, theta, h', theta', contact (1.0/0.0).
        """
        samples = np.empty(0) if sample_times is None else np.asarray(sample_times, float)
        out = np.empty((5, samples.size))
        filled = 0
        t0 = state.time
        y = state.vector
        contact = self._contact(state, road, force)
        breaks = sorted(b for b in road.breakpoints if t0 < b < end) + [end]
        for stop in breaks:
            while t0 < stop:
                pending = samples[filled:]
                pending = pending[(pending > t0) & (pending <= stop)]
                result = self._segment(t0, stop, y, road, force, contact, pending)
                count = result.t.size
                out[:4, filled:filled + count] = result.y
                out[4, filled:filled + count] = 1.0 if contact else 0.0
                filled += count
                t0, y = result.end, result.y_end
                contact = contact != result.switched
        final = RideState(end, *(float(v) for v in y), contact)
        return final, samples[:filled], out[:, :filled]

    def _contact(self, state: RideState, road: Road, force: float) -> bool:
        model = self.model
        terms = model.terms(state.arm_angle)
        tyre = model.forces(terms, state.body_heave, state.body_velocity, state.arm_rate,
                            road.height(state.time), road.rate(state.time), force).tyre_unclipped
        if abs(tyre) <= CONTACT_SLACK * model.static_tyre_force:
            return state.contact
        return tyre > 0.0

    def _segment(self, t0: float, stop: float, y: list[float], road: Road, force: float,
                 contact: bool, sample_times: Array) -> Segment:
        """
        One solver run from ``t0`` to ``stop`` or to the first event, whichever is first.

        Drives scipy's solver class step by step (cheaper than solve_ivp's own event
        and t_eval bookkeeping, see docs/ride.md):
        after each step the unclipped tyre force and the arm angle are checked; a
        sign change (lift-off in contact, landing off the road) or a travel limit is
        located on the step's dense output by Brent's method, samples inside the step
        come from the same dense output.
        """
        model = self.model
        low, high = model.corner.lower_arm_angle_range
        rhs = right_hand_side(model, road.height, road.rate, force, contact)
        tyre = tyre_function(model, road.height, road.rate)
        sign = 1.0 if contact else -1.0  # in contact: event when F_t < 0; off: when > 0
        self.segments += 1
        solver = SOLVERS[self.method](rhs, t0, y, stop, rtol=self.rtol, atol=self.atol,
                                      max_step=self.max_step)
        times, states = [], []
        index = 0
        while solver.status == 'running':
            message = solver.step()
            if solver.status == 'failed':
                raise RideError(f'the solver failed after t = {solver.t!r} s: {message}')
            t_old, t_new, y_new = solver.t_old, solver.t, solver.y
            event = None
            dense = None
            if sign * tyre(t_new, y_new) < 0.0:  # the tyre first: past it the path differs
                dense = solver.dense_output()
                t_new = _locate(lambda t: tyre(t, dense(t)), t_old, t_new)
                y_new = dense(t_new)
                event = 'tyre'
            if y_new[1] > high or y_new[1] < low:
                dense = dense or solver.dense_output()
                bump = y_new[1] > high
                limit = high if bump else low
                self._travel_error('bump' if bump else 'rebound',
                                   _locate(lambda t: float(dense(t)[1]) - limit, t_old, t_new))
            last = index
            while last < sample_times.size and sample_times[last] <= t_new:
                last += 1
            if last > index:
                dense = dense or solver.dense_output()
                inside = sample_times[index:last]
                times.append(inside)
                states.append(np.asarray(dense(inside)).reshape(4, -1))
                index = last
            if event is not None:
                end_state = [float(v) for v in dense(t_new)]
                self.events += 1
                return Segment(_join(times), _join_states(states), t_new, end_state, True)
        return Segment(_join(times), _join_states(states), stop,
                       [float(v) for v in solver.y], False)

    def _travel_error(self, event: str, when: float) -> None:
        corner = self.model.corner
        limit = (f'travel.bump = {corner.travel.bump!r} m' if event == 'bump' else
                 f'travel.rebound = {corner.travel.rebound!r} m')
        raise RideError(f'at t = {when:.6f} s the wheel reaches {limit} (the end of the '
                        "corner's travel range): the run stops")


class Segment(NamedTuple):
    """One solver run: its samples, where it ended and whether at a tyre event."""

    t: Array
    y: Array
    end: float
    y_end: list[float]
    switched: bool


def _locate(crossing: Callable[[float], float], low: float, high: float) -> float:
    """Return where ``crossing`` changes sign in [low, high] (``low`` if it does not)."""
    if crossing(low) * crossing(high) > 0.0:
        return low
    return float(brentq(crossing, low, high, xtol=EVENT_XTOL, rtol=4.0 * EPS))


def _join(parts: list[Array]) -> Array:
    return np.concatenate(parts) if parts else np.empty(0)


def _join_states(parts: list[Array]) -> Array:
    return np.hstack(parts) if parts else np.empty((4, 0))


def history(model: QuarterCar, road: Road, times: Array, states: Array,
            force: float = 0.0) -> RideHistory:
    """
    Evaluate the outputs at ``times`` from the solver states (rows h, theta, h', theta').

    Wheel travel, camber and half track are the corner's (:meth:`MacPhersonCorner.states`,
    relative to the body); the tyre force is clipped at 0 (it is 0 off the road).
    """
    heave, theta, heave_rate, arm_rate = (np.asarray(row, dtype=np.float64)
                                          for row in states[:4])
    road_height = road.heights(times)
    road_rate = np.array([road.rate(float(t)) for t in times])
    terms = model.terms(theta, np)
    forces = model.forces(terms, heave, heave_rate, arm_rate, road_height, road_rate, force, np)
    acceleration, _ = model.accelerations(theta, heave, heave_rate, arm_rate, road_height,
                                          road_rate, force, None, np)
    corner = model.corner.states(np.clip(theta, *model.corner.lower_arm_angle_range))
    return RideHistory(
        np.asarray(times, dtype=np.float64), road_height, heave, heave_rate, acceleration,
        corner['wheel_travel'], terms.strut_length, terms.strut_rate * arm_rate,
        forces.strut, forces.spring, forces.damper, forces.tyre, corner['camber_angle'],
        corner['half_track'])


def simulate(model: QuarterCar, road: Road, duration: float, rate: float,
             integrator: Optional[RideIntegrator] = None,
             force: float = 0.0) -> RideHistory:
    """
    Run from rest in the static equilibrium for ``duration`` [s]; outputs at t = k / rate.

    Raises :class:`RideError` when the wheel leaves the travel range.
    """
    integrator = integrator or RideIntegrator(model)
    count = int(math.floor(duration * rate + 1e-9)) + 1
    times = np.arange(count) / rate
    start = initial_state(model, road, 0.0, force)
    _, _, states = integrator.advance(start, float(times[-1]), road, force, times[1:])
    first = np.array(start.vector + [1.0])[:, None]
    return history(model, road, times, np.hstack([first, states]), force)
