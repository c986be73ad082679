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
Health of the package's nodes as a ``diagnostic_msgs/DiagnosticStatus``.

:class:`RateMonitor` records the node-clock time of every published tick
(and of every guarded, i.e. suppressed, sample) in fixed-size ring buffers:
O(1) and allocation-free per tick.  :meth:`RateMonitor.stats` summarises the
last window (default 1 s, widened to at least 4 nominal periods so that slow
rates still have samples):

* achieved rate = (n - 1) / max(t_last - t_first, now - t_first - T), over
  the n ticks in the window, T = 1 / publish_rate.  For a steady stream the
  second term never wins (now - t_last < T), so there is no quantisation
  error; when ticks stop it makes the rate fall as time passes.
* period jitter = |t_i - t_(i-1) - T|: its median, 99th percentile and
  maximum over the window.

:func:`build_status` (iscm_node) and :func:`build_corner_status` (macpherson_node) turn
these and the last published sample into a level.  iscm_node's thresholds, checked in this
order (the first ERROR wins, WARN reasons add up):

=====  ==================================================================
level  condition
=====  ==================================================================
ERROR  no sample published in the window
ERROR  achieved rate < 50 % of publish_rate (:data:`ERROR_RATE_FRACTION`)
ERROR  last coupler_length outside [min, max] by more than 1e-9 L1
WARN   achieved rate < 95 % of publish_rate (:data:`WARN_RATE_FRACTION`)
WARN   one or more guarded samples in the window
OK     otherwise
=====  ==================================================================

The coupler margins to its true limits are reported, not judged: L3 reaches
both limits every revolution (at theta2 = 0 and pi), so a "near a limit"
warning would fire twice per turn.  macpherson_node has the same rate checks, and
ERROR when its last wheel_travel lies outside the travel range.  Right after a change of
publish_rate the window mixes the two rates and may WARN for one window.

A node following ``drive_joint_states`` (``drive.mode`` joint_state) has no timer
to keep a rate: :func:`build_status` given its :func:`drive_health` judges the age of
the last accepted input instead of the rate (OK up to ``drive.timeout``, WARN past it,
ERROR past 3 times it, the age in the message) and adds the drive's values: the joint,
the input age, the accepted samples and one ``refused <reason>`` count per
:class:`~iscm_ros.drives.sample_gate.Refusal`.  The other checks stay.

