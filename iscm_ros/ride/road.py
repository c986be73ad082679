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
Road height under the wheel as a function of time: flat, step, bump, sine, ISO 8608, CSV.

Every road has ``height(t)`` and ``rate(t)`` (scalars, for the integrator),
``heights(t)`` (arrays, for the outputs) and ``breakpoints`` (times where the height or
its rate jumps: the integrator restarts there).  ROS-free.

* ``step``: 0 before ``start``, ``height`` from it (a jump; its rate is taken as 0).
* ``bump``: r = height / 2 (1 - cos(2 pi x / length)) for 0 <= x <= length, else 0,
  x = speed (t - start).
* ``sine``: r = amplitude sin(2 pi frequency t).
* ``iso8608``: a sum of cosines r(x) = sum_k A_k cos(2 pi n_k x + phi_k) - r(0) at the
  spatial frequencies n_k = k / X of the band 0.011 <= n_k <= 2.83 cycles/m, X =
  :data:`ISO_PERIOD` m, A_k = sqrt(2 G_d(n_k) / X) with G_d(n) = G_d(n0) (n / n0)^-2,
  G_d(n0) = 16e-6 4^k m^3 (k = 0 for class A ... 7 for H), n0 = 0.1 cycles/m.  The
  phases are phi_k = 2 pi b_k / 2^64 from the raw 64-bit outputs b_k of NumPy's PCG64
  bit generator seeded with ``seed`` (the raw stream is fixed by its algorithm, so the
  same seed gives the same road on every machine and NumPy version), one per component
  in ascending n.  It is evaluated exactly at x_j = j X / N by an inverse real FFT (N =
  :data:`ISO_SAMPLES`, a 1 cm grid), height and slope, and between the samples by the
  cubic Hermite interpolant of both (within 2.3e-9 m of the sum of cosines for class
  C, 1.2e-7 of its RMS height, measured in test/ride/test_ride_road.py).  The road
  repeats after X = 1310.72 m (65 s at 20 m/s).
* ``csv``: a file with the header ``time,height`` [s, m] or ``distance,height`` [m, m]
  (distance at ``road.speed``); the first column strictly increasing from <= 0,
  interpolated by a not-a-knot cubic spline (scipy) whose values and slopes are held
  in the same Hermite form.  A run must end within the file.
"""

from __future__ import annotations

import bisect
import math
from typing import Sequence

from iscm_ros.ride.params import ISO_CLASSES, RideError, RoadSpec
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
#: ISO 8608 band [cycles/m] and reference spatial frequency.
ISO_BAND = (0.011, 2.83)
ISO_REFERENCE_FREQUENCY = 0.1
#: G_d(n0) of class A [m^3]; each class up multiplies it by 4.
ISO_CLASS_A = 16.0e-6
#: Samples of the ISO road over its period, and the period [m] (1 cm grid).
ISO_SAMPLES = 2 ** 17
ISO_PERIOD = ISO_SAMPLES * 0.01


class Road:
    """A road height r(t) [m] and its rate [m/s]."""

    breakpoints: tuple[float, ...] = ()
    """Times [s] where r or r' jumps."""

    def height(self, time: float) -> float:
        """Return r(t) [m]."""
        raise NotImplementedError

    def rate(self, time: float) -> float:
        """Return dr/dt [m/s]."""
        raise NotImplementedError

    def heights(self, times: Array) -> Array:
        """Return r at each of ``times`` (an array)."""
        return np.array([self.height(float(t)) for t in np.ravel(times)]).reshape(
            np.shape(times))

    def end_time(self) -> float:
        """Return the last time [s] the road is defined at (inf: everywhere)."""
        return math.inf


class FlatRoad(Road):
    """r = 0."""

    def height(self, time: float) -> float:
        """Return 0."""
        return 0.0

    def rate(self, time: float) -> float:
        """Return 0."""
        return 0.0

    def heights(self, times: Array) -> Array:
        """Return zeros."""
        return np.zeros(np.shape(times))


