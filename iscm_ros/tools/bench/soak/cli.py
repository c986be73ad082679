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

"""The soak's command line: ``iscm-bench --soak SECONDS [--soak-node ...] ...``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Optional

from iscm_ros.tools.bench.arguments import positive, publish_rate
from iscm_ros.tools.bench.soak.flood import FLOOD_RATE_HZ
from iscm_ros.tools.bench.soak.report import format_report
from iscm_ros.tools.bench.soak.run import run_soak
from iscm_ros.tools.bench.soak.targets import ISCM_TARGET, NODE_TARGETS, TARGETS


def build_parser() -> argparse.ArgumentParser:
    """Build the soak's argument parser (``iscm-bench --soak SECONDS ...``)."""
    package_doc = sys.modules['iscm_ros.tools.bench.soak'].__doc__ or ''
    parser = argparse.ArgumentParser(
        prog='iscm-bench --soak', description=package_doc.strip().split('\n\n', 1)[0])
    parser.add_argument('--soak', type=positive, required=True, metavar='SECONDS',
                        help='seconds measured after the warm-up')
    parser.add_argument('--soak-node', choices=NODE_TARGETS, default=ISCM_TARGET.name,
                        help='the node whose clock-driven loop is soaked (default '
                             f'{ISCM_TARGET.name}; macpherson_node: its shaker loop)')
    parser.add_argument('--soak-drive-flood', type=positive, nargs='?', const=FLOOD_RATE_HZ,
                        default=None, metavar='HZ',
                        help='soak iscm_node in drive.mode joint_state instead, driven by a '
                             f'JointState flood on drive_joint_states at HZ (default '
                             f'{FLOOD_RATE_HZ:g})')
    parser.add_argument('--rate', type=publish_rate, default=None,
                        help='publish_rate of the node [Hz] (default 1000; not with '
                             '--soak-drive-flood)')
    parser.add_argument('--warmup', type=float, default=30.0,
                        help='seconds before the measurement (default 30)')
    parser.add_argument('--sample-period', type=positive, default=1.0,
                        help='seconds between samples (default 1)')
    parser.add_argument('--rss-only', action='store_true',
                        help='run the installed node untraced; RSS only')
    parser.add_argument('--top', action='store_true',
                        help="list the Python heap's largest growths by source line")
    parser.add_argument('--frames', type=int, default=1,
                        help='call-stack depth of the traced allocations (default 1)')
    parser.add_argument('--params-file', default=None,
                        help='parameter file of the node (default: its defaults)')
    parser.add_argument('--json', action='store_true', help='print JSON instead of the table')
    return parser


def conflict(args: argparse.Namespace) -> Optional[str]:
    """Return why the options contradict each other, None when they do not."""
    if args.top and args.rss_only:
        return '--top needs the traced node (not --rss-only)'
    if args.soak_drive_flood is not None and args.rate is not None:
        return ("--rate is the clock loop's publish_rate; the flood's input rate is "
                '--soak-drive-flood HZ')
    if args.soak_drive_flood is not None and args.soak_node != ISCM_TARGET.name:
        return f'--soak-drive-flood drives {ISCM_TARGET.name}, not {args.soak_node}'
    return None


def main(argv: Optional[list[str]] = None) -> int:
    """Run one soak; print its table; 1 when the measurement failed."""
    args = build_parser().parse_args(argv)
    reason = conflict(args)
    if reason:
        print(f'iscm-bench --soak: {reason}', file=sys.stderr)
        return 2
    if args.soak_drive_flood is not None:
        target, rate = TARGETS['iscm_node_flood'], args.soak_drive_flood
    else:
        target, rate = TARGETS[args.soak_node], args.rate or 1000.0
    result = run_soak(args.soak, rate, args.warmup, args.sample_period,
                      trace_heap=not args.rss_only, top_frames=args.top,
                      frames=args.frames, params_file=args.params_file, target=target)
    print(json.dumps(result.to_dict(), indent=2) if args.json else format_report(result))
    return 1 if result.error else 0
