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
The ISO 8608 road and the ISO 2631-1 W_k weighting (iscm_ros.ride.road, .metrics).

The road's PSD recovered from the generated heights, its reproducibility and interpolant;
W_k against the standard's table.
"""

import math

from iscm_ros.ride.metrics import weight_wk, wk_response
from iscm_ros.ride.road import (iso8608_road, iso8608_spectrum, ISO_BAND, ISO_PERIOD,
                                ISO_SAMPLES)
import numpy as np
import pytest
from scipy import signal


def iso_psd(n, iso_class):
    """G_d(n) = G_d(n0) (n / n0)^-2, G_d(n0) = 16e-6 4^k m^3 (ISO 8608)."""
    return 16e-6 * 4.0 ** 'ABCDEFGH'.index(iso_class) * (n / 0.1) ** -2


@pytest.mark.parametrize('iso_class', ['A', 'C', 'H'])
def test_whole_period_periodogram_is_the_iso_psd(iso_class):
    """Over its period the road's one-sided periodogram is G_d(n) in the band, 0 outside."""
    road = iso8608_road(iso_class, 1.0, 7)
    heights = road.values[:-1]  # the 1 cm grid over one period, speed 1: time = distance
    spectrum = np.fft.rfft(heights)
    n = np.arange(spectrum.size) / ISO_PERIOD
    dx = ISO_PERIOD / ISO_SAMPLES
    periodogram = 2.0 * np.abs(spectrum) ** 2 * dx / ISO_SAMPLES
    band = (n >= ISO_BAND[0]) & (n <= ISO_BAND[1])
    np.testing.assert_allclose(periodogram[band], iso_psd(n[band], iso_class), rtol=1e-9)
    outside = ~band
    outside[0] = False  # the mean (the road starts at 0)
    assert np.max(periodogram[outside]) < 1e-12 * iso_psd(ISO_BAND[1], iso_class)


def test_ten_second_runs_recover_the_psd_within_the_stated_tolerance():
    """
    Recover G_d from 10 s runs at 20 m/s (200 m) sampled at 1 kHz, seeds 1 to 8.

    Welch's PSD (41 m segments) over octave bands 0.05 to 1.6 cycles/m: the mean over the
    seeds within 15 % of G_d, each seed within 70 % (the scatter of a 200 m estimate: the
    lowest band holds eight Welch bins of five segments).
    """
    speed, rate = 20.0, 1000.0
    times = np.arange(0, 10.0, 1.0 / rate)
    lows = 0.05 * 2.0 ** np.arange(5)
    ratios = []
    for seed in range(1, 9):
        heights = iso8608_road('C', speed, seed).heights(times)
        n, psd = signal.welch(heights, fs=rate / speed, nperseg=2048, detrend='linear')
        bands = [(n >= low) & (n < 2 * low) for low in lows]
        ratios.append([np.mean(psd[b]) / np.mean(iso_psd(n[b], 'C')) for b in bands])
    ratios = np.array(ratios)
    assert np.all(np.abs(ratios - 1.0) < 0.7), ratios
    assert np.all(np.abs(ratios.mean(axis=0) - 1.0) < 0.15), ratios.mean(axis=0)


def test_same_seed_same_road_on_every_machine():
    """The phases are PCG64's raw 64-bit stream: pinned values; another seed, another road."""
    frequency, amplitude, phase = iso8608_spectrum('C', 1)
    assert frequency[0] == pytest.approx(15 / ISO_PERIOD) and frequency.size == 3695
    assert phase[:3] == pytest.approx([PINNED_PHASES[0], PINNED_PHASES[1], PINNED_PHASES[2]],
                                      abs=1e-12)
    first, again = iso8608_road('C', 20.0, 1), iso8608_road('C', 20.0, 1)
    times = np.linspace(0.0, 10.0, 1001)
    np.testing.assert_array_equal(first.heights(times), again.heights(times))
    other = iso8608_road('C', 20.0, 2).heights(times)
    assert np.max(np.abs(other - first.heights(times))) > 1e-3
    assert first.height(0.0) == 0.0


# phases of seed 1's first three components (2 pi b / 2^64, b = PCG64(1).random_raw(3))
PINNED_PHASES = [2 * math.pi * b / 2.0 ** 64 for b in (
    9441442522235856127, 17532960557476522086, 2659275481604167885)]


def test_interpolant_is_the_sum_of_cosines():
    """Between the 1 cm knots the Hermite road is within 3e-7 of its RMS of the sum of cosines."""
    road = iso8608_road('C', 1.0, 3)
    frequency, amplitude, phase = iso8608_spectrum('C', 3)
    x = np.random.default_rng(0).uniform(0.0, 200.0, 50)
    exact = (amplitude * np.cos(2 * math.pi * np.outer(x, frequency) + phase)).sum(axis=1) \
        - (amplitude * np.cos(phase)).sum()
    slope = -(amplitude * 2 * math.pi * frequency
              * np.sin(2 * math.pi * np.outer(x, frequency) + phase)).sum(axis=1)
    rms = np.sqrt(np.mean(road.values ** 2))  # 19 mm
    np.testing.assert_allclose(road.heights(x), exact, rtol=0, atol=3e-7 * rms)
    np.testing.assert_allclose([road.height(v) for v in x], exact, rtol=0, atol=3e-7 * rms)
    np.testing.assert_allclose([road.rate(v) for v in x], slope,
                               atol=1e-3 * np.max(np.abs(slope)))


# ISO 2631-1:1997 Table 3, W_k (x 1000) at the one-third-octave frequencies [Hz].
WK_TABLE = {0.1: 31.2, 0.2: 121, 0.5: 418, 1.0: 482, 2.0: 531, 4.0: 967, 5.0: 1039,
            6.3: 1054, 8.0: 1036, 10.0: 988, 16.0: 768, 31.5: 405, 63.0: 186}


def test_wk_is_the_standard_weighting():
    """|W_k| within 2 % of the standard's table from 0.1 to 63 Hz."""
    frequencies = np.array(list(WK_TABLE))
    np.testing.assert_allclose(wk_response(frequencies) * 1000.0, list(WK_TABLE.values()),
                               rtol=0.02)


def test_weighted_sine_has_the_table_gain():
    """A 4 Hz sine at 1 kHz through the digital W_k keeps |W_k(4 Hz)| of its RMS (1 %)."""
    rate = 1000.0
    t = np.arange(0, 20.0, 1 / rate)
    weighted = weight_wk(np.sin(2 * math.pi * 4.0 * t), rate)[int(5 * rate):]
    assert np.sqrt(np.mean(weighted ** 2)) * math.sqrt(2) == pytest.approx(0.967, rel=0.01)
