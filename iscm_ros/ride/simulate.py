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
Time integration of the quarter car with :func:`scipy.integrate.solve_ivp`.

State y = (h, theta, h', theta') and a contact flag.  In contact the tyre force is the
unclipped F_t0 + k_t (r - dz_P) + c_t (r' - z_P') (a smooth right-hand side); off the
road it is 0.  Each run of the solver stops at the first located event -- the tyre
force crossing 0 downwards (lift-off) or, off the road, upwards (landing) -- and
restarts from the event state with the flag switched, so no step straddles the switch.
It also stops at the road's breakpoints (a step's jump, a bump's ends) and at the
travel limits, where the run ends with :class:`~iscm_ros.ride.params.RideError` naming
the time and the travel.  Outputs at given times come from the solver's dense output
(``t_eval``).  The damper's bump/rebound switch (dL/dt = 0) is continuous in force and
is left to the step-size control.  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional, Sequence

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.params import RideError
from iscm_ros.ride.road import ConstantRoad, Road
from iscm_ros.ride.static import static_equilibrium
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

Array = NDArray[np.float64]
#: Default relative tolerance of the solver, and absolute ones per state component
#: (h [m], theta [rad], h' [m/s], theta' [rad/s]).
DEFAULT_RTOL = 1.0e-6
DEFAULT_ATOL = (1.0e-8, 1.0e-7, 1.0e-6, 1.0e-5)
DEFAULT_METHOD = 'RK45'
#: |tyre force| below this fraction of F_t0 at a restart keeps the flag it had.
CONTACT_SLACK = 1.0e-9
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
                if result.status == 1:
                    t0, y, contact = self._event(result, t0, contact)
                else:
                    t0, y = stop, list(result.y_end)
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
                 contact: bool, sample_times: Array) -> Any:
        model = self.model
        accelerations = model.accelerations
        height, rate = road.height, road.rate
        low, high = model.corner.lower_arm_angle_range

        def rhs(t: float, s: Any) -> list[float]:
            h, theta, hv, thetav = s
            ha, thetaa = accelerations(theta, h, hv, thetav, height(t), rate(t), force, contact)
            return [hv, thetav, ha, thetaa]

        def tyre(t: float, s: Any) -> float:
            h, theta, hv, thetav = s
            return model.forces(model.terms(theta), h, hv, thetav, height(t), rate(t),
                                force).tyre_unclipped

        def bump_limit(t: float, s: Any) -> float:
            return high - s[1]

        def rebound_limit(t: float, s: Any) -> float:
            return s[1] - low

        tyre.terminal, tyre.direction = True, (-1.0 if contact else 1.0)
        bump_limit.terminal = rebound_limit.terminal = True
        bump_limit.direction = rebound_limit.direction = -1.0
        self.segments += 1
        with_end = sample_times if sample_times.size and sample_times[-1] == stop else \
            np.append(sample_times, stop)
        result = solve_ivp(rhs, (t0, stop), y, method=self.method, rtol=self.rtol,
                           atol=self.atol, max_step=self.max_step,
                           t_eval=with_end, events=(tyre, bump_limit, rebound_limit))
        if result.status < 0:
            raise RideError(f'the solver failed after t = {t0!r} s: {result.message}')
        if result.status == 0:
            result.y_end = [float(v) for v in result.y[:, -1]]
            if with_end.size > sample_times.size:
                result.t, result.y = result.t[:-1], result.y[:, :-1]
        return result

    def _event(self, result: Any, t0: float, contact: bool) -> tuple[float, list[float], bool]:
        tyre_times, bump_times, rebound_times = result.t_events
        if bump_times.size or rebound_times.size:
            bump = bool(bump_times.size)
            when = float((bump_times if bump else rebound_times)[0])
            corner = self.model.corner
            limit = (f'travel.bump = {corner.travel.bump!r} m' if bump else
                     f'travel.rebound = {corner.travel.rebound!r} m')
            raise RideError(f'at t = {when:.6f} s the wheel reaches {limit} (the end of the '
                            "corner's travel range): the run stops")
        self.events += 1
        return float(tyre_times[0]), [float(v) for v in result.y_events[0][0]], not contact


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
