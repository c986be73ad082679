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
Recorded joints for ``iscm-replay``: a ``time,<position>`` CSV, read, written and scheduled.

A recording is one joint's position (SI) at strictly increasing times [s].  The file has the
header ``time,<position column>`` and one ``time,position`` row per sample; values are
written in their shortest exact form (``repr``), so a file read and written again is the
same file.  :func:`replay_rows` turns a recording into the offsets at which a player
publishes each row, once or in an endless loop.  Pure: no rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Iterator

import numpy as np
from numpy.typing import NDArray

TIME_COLUMN = 'time'

Array = NDArray[np.float64]


class RecordingError(ValueError):
    """A recording file that cannot be replayed: one line naming the file, line and reason."""


@dataclass(frozen=True)
class Recording:
    """One recorded joint: ``positions[k]`` (SI) at ``times[k]`` [s], times increasing."""

    column: str
    times: Array
    positions: Array

    @property
    def period(self) -> float:
        """Return the time from one pass's first row to the next pass's [s]."""
        span = float(self.times[-1] - self.times[0])
        return span + span / (self.times.size - 1)


def read_recording(path: str) -> Recording:
    """Read and check a ``time,<position>`` CSV; raise :class:`RecordingError` (one line)."""
    try:
        with open(path, encoding='utf-8') as stream:
            lines = stream.read().splitlines()
    except OSError as error:
        raise RecordingError(f'{path}: cannot read ({error.strerror})') from None
    header = [cell.strip() for cell in lines[0].split(',')] if lines else []
    if len(header) != 2 or header[0] != TIME_COLUMN or not header[1]:
        raise RecordingError(f'{path} line 1: header {lines[0] if lines else ""!r}: must be '
                             f'{TIME_COLUMN},<position column>')
    rows: list[tuple[float, float]] = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(',')
        try:
            row = (float(cells[0]), float(cells[1])) if len(cells) == 2 else None
        except ValueError:
            row = None
        if row is None:
            raise RecordingError(f'{path} line {number}: {line!r}: must be two numbers, '
                                 f'{header[0]},{header[1]}')
        if not (math.isfinite(row[0]) and math.isfinite(row[1])):
            raise RecordingError(f'{path} line {number}: {line!r}: must be finite')
        if rows and not row[0] > rows[-1][0]:
            raise RecordingError(f'{path} line {number}: time {row[0]!r} s not after '
                                 f'{rows[-1][0]!r} s: times must increase')
        rows.append(row)
    if len(rows) < 2:
        raise RecordingError(f'{path}: {len(rows)} row(s): a recording needs at least 2')
    times, positions = np.array(rows, dtype=np.float64).T
    return Recording(header[1], times, positions)


def write_recording(path: str, recording: Recording) -> None:
    """Write ``recording`` as CSV, every value in its shortest exact (repr) form."""
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(f'{TIME_COLUMN},{recording.column}\n')
        for time_s, position in zip(recording.times.tolist(), recording.positions.tolist()):
            stream.write(f'{time_s!r},{position!r}\n')


def replay_rows(recording: Recording, rate_scale: float = 1.0,
                loop: bool = False) -> Iterator[tuple[int, float]]:
    """
    Yield ``(offset_ns, position)`` of every row to publish, in order.

    offset = (t_k - t_0 + pass * period) / rate_scale, rounded to the nanosecond; one pass
    without ``loop``, endless with it.
    """
    offsets = (recording.times - recording.times[0]) / rate_scale
    positions = recording.positions.tolist()
    period_s = recording.period / rate_scale
    passes = 0
    while True:
        start_s = passes * period_s
        for offset_s, position in zip(offsets.tolist(), positions):
            yield round((start_s + offset_s) * 1e9), position
        passes += 1
        if not loop:
            return
