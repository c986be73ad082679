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
The parts of the report: every module of this package is one, found by listing it.

A section is one file here, ``bench/sections/<name>.py``, that ends with ``SECTION =
Section(key, measure, rows, errors, notes, order=...)`` (:class:`~..section.Section`):
``measure(settings)`` returns its JSON-ready data (``report[key]``), ``rows(data)`` its
table rows made with :func:`~iscm_ros.tools.bench.targets.make_row`, ``errors(data)`` one
line per measurement that could not be made (exit status 1), ``notes(data)`` one line
per row left out on purpose, ``order`` its place (kinematics 10, nodes 20, suspension 30,
typed 40, drive 50).  Nothing else is edited: :data:`SECTIONS`, ``--sections``, the table
and the JSON follow.  A module whose name starts with ``_`` is a private helper, not a
section; any other module without a ``SECTION`` is refused at import, by name.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Any, Iterable

from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import Row


def discover(package: str, path: Iterable[str]) -> tuple[Section, ...]:
    """
    Import every public module of ``package`` (found on ``path``), return its sections.

    Parameters
    ----------
    package : str
        The package's dotted name.
    path : iterable of str
        The package's ``__path__``.

    Returns
    -------
    tuple of Section
        One per module, sorted by ``order``, then ``key``.

    Raises
    ------
    ImportError
        A public module has no ``SECTION``, or two sections share a key.

    """
    found: dict[str, tuple[str, Section]] = {}
    for info in sorted(pkgutil.iter_modules(path), key=lambda info: info.name):
        if info.name.startswith('_'):
            continue
        module = importlib.import_module(f'{package}.{info.name}')
        section = getattr(module, 'SECTION', None)
        if not isinstance(section, Section):
            raise ImportError(f'{module.__name__}: a module of {package} must end with '
                              'SECTION = Section(...) (name it _<name> if it is a helper)')
        if section.key in found:
            raise ImportError(f'{module.__name__}: section key {section.key!r} is already '
                              f'that of {found[section.key][0]}')
        found[section.key] = (module.__name__, section)
    return tuple(sorted((section for _, section in found.values()),
                        key=lambda section: (section.order, section.key)))


#: Every section, in the order of the report.
SECTIONS: tuple[Section, ...] = discover(__name__, __path__)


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
