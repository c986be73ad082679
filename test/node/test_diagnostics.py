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

"""Tests of the node health summary (iscm_ros.node.diagnostics): pure, no node."""

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.node.diagnostics import build_diagnostic_array, build_status, RateMonitor, RateStats
from iscm_ros.parameters import build_config
import numpy as np
import pytest

pytestmark = pytest.mark.ros

SECOND = 1_000_000_000
START = 1_700_000_000 * SECOND


def _config(rate=100.0, **values):
    return build_config({'publish_rate': rate, **values})


def _feed(monitor, rate, seconds, start=START, jitter_ns=0, seed=1):
    rng = np.random.default_rng(seed)
    period = SECOND / rate
    count = int(round(seconds * rate))
    last = start
    for index in range(count):
        last = start + int(round(index * period)) + (
            int(rng.integers(-jitter_ns, jitter_ns + 1)) if jitter_ns else 0)
        monitor.tick(last)
    return last


def _values(status):
    return {pair.key: pair.value for pair in status.values}


def _status(config, stats, guarded_total=0, state=None):
    if state is None:
        state = solve_state(config.geometry, 0.5)
    return build_status('iscm_node: kinematics', '/iscm_node', config, stats,
                        guarded_total, state)


def test_steady_rate_is_exact_and_ok():
    monitor = RateMonitor()
    last = _feed(monitor, 100.0, 3.0)
    stats = monitor.stats(last + 5_000_000, 100.0)
    assert stats.samples == 100
    assert stats.achieved_rate == pytest.approx(100.0, rel=1e-6)
    assert stats.jitter_max < 1e-8
    assert stats.last_age == pytest.approx(0.005)
    assert stats.guarded == 0
    status = _status(_config(), stats)
    assert status.level == DiagnosticStatus.OK
    assert status.message == 'publishing at 100 Hz'
    values = _values(status)
    assert float(values['achieved rate [Hz]']) == pytest.approx(100.0)
    assert float(values['publish_rate [Hz]']) == 100.0
    assert values['samples in window'] == '100'
    assert values['assembly_branch'] == 'positive'
    assert float(values['ground_length [m]']) == 0.030


def test_jitter_percentiles():
    monitor = RateMonitor()
    period = SECOND // 100
    # 99 periods: 90 exact, 8 late by 1 ms then early by 1 ms ... and one 7 ms hiccup.
    times = [START]
    deltas = [period] * 90 + [period + 1_000_000, period - 1_000_000] * 4 + [period + 7_000_000]
    for delta in deltas:
        times.append(times[-1] + delta)
    for time_ns in times:
        monitor.tick(time_ns)
    stats = monitor.stats(times[-1], 100.0)
    assert stats.samples == 100
    assert stats.jitter_p50 == 0.0
    assert stats.jitter_max == pytest.approx(0.007)
    expected_p99 = np.percentile(np.abs(np.array(deltas) - period), 99.0) * 1e-9
    assert stats.jitter_p99 == pytest.approx(expected_p99)
    values = _values(_status(_config(), stats))
    assert float(values['period jitter max [ms]']) == pytest.approx(7.0)
    assert float(values['period jitter p50 [ms]']) == 0.0
    assert float(values['period jitter p99 [ms]']) == pytest.approx(expected_p99 * 1e3, rel=1e-3)


@pytest.mark.parametrize('achieved, level', [
    (99.0, DiagnosticStatus.OK),
    (94.0, DiagnosticStatus.WARN),
    (51.0, DiagnosticStatus.WARN),
    (49.0, DiagnosticStatus.ERROR),
])
def test_rate_thresholds(achieved, level):
    monitor = RateMonitor()
    last = _feed(monitor, achieved, 2.0)
    stats = monitor.stats(last, 100.0)
    assert stats.achieved_rate == pytest.approx(achieved, rel=1e-6)
    status = _status(_config(100.0), stats)
    assert status.level == level, status.message
    if level != DiagnosticStatus.OK:
        assert 'publish_rate 100 Hz' in status.message


def test_stalled_stream_rate_falls_then_error_without_samples():
    monitor = RateMonitor()
    last = _feed(monitor, 100.0, 2.0)
    # Stopped 0.4 s ago: the rate counts the silence.
    stats = monitor.stats(last + 400_000_000, 100.0)
    assert stats.achieved_rate < 70.0
    assert _status(_config(), stats).level == DiagnosticStatus.WARN
    stats = monitor.stats(last + 800_000_000, 100.0)
    assert _status(_config(), stats).level == DiagnosticStatus.ERROR
    stats = monitor.stats(last + 5 * SECOND, 100.0)
    assert stats.samples == 0 and stats.achieved_rate == 0.0
    assert stats.last_age == pytest.approx(5.0)
    status = _status(_config(), stats)
    assert status.level == DiagnosticStatus.ERROR
    assert 'no sample published' in status.message
    assert _values(status)['period jitter p99 [ms]'] == 'n/a'