A managed node adds its lifecycle state to the values of :func:`build_status`
while active, and reports :func:`idle_status` in every other state: OK naming
the state, ERROR with the reason after a refused configure.  ROS-free
except for the message types.
"""

from __future__ import annotations

import math
from typing import Mapping, NamedTuple, Optional, Protocol, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from iscm_ros.drives.sample_gate import Refusal
from iscm_ros.drives.timeout import InputAge, Level
from iscm_ros.kinematics import MechanismState
from iscm_ros.parameters import NodeConfig
from iscm_ros.parameters.macpherson_node import MacPhersonConfig
import numpy as np

WARN_RATE_FRACTION = 0.95
ERROR_RATE_FRACTION = 0.50
#: A coupler length this fraction of L1 outside its true limits is an ERROR.
COUPLER_LIMIT_TOLERANCE = 1e-9
#: The window covers at least this many nominal periods.
MIN_WINDOW_PERIODS = 4
#: Key of the lifecycle state among a managed node's diagnostic values.
LIFECYCLE_STATE_KEY = 'lifecycle state'
#: Default ring capacity: a full 1 s window at the highest publish_rate (10 kHz).
DEFAULT_CAPACITY = 16384
#: Keys of the drive's values; the refusal counts are REFUSED_KEY.format(reason.value).
DRIVE_JOINT_KEY = 'drive.joint'
DRIVE_AGE_KEY = 'drive input age [s]'
DRIVE_ACCEPTED_KEY = 'drive samples accepted'
REFUSED_KEY = 'refused {}'

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR


class RateStats(NamedTuple):
    """Summary of the ticks in one window (SI units; NaN where undefined)."""

    expected_rate: float
    """publish_rate the period jitter is measured against [Hz]."""
    window: float
    """Length of the window [s]."""
    samples: int
    """Published ticks in the window."""
    achieved_rate: float
    """[Hz]; 0.0 with fewer than two ticks."""
    jitter_p50: float
    """Median period jitter [s]."""
    jitter_p99: float
    """99th percentile of the period jitter [s]."""
    jitter_max: float
    """Largest period jitter [s]."""
    last_age: float
    """Time since the last tick [s]; inf before the first."""
    guarded: int
    """Guarded samples in the window."""


class _Ring:
    """The last ``capacity`` integers appended, O(1) per append."""

    def __init__(self, capacity: int) -> None:
        self._values = [0] * capacity
        self._capacity = capacity
        self._next = 0
        self.count = 0

    def append(self, value: int) -> None:
        index = self._next
        self._values[index] = value
        self._next = index + 1 if index + 1 < self._capacity else 0
        self.count += 1

    def recent(self) -> np.ndarray:
        """Return the stored values, oldest first."""
        if self.count < self._capacity:
            return np.array(self._values[:self.count], dtype=np.int64)
        return np.array(self._values[self._next:] + self._values[:self._next], dtype=np.int64)

    def clear(self) -> None:
        self._next = 0
        self.count = 0


class RateMonitor:
    """
    Tick times of the node in ring buffers, summarised per window.

    Call :meth:`tick` for every published sample and :meth:`guard` for every
    guarded one, with the node-clock time in integer nanoseconds; call
    :meth:`stats` (e.g. at 1 Hz) with the same clock.
    """

    def __init__(self, window: float = 1.0, capacity: int = DEFAULT_CAPACITY) -> None:
        if not window > 0.0 or capacity < 2:
            raise ValueError('RateMonitor needs window > 0 s and capacity >= 2')
        self.window_ns = int(round(window * 1e9))
        self._ticks = _Ring(capacity)
        self._guarded = _Ring(min(capacity, 1024))

    @property
    def total_ticks(self) -> int:
        """Ticks recorded since creation (or :meth:`reset`)."""
        return self._ticks.count

    def tick(self, now_ns: int) -> None:
        """Record a published sample at ``now_ns``."""
        self._ticks.append(now_ns)

    def guard(self, now_ns: int) -> None:
        """Record a guarded (not published) sample at ``now_ns``."""
        self._guarded.append(now_ns)

    def reset(self) -> None:
        """Forget every tick (e.g. after the clock jumped back)."""
        self._ticks.clear()
        self._guarded.clear()

    def stats(self, now_ns: int, expected_rate: float) -> RateStats:
        """Summarise the window that ends at ``now_ns`` against ``expected_rate`` [Hz]."""
        period_ns = 1e9 / expected_rate
        window_ns = max(self.window_ns, int(math.ceil(MIN_WINDOW_PERIODS * period_ns)))
        start_ns = now_ns - window_ns
        recorded = self._ticks.recent()
        ticks = recorded[(recorded > start_ns) & (recorded <= now_ns)]
        guarded = self._guarded.recent()
        guarded_count = int(np.count_nonzero((guarded > start_ns) & (guarded <= now_ns)))
        samples = int(ticks.size)
        nan = math.nan
        if samples == 0:
            age = (now_ns - int(recorded[-1])) * 1e-9 if recorded.size else math.inf
            return RateStats(expected_rate, window_ns * 1e-9, 0, 0.0, nan, nan, nan, age,
                             guarded_count)
        first = int(ticks[0])
        last = int(ticks[-1])
        age = (now_ns - last) * 1e-9
        if samples == 1:
            return RateStats(expected_rate, window_ns * 1e-9, 1, 0.0, nan, nan, nan, age,
                             guarded_count)
        span = max(float(last - first), float(now_ns - first) - period_ns)
        jitter = np.abs(np.diff(ticks).astype(np.float64) - period_ns) * 1e-9
        p50, p99 = np.percentile(jitter, [50.0, 99.0])
        return RateStats(expected_rate, window_ns * 1e-9, samples,
                         (samples - 1) * 1e9 / span, float(p50), float(p99),
                         float(jitter.max()), age, guarded_count)


class DriveHealth(NamedTuple):
    """The drive input's part of a status: level, message and key/values."""

    level: int
    """:class:`~iscm_ros.drives.timeout.Level` (0 OK, 1 WARN, 2 ERROR, as in diagnostic_msgs)."""
    message: str
    values: list[tuple[str, str]]


def drive_health(joint: str, age: InputAge, accepted: int,
                 refused: Mapping[Refusal, int]) -> DriveHealth:
    """Return the health of a drive following ``joint``: the level is the input age's."""
    values = [(DRIVE_JOINT_KEY, joint), (DRIVE_AGE_KEY, f'{age.age:.6g}'),
              (DRIVE_ACCEPTED_KEY, str(accepted))]
    values += [(REFUSED_KEY.format(reason.value), str(refused.get(reason, 0)))
               for reason in Refusal]
    return DriveHealth(age.level, f'drive input: {age.message}', values)


def _format(value: float, scale: float = 1.0, digits: int = 6) -> str:
    if math.isnan(value):
        return 'n/a'
    if math.isinf(value):
        return 'inf'
    return f'{value * scale:.{digits}g}'


