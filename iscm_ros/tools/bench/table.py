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

"""The report as one plain-text table."""

from __future__ import annotations

from typing import Any, Sequence

from iscm_ros.tools.bench.sections import errors, notes


def format_table(report: dict[str, Any]) -> str:
    """Render the one table as plain text."""
    machine = report['machine']
    header = ('section', 'subject', 'figure', 'value', 'unit', '/ baseline', 'target',
              'result')
    lines = [[row['section'], row['subject'], row['figure'], row['text'], row['unit'],
              '-' if row['ratio'] is None else f'{row["ratio"]:.2f}x',
              row['target'] or '-',
              '-' if row['pass'] is None else ('PASS' if row['pass'] else 'FAIL')]
             for row in report['rows']]
    widths = [max(len(str(cells[i])) for cells in [header] + lines) for i in range(len(header))]

    def render(cells: Sequence[str]) -> str:
        return '  '.join(str(c).ljust(w) for c, w in zip(cells, widths)).rstrip()

    out = [f'iscm-bench: {machine["nproc"]} CPU(s), {machine["cpu_model"]}, '
           f'Python {machine["python"]}, {machine["rmw"]}; '
           f'{report["settings"]["duration"]:g} s per node run after '
           f'{report["settings"]["warmup"]:g} s warm-up',
           render(header), render(['-' * w for w in widths])]
    out += [render(cells) for cells in lines]
    out += notes(report) + errors(report)
    passed = [row['pass'] for row in report['rows'] if row['pass'] is not None]
    out.append(f'targets: {sum(passed)}/{len(passed)} PASS')
    return '\n'.join(out)
