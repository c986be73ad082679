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
One part of the report: how it measures, and how its data becomes rows, errors and notes.

A section is one module of :mod:`iscm_ros.tools.bench.sections` (e.g. its ``drive.py``)
that ends with ``SECTION = Section(key, measure, rows, ..., order=...)``;
:data:`~iscm_ros.tools.bench.sections.SECTIONS` finds them and sorts them by ``order``.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

from iscm_ros.tools.bench.targets import Row


def _no_errors(data: Any) -> list[str]:
    return []


class Section(NamedTuple):
    """One part of the report and of the table."""

    key: str
    """Where its data goes in the report (and the JSON)."""
    measure: Callable[[dict[str, Any]], Any]
    """``measure(settings) -> data``, the settings of the run (duration, rates, ...)."""
    rows: Callable[[Any], list[Row]]
    """``rows(data)``: its table rows."""
    errors: Callable[[Any], list[str]] = _no_errors
    """``errors(data)``: a line per measurement that could not be made."""
    notes: Callable[[Any], list[str]] = _no_errors
    """``notes(data)``: a line per row left out on purpose (e.g. no C compiler)."""
    order: int = 1000
    """Its place in the report, the table and ``--sections`` (smaller first; ties by key)."""