def _judge_rate(stats: RateStats, rate: float,
                drive: Optional[DriveHealth]) -> tuple[list[str], list[str]]:
    """Return the (errors, warnings) of the rate, or of the drive input's age when driven."""
    achieved = stats.achieved_rate
    errors, warnings = [], []
    if drive is not None:
        if drive.level == Level.ERROR:
            errors.append(drive.message)
        elif drive.level == Level.WARN:
            warnings.append(drive.message)
    elif stats.samples == 0:
        errors.append(f'no sample published in the last {stats.window:.3g} s')
    elif achieved < ERROR_RATE_FRACTION * rate:
        errors.append(f'rate {achieved:.4g} Hz < {ERROR_RATE_FRACTION:.0%} of '
                      f'publish_rate {rate:.4g} Hz')
    elif achieved < WARN_RATE_FRACTION * rate:
        warnings.append(f'rate {achieved:.4g} Hz < {WARN_RATE_FRACTION:.0%} of '
                        f'publish_rate {rate:.4g} Hz')
    return errors, warnings


def _status(name: str, hardware_id: str, stats: RateStats, errors: list[str],
            warnings: list[str], values: list[tuple[str, str]],
            lifecycle_state: Optional[str], drive: Optional[DriveHealth]) -> DiagnosticStatus:
    """Return the status: the guarded samples' warning, the level, the message, the values."""
    if stats.guarded:
        warnings.append(f'{stats.guarded} guarded sample(s) in the last {stats.window:.3g} s')
    status = DiagnosticStatus(name=name, hardware_id=hardware_id)
    if errors:
        status.level = ERROR
        status.message = '; '.join(errors + warnings)
    elif warnings:
        status.level = WARN
        status.message = '; '.join(warnings)
    elif drive is not None:
        status.level = OK
        status.message = (f'following the drive at {stats.achieved_rate:.4g} Hz; '
                          f'{drive.message}')
    else:
        status.level = OK
        status.message = f'publishing at {stats.achieved_rate:.4g} Hz'
    if drive is not None:
        values += drive.values
    if lifecycle_state is not None:
        values.append((LIFECYCLE_STATE_KEY, lifecycle_state))
    status.values = [KeyValue(key=key, value=value) for key, value in values]
    return status


def build_status(name: str, hardware_id: str, config: NodeConfig, rate_stats: RateStats,
                 guarded_samples: int, state: Optional[MechanismState],
                 lifecycle_state: Optional[str] = None,
                 drive: Optional[DriveHealth] = None) -> DiagnosticStatus:
    """
    Judge the health of iscm_node (thresholds in the module docstring).

    Parameters
    ----------
    name:
        Status name, e.g. ``'iscm_node: kinematics'``.
    hardware_id:
        e.g. the node's fully qualified name.
    config:
        The parameters in force (publish_rate, geometry).
    rate_stats:
        :meth:`RateMonitor.stats` of the window just ended.
    guarded_samples:
        Guarded samples since the start (the node's counter); the ones
        inside the window come from ``rate_stats.guarded``.
    state:
        The last published state, or None before the first.
    lifecycle_state:
        A managed node's lifecycle state ('active'), None for an unmanaged node.
    drive:
        :func:`drive_health` of a node following drive_joint_states: judged
        instead of the rate. None on a timer.

    """
    geometry = config.geometry
    rate = config.publish_rate
    achieved = rate_stats.achieved_rate
    errors, warnings = _judge_rate(rate_stats, rate, drive)
    margin_min = margin_max = math.nan
    if state is not None:
        margin_min = state.coupler_length - geometry.min_coupler_length
        margin_max = geometry.max_coupler_length - state.coupler_length
        tolerance = COUPLER_LIMIT_TOLERANCE * geometry.ground_length
        if not (margin_min >= -tolerance and margin_max >= -tolerance):
            errors.append(f'coupler_length {state.coupler_length:.9g} m outside its limits '
                          f'[{geometry.min_coupler_length:.9g}, '
                          f'{geometry.max_coupler_length:.9g}] m')
    values = [
        ('achieved rate [Hz]', _format(achieved)),
        ('publish_rate [Hz]', _format(rate)),
        ('window [s]', _format(rate_stats.window)),
        ('samples in window', str(rate_stats.samples)),
        ('period jitter p50 [ms]', _format(rate_stats.jitter_p50, 1e3, 4)),
        ('period jitter p99 [ms]', _format(rate_stats.jitter_p99, 1e3, 4)),
        ('period jitter max [ms]', _format(rate_stats.jitter_max, 1e3, 4)),
        ('last sample age [ms]', _format(rate_stats.last_age, 1e3, 4)),
        ('guarded samples in window', str(rate_stats.guarded)),
        ('guarded samples total', str(guarded_samples)),
        ('coupler_length [m]', _format(math.nan if state is None else state.coupler_length,
                                       digits=9)),
        ('coupler margin to min [m]', _format(margin_min, digits=9)),
        ('coupler margin to max [m]', _format(margin_max, digits=9)),
        ('min_coupler_length [m]', _format(geometry.min_coupler_length, digits=9)),
        ('max_coupler_length [m]', _format(geometry.max_coupler_length, digits=9)),
        ('ground_length [m]', repr(geometry.ground_length)),
        ('crank_length [m]', repr(geometry.crank_length)),
        ('slider_offset [m]', repr(geometry.slider_offset)),
        ('assembly_branch', geometry.assembly_branch),
    ]
    return _status(name, hardware_id, rate_stats, errors, warnings, values, lifecycle_state,
                   drive)


