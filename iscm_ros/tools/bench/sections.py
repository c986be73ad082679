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
The parts of the report: each measures into ``report[key]`` and turns that into rows.

A new part (say a second node, or a soak run) is one more :class:`Section` in
:data:`SECTIONS`: its ``measure(settings)`` returns JSON-ready data, its ``rows(data)``
the table rows (:func:`~iscm_ros.tools.bench.targets.make_row`), and its
``errors(data)`` one line per measurement that failed (exit status 1).
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

from iscm_ros.tools.bench.drive import drive_errors, drive_rows, measure_drive
from iscm_ros.tools.bench.kinematics import bench_kinematics
from iscm_ros.tools.bench.node_run import measure_nodes
from iscm_ros.tools.bench.ride import measure_ride, ride_errors, ride_rows
from iscm_ros.tools.bench.suspension import measure_suspension, suspension_errors, suspension_rows
from iscm_ros.tools.bench.targets import kinematics_rows, node_errors, node_rows, Row
from iscm_ros.tools.bench.typed import measure_typed, typed_errors, typed_notes, typed_rows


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


SECTIONS = (
    Section('kinematics', lambda settings: bench_kinematics(), kinematics_rows),
    Section('nodes', measure_nodes, node_rows, node_errors),
    Section('suspension', measure_suspension, suspension_rows, suspension_errors),
    Section('typed', measure_typed, typed_rows, typed_errors, typed_notes),
    Section('drive', measure_drive, drive_rows, drive_errors),
    Section('ride', measure_ride, ride_rows, ride_errors),
)


def evaluate(report: dict[str, Any]) -> list[Row]:
    """List the table rows (also the JSON ``rows``) of every section in ``report``."""
    return [row for section in SECTIONS if section.key in report
            for row in section.rows(report[section.key])]


def errors(report: dict[str, Any]) -> list[str]:
    """List what could not be measured, over every section in ``report``."""
    return [line for section in SECTIONS if section.key in report
            for line in section.errors(report[section.key])]


def notes(report: dict[str, Any]) -> list[str]:
    """List the rows left out on purpose, over every section in ``report``."""
    return [line for section in SECTIONS if section.key in report
            for line in section.notes(report[section.key])]
