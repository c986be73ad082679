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
Ride metrics of a time history, and the ISO 2631-1 W_k frequency weighting.

W_k (ISO 2631-1:1997 Annex A, the realisation of ISO 2631-4): band limiting -- a
second-order Butterworth high pass at f1 = 0.4 Hz and low pass at f2 = 100 Hz --, the
acceleration-velocity transition H_t = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2) with
f3 = f4 = 12.5 Hz, Q4 = 0.63, and the upward step
H_s = (s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2) with f5 = 2.37 Hz, Q5 = 0.91,
f6 = 3.35 Hz, Q6 = 0.91 (w = 2 pi f; unit gain above the step, (f5/f6)^2 below it), the
product of the three; the tests check it against the Wk column of the standard's
Table 3.  :func:`weight_wk` applies it as a
causal digital filter (bilinear transform of the analogue zeros, poles and gain,
:mod:`scipy.signal`, second-order sections) at the output rate; with rates below about
400 Hz the 100 Hz band limit is warped (the weighting there is below 0.25).  ROS-free.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.simulate import RideHistory
import numpy as np
from numpy.typing import NDArray
from scipy import signal

Array = NDArray[np.float64]
#: ISO 2631-1 W_k: f1, f2 (band), f3, f4, Q4 (a-v transition), f5, Q5, f6, Q6 (step).
WK = {'f1': 0.4, 'f2': 100.0, 'f3': 12.5, 'f4': 12.5, 'q4': 0.63, 'f5': 2.37, 'q5': 0.91,
      'f6': 3.35, 'q6': 0.91}


class RideMetrics(NamedTuple):
    """Metrics over a whole output history (SI)."""

    body_acceleration_rms: float
    weighted_acceleration_rms: float
    """RMS of the W_k-weighted body acceleration [m/s^2]."""
    tyre_load_rms_ratio: float
    """RMS of (F_t - F_t0) over F_t0 [-]."""
    wheel_travel_min: float
    wheel_travel_max: float
    lift_off_fraction: float
    """Fraction of output samples with zero tyre force [-]."""


def wk_analog() -> tuple[Array, Array, float]:
    """Return the analogue W_k as zeros, poles [rad/s] and gain (unit gain in the band)."""
    w = {key: 2.0 * math.pi * value for key, value in WK.items() if key.startswith('f')}

    def quadratic(natural: float, quality: float) -> Array:
        return np.roots([1.0, natural / quality, natural * natural])

    high_pass = quadratic(w['f1'], 1.0 / math.sqrt(2.0))
    low_pass = quadratic(w['f2'], 1.0 / math.sqrt(2.0))
    transition = quadratic(w['f4'], WK['q4'])
    step_zeros, step_poles = quadratic(w['f5'], WK['q5']), quadratic(w['f6'], WK['q6'])
    zeros = np.concatenate([[0.0, 0.0], [-w['f3']], step_zeros])
    poles = np.concatenate([high_pass, low_pass, transition, step_poles])
    # monic factors: the low pass carries w2^2, the transition w4^2 / w3, the step 1.
    gain = w['f2'] ** 2 * w['f4'] ** 2 / w['f3']
    return zeros, poles, gain


def wk_response(frequencies: Array) -> Array:
    """Return |W_k| at ``frequencies`` [Hz] (analogue)."""
    zeros, poles, gain = wk_analog()
    _, response = signal.freqs_zpk(zeros, poles, gain, 2.0 * math.pi * np.asarray(frequencies))
    return np.abs(response)


def weight_wk(acceleration: Array, rate: float) -> Array:
    """Return the W_k-weighted ``acceleration`` sampled at ``rate`` [Hz] (causal filter)."""
    zeros, poles, gain = wk_analog()
    digital = signal.bilinear_zpk(zeros, poles, gain, rate)
    return signal.sosfilt(signal.zpk2sos(*digital), np.asarray(acceleration, dtype=float))


def _rms(values: Array) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if np.size(values) else 0.0


def ride_metrics(history: RideHistory, model: QuarterCar) -> RideMetrics:
    """Compute the :class:`RideMetrics` of ``history`` (uniformly sampled)."""
    times = history.time
    rate = (times.size - 1) / (times[-1] - times[0]) if times.size > 1 else 1.0
    static = model.static_tyre_force
    return RideMetrics(
        _rms(history.body_acceleration), _rms(weight_wk(history.body_acceleration, rate)),
        _rms(history.tyre_force - static) / static, float(np.min(history.wheel_travel)),
        float(np.max(history.wheel_travel)), float(np.mean(history.tyre_force == 0.0)))