class CornerTravel(Protocol):
    """What the corner's status reads of a sample (macpherson_node's CornerSample)."""

    wheel_travel: float


def build_corner_status(name: str, hardware_id: str, config: MacPhersonConfig,
                        stats: RateStats, guarded_samples: int,
                        sample: Optional[CornerTravel],
                        lifecycle_state: Optional[str] = None,
                        drive: Optional[DriveHealth] = None) -> DiagnosticStatus:
    """
    Judge the health of macpherson_node: the rate (or drive) as :func:`build_status`.

    ERROR when the last wheel travel lies outside the travel range.  Reports the travel
    margins and the design values, and a managed node's ``lifecycle_state`` ('active';
    None for an unmanaged node).  A node following ``drive_joint_states`` gives its
    ``drive`` (:func:`drive_health`): the input's age is judged instead of the rate (WARN
    past ``drive.timeout``, ERROR past 3 times it) and the drive's values (joint, age,
    accepted and refused counts) are added.
    """
    corner = config.corner
    rate = config.publish_rate
    errors, warnings = _judge_rate(stats, rate, drive)
    rebound_limit, bump_limit = corner.wheel_travel_range
    travel = math.nan if sample is None else sample.wheel_travel
    if not math.isnan(travel) and not rebound_limit <= travel <= bump_limit:
        errors.append(f'wheel_travel {travel:.9g} m outside the travel range '
                      f'[{rebound_limit:.9g}, {bump_limit:.9g}] m')
    design = corner.state(0.0)
    values = [
        ('achieved rate [Hz]', _format(stats.achieved_rate)),
        ('publish_rate [Hz]', _format(rate)),
        ('period jitter p99 [ms]', _format(stats.jitter_p99, 1e3, 4)),
        ('period jitter max [ms]', _format(stats.jitter_max, 1e3, 4)),
        ('guarded samples in window', str(stats.guarded)),
        ('guarded samples total', str(guarded_samples)),
        ('wheel_travel [m]', _format(travel, digits=9)),
        ('travel margin to bump [m]', _format(bump_limit - travel, digits=9)),
        ('travel margin to rebound [m]', _format(travel - rebound_limit, digits=9)),
        ('side', corner.hardpoints.side),
        ('ground_length L1 [m]', repr(corner.ground_length)),
        ('crank_length L2 [m]', repr(corner.crank_length)),
        ('slider_offset L4 [m]', repr(corner.slider_offset)),
        ('assembly_branch', corner.assembly_branch),
    ] + [(f'design {field} [{unit}]', _format(getattr(design, field), digits=9))
         for field, unit in (
        ('strut_length', 'm'), ('motion_ratio', '-'), ('camber_angle', 'rad'),
        ('camber_gain', 'rad/m'), ('half_track', 'm'), ('roll_center_height', 'm'),
        ('kingpin_inclination', 'rad'), ('scrub_radius', 'm'))]
    return _status(name, hardware_id, stats, errors, warnings, values, lifecycle_state, drive)


def idle_status(name: str, hardware_id: str, lifecycle_state: str,
                refusal: Optional[str] = None) -> DiagnosticStatus:
    """
    Status of a managed node that is not active, so not publishing.

    OK naming ``lifecycle_state``; ERROR when ``refusal`` (why the last configure
    failed) is given.
    """
    status = DiagnosticStatus(name=name, hardware_id=hardware_id)
    if refusal is not None:
        status.level = ERROR
        status.message = f'{lifecycle_state}: configure refused: {refusal}'
    else:
        status.level = OK
        status.message = f'{lifecycle_state}: not publishing'
    status.values = [KeyValue(key=LIFECYCLE_STATE_KEY, value=lifecycle_state)]
    return status


def build_diagnostic_array(statuses: Sequence[DiagnosticStatus], stamp_ns: int
                           ) -> DiagnosticArray:
    """Wrap ``statuses`` in a DiagnosticArray stamped ``stamp_ns`` (for /diagnostics)."""
    array = DiagnosticArray()
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    array.header.stamp = Time(sec=sec, nanosec=nanosec)
    array.status = list(statuses)
    return array