class ConstantRoad(Road):
    """r = ``height`` + ``rate`` (t - ``time``): a held input (e.g. one node tick)."""

    def __init__(self, height: float, rate: float = 0.0, time: float = 0.0) -> None:
        self._height, self._rate, self._time = float(height), float(rate), float(time)

    def height(self, time: float) -> float:
        """Return the held height plus its rate times the time since ``time``."""
        return self._height + self._rate * (time - self._time)

    def rate(self, time: float) -> float:
        """Return the held rate."""
        return self._rate

    def heights(self, times: Array) -> Array:
        """Vectorised :meth:`height`."""
        return self._height + self._rate * (np.asarray(times, dtype=np.float64) - self._time)


class StepRoad(Road):
    """r = 0 before ``start``, ``rise`` from it."""

    def __init__(self, rise: float, start: float) -> None:
        self.rise, self.start = rise, start
        self.breakpoints = (start,)

    def height(self, time: float) -> float:
        """Return the step height at ``time``."""
        return self.rise if time >= self.start else 0.0

    def rate(self, time: float) -> float:
        """Return 0 (the jump's impulse is not modelled)."""
        return 0.0

    def heights(self, times: Array) -> Array:
        """Vectorised :meth:`height`."""
        return np.where(np.asarray(times) >= self.start, self.rise, 0.0)


class BumpRoad(Road):
    """One cosine bump: r = height / 2 (1 - cos 2 pi x / length), x = speed (t - start)."""

    def __init__(self, peak: float, length: float, speed: float, start: float) -> None:
        self.peak, self.length, self.speed, self.start = peak, length, speed, start
        self.breakpoints = (start, start + length / speed)
        self._wavenumber = 2.0 * math.pi / length

    def height(self, time: float) -> float:
        """Return the bump height at ``time``."""
        x = self.speed * (time - self.start)
        if not 0.0 <= x <= self.length:
            return 0.0
        return 0.5 * self.peak * (1.0 - math.cos(self._wavenumber * x))

    def rate(self, time: float) -> float:
        """Return dr/dt at ``time``."""
        x = self.speed * (time - self.start)
        if not 0.0 <= x <= self.length:
            return 0.0
        return 0.5 * self.peak * self._wavenumber * self.speed * math.sin(self._wavenumber * x)

    def heights(self, times: Array) -> Array:
        """Vectorised :meth:`height`."""
        x = self.speed * (np.asarray(times, dtype=np.float64) - self.start)
        inside = (x >= 0.0) & (x <= self.length)
        return np.where(inside, 0.5 * self.peak * (1.0 - np.cos(self._wavenumber * x)), 0.0)


class SineRoad(Road):
    """r = amplitude sin(2 pi frequency t)."""

    def __init__(self, amplitude: float, frequency: float) -> None:
        self.amplitude, self.omega = amplitude, 2.0 * math.pi * frequency

    def height(self, time: float) -> float:
        """Return the height at ``time``."""
        return self.amplitude * math.sin(self.omega * time)

    def rate(self, time: float) -> float:
        """Return dr/dt at ``time``."""
        return self.amplitude * self.omega * math.cos(self.omega * time)

    def heights(self, times: Array) -> Array:
        """Vectorised :meth:`height`."""
        return self.amplitude * np.sin(self.omega * np.asarray(times, dtype=np.float64))


