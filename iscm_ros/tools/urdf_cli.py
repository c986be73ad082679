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

"""The command line of ``iscm-urdf`` and ``macpherson-urdf``: parameter file in, URDF out."""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable, Mapping, Optional, Sequence

from iscm_ros.parameters import ConfigError, load_parameter_file
from iscm_ros.tools.cli import atomic_output


def urdf_main(prog: str, description: str, node_name: str, robot_name: str,
              build: Callable[[Mapping[str, Any], str], str],
              argv: Optional[Sequence[str]] = None) -> int:
    """
    Run ``prog``: print (or write) ``build(parameter values, robot name)``.

    The values are ``node_name``'s section of ``--params-file`` for ``--namespace`` (none
    without a file).  Returns 0 on success and 2, after one line on stderr, for a bad
    parameter file or an unwritable output.
    """
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument('--params-file', metavar='FILE',
                        help=f'ROS 2 parameter file, as given to {node_name}')
    parser.add_argument('--namespace', default='/', metavar='NS',
                        help='namespace of the node whose section of the file applies '
                             '(default: /)')
    parser.add_argument('--name', default=robot_name,
                        help=f'robot name (default: {robot_name})')
    parser.add_argument('--output', '-o', metavar='PATH',
                        help='write the URDF to PATH instead of stdout')
    args = parser.parse_args(argv)
    try:
        values = {}
        if args.params_file is not None:
            namespace = '/' + args.namespace.strip('/')
            values = load_parameter_file(args.params_file, node_name, namespace)
        text = build(values, args.name)
        if args.output is None:
            sys.stdout.write(text)
        else:
            with atomic_output(args.output) as partial, \
                    open(partial, 'w', encoding='utf-8') as stream:
                stream.write(text)
    except ConfigError as error:
        print(f'{prog}: error: {" ".join(str(error).split())}', file=sys.stderr)
        return 2
    except OSError as error:
        print(f'{prog}: error: cannot write {args.output!r}: {error.strerror}',
              file=sys.stderr)
        return 2
    return 0
