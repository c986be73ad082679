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

"""The ``iscm-bench`` command line: options, one run over every section, exit status."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Optional

from iscm_ros.interface import EXECUTORS, MAX_PUBLISH_RATE
from iscm_ros.tools.bench import soak
from iscm_ros.tools.bench.arguments import positive
from iscm_ros.tools.bench.cpu import machine_info
from iscm_ros.tools.bench.files import baseline_command, default_params_file, node_command
from iscm_ros.tools.bench.sections import errors, evaluate, SECTIONS
from iscm_ros.tools.bench.table import format_table


def _rates(text: str) -> list[float]:
    try:
        rates = [float(part) for part in text.split(',') if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected e.g. 1000,5000') from None
    if not rates or any(not 0.0 < rate <= MAX_PUBLISH_RATE for rate in rates):
        raise argparse.ArgumentTypeError(
            f'{text!r}: rates must be in (0, {MAX_PUBLISH_RATE:g}] Hz')
    return rates


def _sections(text: str) -> list[str]:
    keys = [part.strip() for part in text.split(',') if part.strip()]
    known = [section.key for section in SECTIONS]
    unknown = [key for key in keys if key not in known]
    if not keys or unknown:
        raise argparse.ArgumentTypeError(f'{text!r}: sections are {", ".join(known)}')
    return keys


def build_parser() -> argparse.ArgumentParser:
    """Build the iscm-bench argument parser."""
    package_doc = sys.modules['iscm_ros.tools.bench'].__doc__ or ''
    parser = argparse.ArgumentParser(
        prog='iscm-bench', description=package_doc.split('\n\n', 1)[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=positive, default=8.0,
                        help='seconds measured per node run, warm-up excluded (default 8)')
    parser.add_argument('--warmup', type=float, default=1.0,
                        help='seconds between the first message and the window (default 1)')
    parser.add_argument('--rates', type=_rates, default=[1000.0, 5000.0],
                        help='comma-separated publish rates [Hz] (default 1000,5000)')
    parser.add_argument('--executor', choices=EXECUTORS + ('both',), default='both',
                        help='executor(s) of iscm_node, one row each (default both)')
    parser.add_argument('--params-file', default=None,
                        help='parameter file of iscm_node and the baseline (default '
                             'config/iscm.yaml; macpherson_node reads config/macpherson.yaml)')
    parser.add_argument('--sections', type=_sections, default=[s.key for s in SECTIONS],
                        help='comma-separated sections to run, of '
                             f'{",".join(s.key for s in SECTIONS)} (default all)')
    parser.add_argument('--json', action='store_true', help='print JSON instead of the table')
    parser.add_argument('--strict', action='store_true',
                        help='exit with status 2 when a target fails')
    return parser


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Measure every section; return the report (settings, machine, sections, rows)."""
    params_file = args.params_file or default_params_file()
    executors = list(EXECUTORS) if args.executor == 'both' else [args.executor]
    settings = {'duration': args.duration, 'warmup': args.warmup, 'rates': args.rates,
                'sections': args.sections,
                'executors': executors, 'params_file': params_file,
                'node_command': node_command(), 'baseline_command': baseline_command()}
    report: dict[str, Any] = {'settings': settings, 'machine': machine_info()}
    for section in SECTIONS:
        if section.key in args.sections:
            report[section.key] = section.measure(settings)
    report['rows'] = evaluate(report)
    return report


def main(argv: Optional[list[str]] = None) -> int:
    """
    Entry point of ``iscm-bench``; ``--soak SECONDS`` runs the long-run memory soak.

    Every ``--soak*`` option (``--soak-node``, ``--soak-drive-flood``) is the soak's:
    ``iscm-bench --soak SECONDS --help`` lists them.
    """
    argv = sys.argv[1:] if argv is None else argv
    if any(arg.startswith('--soak') for arg in argv):
        return soak.main(argv)
    args = build_parser().parse_args(argv)
    report = run(args)
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=True))
    else:
        print(format_table(report))
    if errors(report):
        return 1
    if args.strict and any(row['pass'] is False for row in report['rows']):
        return 2
    return 0