class HermiteRoad(Road):
    """
    A cubic Hermite interpolant of heights and slopes at knots in distance.

    ``knots`` [m] strictly increasing, ``values`` [m], ``slopes`` [m/m]; distance =
    ``speed`` t (speed 1: the knots are times).  ``period`` > 0 repeats the profile.
    """

    def __init__(self, knots: Array, values: Array, slopes: Array, speed: float,
                 period: float = 0.0) -> None:
        self.knots = np.asarray(knots, dtype=np.float64)
        self.values = np.asarray(values, dtype=np.float64)
        self.slopes = np.asarray(slopes, dtype=np.float64)
        self.speed, self.period = speed, period
        step = np.diff(self.knots)
        # a uniform grid is located by a division (knots from arange * step vary by ulps)
        self._uniform = bool(np.allclose(step, step[0], rtol=1e-9, atol=0.0))
        self._step = float(step[0])
        self._inverse_step = 1.0 / self._step
        self._last = self.knots.size - 2
        self._knots, self._values = self.knots.tolist(), self.values.tolist()
        self._slopes = self.slopes.tolist()

    def end_time(self) -> float:
        """Return the last time the profile covers (inf when periodic)."""
        return math.inf if self.period else float(self.knots[-1]) / self.speed

    def _locate(self, time: float) -> tuple[int, float, float]:
        x = self.speed * time
        if self.period:
            x = math.fmod(x, self.period)
            if x < 0.0:
                x += self.period
        if self._uniform:
            index = int((x - self._knots[0]) * self._inverse_step)
        else:
            index = bisect.bisect_right(self._knots, x) - 1
        index = min(max(index, 0), self._last)
        start = self._knots[index]
        width = self._knots[index + 1] - start
        return index, (x - start) / width, width

    def height(self, time: float) -> float:
        """Return the interpolated height at ``time``."""
        index, s, width = self._locate(time)
        v, w = self._values, self._slopes
        s2 = s * s
        s3 = s2 * s
        return ((2.0 * s3 - 3.0 * s2 + 1.0) * v[index] + (s3 - 2.0 * s2 + s) * width * w[index]
                + (3.0 * s2 - 2.0 * s3) * v[index + 1] + (s3 - s2) * width * w[index + 1])

    def rate(self, time: float) -> float:
        """Return dr/dt at ``time``."""
        index, s, width = self._locate(time)
        v, w = self._values, self._slopes
        s2 = s * s
        slope = ((6.0 * s2 - 6.0 * s) * (v[index] - v[index + 1]) / width
                 + (3.0 * s2 - 4.0 * s + 1.0) * w[index] + (3.0 * s2 - 2.0 * s) * w[index + 1])
        return slope * self.speed

    def heights(self, times: Array) -> Array:
        """Vectorised :meth:`height`."""
        x = self.speed * np.asarray(times, dtype=np.float64)
        if self.period:
            x = np.mod(x, self.period)
        index = np.clip(np.searchsorted(self.knots, x, side='right') - 1, 0,
                        self.knots.size - 2)
        width = self.knots[index + 1] - self.knots[index]
        s = (x - self.knots[index]) / width
        s2, s3 = s * s, s * s * s
        return ((2.0 * s3 - 3.0 * s2 + 1.0) * self.values[index]
                + (s3 - 2.0 * s2 + s) * width * self.slopes[index]
                + (3.0 * s2 - 2.0 * s3) * self.values[index + 1]
                + (s3 - s2) * width * self.slopes[index + 1])