def test_nothing_yet_and_no_state():
    stats = RateMonitor().stats(START, 100.0)
    assert stats.samples == 0 and math.isinf(stats.last_age)
    status = build_status('n', 'h', _config(), stats, 0, None)
    assert status.level == DiagnosticStatus.ERROR
    values = _values(status)
    assert values['coupler_length [m]'] == 'n/a'
    assert values['coupler margin to min [m]'] == 'n/a'
    assert values['last sample age [ms]'] == 'inf'


def test_guarded_samples_in_window_warn_and_age_out():
    monitor = RateMonitor()
    last = _feed(monitor, 100.0, 2.0)
    monitor.guard(last - 300_000_000)
    monitor.guard(last - 200_000_000)
    stats = monitor.stats(last, 100.0)
    assert stats.guarded == 2
    status = _status(_config(), stats, guarded_total=7)
    assert status.level == DiagnosticStatus.WARN
    assert '2 guarded sample(s)' in status.message
    values = _values(status)
    assert values['guarded samples in window'] == '2'
    assert values['guarded samples total'] == '7'
    # A window later they are out of it: back to OK.
    later = _feed(monitor, 100.0, 2.0, start=last + SECOND // 100)
    stats = monitor.stats(later, 100.0)
    assert stats.guarded == 0
    assert _status(_config(), stats, guarded_total=7).level == DiagnosticStatus.OK


def test_low_rate_window_widens():
    monitor = RateMonitor(window=1.0)
    last = _feed(monitor, 1.0, 10.0)
    stats = monitor.stats(last + 100_000_000, 1.0)
    assert stats.window == pytest.approx(4.0)
    assert stats.samples == 4
    assert stats.achieved_rate == pytest.approx(1.0)
    assert _status(_config(1.0), stats).level == DiagnosticStatus.OK


def test_ring_buffer_wraps_and_keeps_the_newest():
    monitor = RateMonitor(window=1.0, capacity=64)
    last = _feed(monitor, 1000.0, 1.0)
    assert monitor.total_ticks == 1000
    stats = monitor.stats(last, 1000.0)
    assert stats.samples == 64
    assert stats.achieved_rate == pytest.approx(1000.0)
    monitor.reset()
    assert monitor.stats(last, 1000.0).samples == 0
    with pytest.raises(ValueError):
        RateMonitor(capacity=1)


def test_ticks_after_now_are_ignored():
    monitor = RateMonitor()
    last = _feed(monitor, 100.0, 1.0)
    stats = monitor.stats(last - 500_000_000, 100.0)
    assert stats.samples == pytest.approx(51, abs=1)


def test_coupler_margins_and_out_of_limit_error():
    geometry = Geometry(0.030, 0.010, 0.005, 'negative')
    config = _config(assembly_branch='negative')
    monitor = RateMonitor()
    stats = monitor.stats(_feed(monitor, 100.0, 2.0), 100.0)
    for angle in (0.0, 1.0, math.pi):
        state = solve_state(geometry, angle)
        status = _status(config, stats, state=state)
        assert status.level == DiagnosticStatus.OK
        values = _values(status)
        assert float(values['coupler margin to min [m]']) == pytest.approx(
            state.coupler_length - geometry.min_coupler_length, rel=1e-8, abs=1e-15)
        assert float(values['coupler margin to max [m]']) == pytest.approx(
            geometry.max_coupler_length - state.coupler_length, rel=1e-8, abs=1e-15)
        assert float(values['coupler_length [m]']) == pytest.approx(state.coupler_length)
    bad = solve_state(geometry, 1.0)._replace(coupler_length=geometry.max_coupler_length * 1.01)
    status = _status(config, stats, state=bad)
    assert status.level == DiagnosticStatus.ERROR
    assert 'outside its limits' in status.message
    assert status.name == 'iscm_node: kinematics' and status.hardware_id == '/iscm_node'


def test_error_message_keeps_warnings():
    stats = RateStats(100.0, 1.0, 30, 30.0, 0.0, 0.0, 0.0, 0.01, 3)
    status = _status(_config(), stats)
    assert status.level == DiagnosticStatus.ERROR
    assert 'rate 30 Hz < 50%' in status.message and '3 guarded' in status.message


def test_diagnostic_array():
    status = _status(_config(), RateStats(100.0, 1.0, 100, 100.0, 0.0, 0.0, 0.0, 0.0, 0))
    array = build_diagnostic_array([status], START + 123)
    assert isinstance(array, DiagnosticArray)
    assert array.header.stamp.sec == START // SECOND and array.header.stamp.nanosec == 123
    assert array.status == [status]
    assert all(isinstance(pair.value, str) for pair in status.values)
