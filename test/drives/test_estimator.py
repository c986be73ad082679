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
Tests of the drive's rate estimator against analytic derivatives.

A sine sampled at 1 kHz with jittered stamps: the estimates equal the true derivatives
delayed by the documented lag (tau + dt/2, 2 tau + dt) to second order in omega tau,
and miss them by first order without that delay.  A ramp is differentiated exactly for
any stamps; the low-pass step response is the discrete form's exactly.
"""

import math

from hypothesis import given, settings, strategies as st
from iscm_ros.drives import RateEstimator, smoothing_factor
import numpy as np
import pytest

MS = 1_000_000  # ns
AMPLITUDE = 0.3
FREQUENCY = 1.0  # Hz
CUTOFF = 20.0  # Hz
TAU = 1.0 / (2.0 * math.pi * CUTOFF)
OMEGA = 2.0 * math.pi * FREQUENCY


def jittered_stamps(seed, count=3000, jitter=0.3, start=123_456_789):
    """Stamps [ns] of a nominal 1 kHz stream, each step within +-jitter of 1 ms."""
    steps = MS * (1.0 + np.random.default_rng(seed).uniform(-jitter, jitter, count))
    return start + np.cumsum(steps.astype(np.int64))


def run(estimator, stamps, positions, velocities=None):
    velocities = [None] * len(stamps) if velocities is None else velocities
    return [estimator.update(int(s), float(x), None if v is None else float(v))
            for s, x, v in zip(stamps, positions, velocities)]


def as_array(values):
    return np.array([np.nan if value is None else value for value in values])


def test_the_smoothing_factor_is_the_backward_euler_form():
    assert smoothing_factor(1e-3, CUTOFF) == pytest.approx(1e-3 / (1e-3 + TAU), rel=1e-15)
    assert 0.0 < smoothing_factor(1e-9, 1e-3) < smoothing_factor(10.0, 1e5) < 1.0


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_a_jittered_sine_gives_its_derivatives_delayed_by_the_lag(seed):
    stamps = jittered_stamps(seed)
    times = stamps * 1e-9
    estimates = run(RateEstimator(CUTOFF, max_gap=0.5), stamps,
                    AMPLITUDE * np.sin(OMEGA * times))
    velocity = as_array([e.velocity for e in estimates])
    acceleration = as_array([e.acceleration for e in estimates])
    settled = times > times[0] + 20 * TAU
    mean_dt = float(np.mean(np.diff(times)))

    def worst(estimate, derivative, delay, scale):
        return float(np.max(np.abs(estimate - derivative(times - delay))[settled])) / scale

    def true_velocity(t):
        return AMPLITUDE * OMEGA * np.cos(OMEGA * t)

    def true_acceleration(t):
        return -AMPLITUDE * OMEGA ** 2 * np.sin(OMEGA * t)

    second_order = (OMEGA * TAU) ** 2
    assert worst(velocity, true_velocity, TAU + mean_dt / 2, AMPLITUDE * OMEGA) < second_order
    assert worst(velocity, true_velocity, 0.0, AMPLITUDE * OMEGA) > 0.5 * OMEGA * TAU
    # Jitter adds to the acceleration's error: twice the velocity's bound.
    assert worst(acceleration, true_acceleration, 2 * TAU + mean_dt,
                 AMPLITUDE * OMEGA ** 2) < 4 * second_order
    assert worst(acceleration, true_acceleration, 0.0, AMPLITUDE * OMEGA ** 2) \
        > OMEGA * TAU
    assert all(e.velocity_estimated for e in estimates[1:])


@settings(deadline=None)  # correctness, not timing: the machine is shared
@given(st.integers(0, 2 ** 32), st.floats(-10.0, 10.0, allow_subnormal=False),
       st.floats(-50.0, 50.0, allow_subnormal=False), st.floats(0.1, 1e4))
def test_a_ramp_is_differentiated_exactly_for_any_stamps(seed, start, slope, cutoff):
    stamps = jittered_stamps(seed, count=50, jitter=0.9)
    estimates = run(RateEstimator(cutoff, max_gap=0.5), stamps,
                    start + slope * (stamps - stamps[0]) * 1e-9)
    scale = abs(start) + abs(slope)
    for estimate in estimates[1:]:
        assert estimate.velocity == pytest.approx(slope, abs=1e-9 * scale)
    for estimate in estimates[2:]:
        assert estimate.acceleration == pytest.approx(0.0, abs=1e-5 * scale)


def test_the_velocity_step_response_is_the_discrete_low_pass():
    dt = MS
    speed = 0.2
    stamps = np.arange(0, 200) * dt
    positions = np.where(stamps > 20 * dt, speed * (stamps - 20 * dt) * 1e-9, 0.0)
    velocity = as_array([e.velocity for e in run(RateEstimator(CUTOFF, 0.5), stamps,
                                                 positions)])
    alpha = smoothing_factor(1e-3, CUTOFF)
    after = np.arange(1, 180)
    np.testing.assert_array_equal(velocity[1:21], 0.0)
    np.testing.assert_allclose(velocity[21:], speed * (1.0 - (1.0 - alpha) ** after),
                               rtol=1e-9, atol=1e-15)
    # One time constant after the step: 1 - 1/e, to first order in dt / tau.
    at_tau = 20 + round(TAU / 1e-3)
    assert velocity[at_tau] / speed == pytest.approx(1.0 - math.exp(-1.0), abs=1e-3 / TAU * 0.5)


def test_the_message_velocity_is_used_and_the_acceleration_comes_from_it():
    stamps = jittered_stamps(7, count=20)
    times = (stamps - stamps[0]) * 1e-9
    # A position that disagrees with the message velocity: the message wins.
    estimates = run(RateEstimator(1e5, 0.5), stamps, np.zeros(20), 1.5 - 4.0 * times)
    assert [e.velocity for e in estimates] == pytest.approx(list(1.5 - 4.0 * times), abs=0.0)
    assert not any(e.velocity_estimated for e in estimates)
    assert estimates[0].acceleration is None
    for estimate in estimates[1:]:
        assert estimate.acceleration == pytest.approx(-4.0, rel=1e-9)


def test_estimates_wait_for_enough_samples():
    estimator = RateEstimator(CUTOFF, max_gap=0.5)
    first, second, third = (estimator.update(k * MS, 0.1 * k) for k in range(3))
    assert (first.velocity, first.acceleration, first.velocity_estimated) == (None, None, False)
    assert second.velocity is not None and second.acceleration is None
    assert third.velocity is not None and third.acceleration is not None
    with_message = RateEstimator(CUTOFF, max_gap=0.5)
    assert with_message.update(0, 0.0, 1.0).velocity == 1.0
    assert with_message.update(MS, 0.0, 1.0).acceleration == 0.0


def test_a_gap_longer_than_max_gap_restarts_the_count():
    estimator = RateEstimator(CUTOFF, max_gap=0.5)
    for k in range(5):
        estimator.update(k * MS, 0.1 * k)
    after_gap = estimator.update(4 * MS + 500 * MS + 1, 7.0)
    assert (after_gap.velocity, after_gap.acceleration) == (None, None)
    assert estimator.update(4 * MS + 501 * MS + 1, 7.001).velocity == pytest.approx(1.0)
    # A gap of exactly max_gap is still a rate.
    assert RateEstimator(CUTOFF, 0.5).update(0, 0.0).velocity is None
    kept = RateEstimator(CUTOFF, max_gap=0.5)
    kept.update(0, 0.0)
    assert kept.update(500 * MS, 0.5).velocity == pytest.approx(1.0)