def iso8608_spectrum(iso_class: str, seed: int) -> tuple[Array, Array, Array]:
    """Return the ISO 8608 components: frequencies [cycles/m], amplitudes [m], phases [rad]."""
    k = ISO_CLASSES.index(iso_class)
    index = np.arange(1, ISO_SAMPLES // 2)
    frequency = index / ISO_PERIOD
    band = (frequency >= ISO_BAND[0]) & (frequency <= ISO_BAND[1])
    frequency = frequency[band]
    psd = ISO_CLASS_A * 4.0 ** k * (frequency / ISO_REFERENCE_FREQUENCY) ** -2
    amplitude = np.sqrt(2.0 * psd / ISO_PERIOD)
    raw = np.random.PCG64(seed).random_raw(frequency.size)
    phase = 2.0 * math.pi * (raw.astype(np.float64) / 2.0 ** 64)
    return frequency, amplitude, phase


def iso8608_road(iso_class: str, speed: float, seed: int) -> HermiteRoad:
    """Build the ISO 8608 road of ``iso_class`` at ``speed`` [m/s] from ``seed``."""
    frequency, amplitude, phase = iso8608_spectrum(iso_class, seed)
    bins = np.rint(frequency * ISO_PERIOD).astype(np.int64)
    spectrum = np.zeros(ISO_SAMPLES // 2 + 1, dtype=np.complex128)
    spectrum[bins] = 0.5 * ISO_SAMPLES * amplitude * np.exp(1j * phase)
    heights = np.fft.irfft(spectrum, ISO_SAMPLES)
    slope_spectrum = np.zeros_like(spectrum)
    slope_spectrum[bins] = spectrum[bins] * (2j * math.pi * frequency)
    slopes = np.fft.irfft(slope_spectrum, ISO_SAMPLES)
    heights = heights - heights[0]
    knots = np.arange(ISO_SAMPLES + 1) * (ISO_PERIOD / ISO_SAMPLES)
    return HermiteRoad(knots, np.append(heights, heights[0]), np.append(slopes, slopes[0]),
                       speed, period=ISO_PERIOD)


def read_road_csv(path: str, speed: float) -> HermiteRoad:
    """Read a ``time,height`` or ``distance,height`` CSV road; raise RideError naming it."""
    label = f'road.file = {path!r}'
    try:
        with open(path, encoding='utf-8') as stream:
            header = stream.readline().strip().replace(' ', '')
            rows = [line for line in stream.read().splitlines() if line.strip()]
    except OSError as error:
        raise RideError(f'{label}: cannot read ({error.strerror or error})') from None
    if header not in ('time,height', 'distance,height'):
        raise RideError(f'{label}: header {header!r}: must be time,height [s, m] or '
                        'distance,height [m, m]')
    try:
        table = np.array([[float(v) for v in row.split(',')] for row in rows])
    except ValueError as error:
        raise RideError(f'{label}: {error}: every row must be two numbers') from None
    if table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 2:
        raise RideError(f'{label}: needs at least two rows of two numbers')
    if not np.all(np.isfinite(table)):
        raise RideError(f'{label}: every value must be finite')
    first = header.split(',')[0]
    if not np.all(np.diff(table[:, 0]) > 0.0) or table[0, 0] > 0.0:
        raise RideError(f'{label}: the {first} column must increase strictly from <= 0')
    if np.max(np.abs(table[:, 1])) > 1.0:
        raise RideError(f'{label}: heights must be within +-1.0 m')
    from scipy.interpolate import CubicSpline
    spline = CubicSpline(table[:, 0], table[:, 1])
    return HermiteRoad(table[:, 0], table[:, 1], spline(table[:, 0], 1),
                       1.0 if first == 'time' else speed)


def build_road(spec: RoadSpec) -> Road:
    """Build the road of a validated ``road.*`` section."""
    if spec.profile == 'step':
        return StepRoad(spec.height, spec.start)
    if spec.profile == 'bump':
        return BumpRoad(spec.height, spec.length, spec.speed, spec.start)
    if spec.profile == 'sine':
        return SineRoad(spec.amplitude, spec.frequency)
    if spec.profile == 'iso8608':
        return iso8608_road(spec.iso_class, spec.speed, spec.seed)
    if spec.profile == 'csv':
        return read_road_csv(spec.file, spec.speed)
    return FlatRoad()


def check_covers(road: Road, duration: float, label: str = '--duration') -> None:
    """Refuse a run longer than the road (a CSV road ends at its last row)."""
    end = road.end_time()
    if duration > end:
        raise RideError(f'{label} = {duration!r} s: the road ends at t = {end!r} s '
                        '(road.file)')


__all__: Sequence[str] = (
    'BumpRoad', 'build_road', 'check_covers', 'ConstantRoad', 'FlatRoad', 'HermiteRoad',
    'iso8608_road', 'iso8608_spectrum', 'read_road_csv', 'Road', 'SineRoad', 'StepRoad')
