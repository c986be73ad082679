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
What a soak measured: its samples, and their slopes (Theil-Sen) and totals.

After the warm-up the slopes are Theil-Sen estimates (the median of the pairwise slopes:
one allocator step or a garbage collection does not tilt them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Optional, Sequence

from iscm_ros.tools.bench.soak.targets import ISCM_TARGET
import numpy as np

#: Most samples a slope is estimated from (Theil-Sen costs O(n^2)).
_SLOPE_POINTS = 600


def theil_sen_slope(times: Sequence[float], values: Sequence[float]) -> float:
    """Return the median of the pairwise slopes of ``values`` over ``times`` (NaN: < 2)."""
    t = np.asarray(times, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if t.size < 2:
        return math.nan
    if t.size > _SLOPE_POINTS:
        keep = np.linspace(0, t.size - 1, _SLOPE_POINTS).round().astype(np.int64)
        t, v = t[keep], v[keep]
    i, j = np.triu_indices(t.size, k=1)
    dt = t[j] - t[i]
    usable = dt > 0.0
    return float(np.median((v[j] - v[i])[usable] / dt[usable]))


@dataclass
class SoakSample:
    """One sample; times from the end of the warm-up [s], counts since then."""

    elapsed_s: float
    rss_kib: int
    heap_bytes: Optional[int]
    tracemalloc_bytes: Optional[int]
    messages: int
    missed_ticks: int
    cpu_s: float


@dataclass
class SoakResult:
    """What a soak measured (``samples`` after the warm-up) and its slopes."""

    seconds: float
    rate_hz: float
    warmup_s: float
    command: list[str]
    node: str = ISCM_TARGET.name
    #: Input rate of the JointState flood [Hz] (None: the node's clock drives it).
    flood_rate_hz: Optional[float] = None
    #: The flood's own summary line (rows published, how late).
    flood_summary: str = ''
    topics: list[str] = field(default_factory=lambda: list(ISCM_TARGET.topics))
    #: The machine's 1, 5 and 15 min load averages at the end of the measurement.
    load_average: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    samples: list[SoakSample] = field(default_factory=list)
    topic_messages: dict[str, int] = field(default_factory=dict)
    top_growth: list[dict[str, Any]] = field(default_factory=list)
    error: Optional[str] = None
    stderr_tail: str = ''

    @property
    def rss_slope_kib_per_h(self) -> float:
        """Return the slope of the RSS after the warm-up (Theil-Sen) [KiB/h]."""
        return 3600.0 * theil_sen_slope([s.elapsed_s for s in self.samples],
                                        [s.rss_kib for s in self.samples])

    @property
    def heap_slope_bytes_per_s(self) -> float:
        """Return the Theil-Sen slope of the traced heap after the warm-up [B/s] (NaN: none)."""
        traced = [s for s in self.samples if s.heap_bytes is not None]
        return theil_sen_slope([s.elapsed_s for s in traced], [s.heap_bytes for s in traced])

    @property
    def messages(self) -> int:
        """Return the JointState messages received after the warm-up."""
        return self.samples[-1].messages if self.samples else 0

    @property
    def missed_ticks(self) -> int:
        """Return the ticks missing from the JointState stream after the warm-up."""
        return self.samples[-1].missed_ticks if self.samples else 0

    @property
    def cpu_cores(self) -> float:
        """Return the node's CPU after the warm-up, as a fraction of one core."""
        if len(self.samples) < 2 or self.samples[-1].elapsed_s <= 0.0:
            return math.nan
        return self.samples[-1].cpu_s / self.samples[-1].elapsed_s

    def rows(self, count: int = 7) -> list[SoakSample]:
        """Return ``count`` samples evenly spread over the run (first and last included)."""
        if len(self.samples) <= count:
            return list(self.samples)
        picks = np.linspace(0, len(self.samples) - 1, count).round().astype(np.int64)
        return [self.samples[int(k)] for k in picks]

    def to_dict(self) -> dict[str, Any]:
        """Return everything as JSON-ready data, slopes included."""
        return {'node': self.node, 'seconds': self.seconds, 'rate_hz': self.rate_hz,
                'warmup_s': self.warmup_s, 'flood_rate_hz': self.flood_rate_hz,
                'flood_summary': self.flood_summary, 'topics': self.topics,
                'load_average': list(self.load_average),
                'command': self.command,
                'error': self.error,
                'rss_slope_kib_per_h': self.rss_slope_kib_per_h,
                'heap_slope_bytes_per_s': self.heap_slope_bytes_per_s,
                'messages': self.messages, 'missed_ticks': self.missed_ticks,
                'cpu_cores': self.cpu_cores,
                'topic_messages': self.topic_messages, 'top_growth': self.top_growth,
                'samples': [vars(sample) for sample in self.samples],
                'stderr_tail': self.stderr_tail}
