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
The parts of the report, in order: each measures into ``report[key]`` and gives rows.

A new part (say the ride node) is one module, ``bench/ride.py``, that ends with
``SECTION = Section('ride', measure, rows, errors)`` (:class:`~.section.Section`: its
``measure(settings)`` returns JSON-ready data, its ``rows(data)`` the table rows made with
:func:`~iscm_ros.tools.bench.targets.make_row`, its ``errors(data)`` one line per
measurement that failed, exit status 1), plus one line ``ride.SECTION,`` in
:data:`SECTIONS` (and ``ride`` in the import above it).  ``--sections`` and the JSON
follow.
"""

from __future__ import annotations

from typing import Any

from iscm_ros.tools.bench import drive, kinematics, node_run, suspension, typed
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import Row

SECTIONS: tuple[Section, ...] = (
    kinematics.SECTION,
    node_run.SECTION,
    suspension.SECTION,
    typed.SECTION,
    drive.SECTION,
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
