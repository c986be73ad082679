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

"""The soak's plain-text report: the samples, the slopes, the counts, the top growth."""

from __future__ import annotations

import sys

from iscm_ros.tools.bench.soak.result import SoakResult


def format_report(result: SoakResult) -> str:
    """Render a soak as plain text: the samples, the slopes, the counts, the top growth."""
    flooded = result.flood_rate_hz is not None
    drive = (f'driven by a {result.flood_rate_hz:g} Hz JointState flood' if flooded
             else f'at {result.rate_hz:g} Hz')
    out = [f'iscm soak: {result.node} ({" ".join(result.command[:1])}) {drive}, '
           f'{result.seconds:g} s after {result.warmup_s:g} s warm-up, '
           f'a subscriber on all {len(result.topics)} state topics; '
           f'Python {sys.version.split()[0]}']
    out += sample_table(result)
    if result.samples:
        out += summary_lines(result)
    if result.flood_summary:
        out.append(f'flood: {result.flood_summary.splitlines()[-1]}')
    for growth in result.top_growth:
        out.append(f'  {growth["size_diff"]:+9d} B {growth["count_diff"]:+6d} blocks  '
                   f'{growth["where"]}')
    if result.error:
        out.append(f'ERROR: {result.error}; stderr: {result.stderr_tail.strip()[-300:]}')
    return '\n'.join(out)


def _traced(result: SoakResult) -> bool:
    return bool(result.samples) and result.samples[0].heap_bytes is not None


def _missed_label(result: SoakResult) -> str:
    # Flooded, a gap in the output stamps is an input sample the node never published.
    return 'unpublished inputs' if result.flood_rate_hz is not None else 'missed ticks'


def sample_table(result: SoakResult) -> list[str]:
    """Return the header and a few samples spread over the run, as aligned lines."""
    traced = _traced(result)
    header = ['elapsed [s]', 'RSS [MiB]', 'messages', _missed_label(result)]
    if traced:
        header[2:2] = ['Python heap [MiB]', 'tracemalloc own [MiB]']
    lines = []
    for sample in result.rows():
        cells = [f'{sample.elapsed_s:.0f}', f'{sample.rss_kib / 1024:.2f}',
                 f'{sample.messages}', f'{sample.missed_ticks}']
        if traced:
            cells[2:2] = [f'{sample.heap_bytes / 2**20:.3f}',
                          f'{sample.tracemalloc_bytes / 2**20:.2f}']
        lines.append(cells)
    widths = [max(len(cells[i]) for cells in [header] + lines) for i in range(len(header))]
    return ['  '.join(c.rjust(w) for c, w in zip(cells, widths)) for cells in [header] + lines]


def summary_lines(result: SoakResult) -> list[str]:
    """Return the RSS and heap slopes and the counts of a soak with samples."""
    first, last = result.samples[0], result.samples[-1]
    flooded = result.flood_rate_hz is not None
    expected = last.elapsed_s * result.rate_hz
    out = [f'RSS {first.rss_kib / 1024:.2f} -> {last.rss_kib / 1024:.2f} MiB, '
           f'slope {result.rss_slope_kib_per_h:+.1f} KiB/h (Theil-Sen)']
    if _traced(result):
        out.append(f'Python heap {first.heap_bytes / 1024:.1f} -> '
                   f'{last.heap_bytes / 1024:.1f} KiB, slope '
                   f'{result.heap_slope_bytes_per_s:+.2f} B/s '
                   f'({result.heap_slope_bytes_per_s * 3.6:+.1f} KiB/h)')
    out.append(f'messages {result.messages} JointState (min of all topics '
               f'{min(result.topic_messages.values(), default=0)}; ~{expected:.0f} '
               f'{"inputs offered" if flooded else "expected"}), {_missed_label(result)} '
               f'{result.missed_ticks}; node CPU {result.cpu_cores:.3f} cores; load '
               f'average {" ".join(f"{value:.2f}" for value in result.load_average)}')
    return out
