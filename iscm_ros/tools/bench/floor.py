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
The C reference publisher (``floor.c``, shipped next to this module), built at bench time.

It publishes iscm_node's seven typed messages through rcl on a ``clock_nanosleep``
loop: what the middleware costs with no Python at all, the floor a node's CPU is
read against.  :func:`build_floor` compiles it with the C compiler on ``PATH`` (``$CC``,
else ``cc``) against the rcl headers and libraries of this ROS installation (the ROS
wheels of the venv, or an ``AMENT_PREFIX_PATH`` install); without a compiler or
headers it says why, and the bench leaves the row out.
"""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
import sys
import sysconfig
from typing import NamedTuple, Optional, Sequence

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'floor.c')
#: Libraries floor.c calls into directly.
LIBRARIES = ('rcl', 'rcutils', 'rmw', 'rosidl_runtime_c', 'sensor_msgs__rosidl_generator_c',
             'sensor_msgs__rosidl_typesupport_c', 'std_msgs__rosidl_generator_c',
             'std_msgs__rosidl_typesupport_c')


class FloorBuild(NamedTuple):
    """The built program, or None and why not."""

    executable: Optional[str]
    reason: str


def _ros_prefix() -> Optional[str]:
    """Return the first prefix holding include/rcl/rcl/rcl.h: this venv, then AMENT's."""
    prefixes = [sys.prefix] + [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(
        os.pathsep) if p]
    for prefix in prefixes:
        if os.path.isfile(os.path.join(prefix, 'include', 'rcl', 'rcl', 'rcl.h')):
            return prefix
    return None


def compile_command(compiler: str, prefix: str, output: str) -> list[str]:
    """Return the compiler command line of floor.c against the ROS install at ``prefix``."""
    include = sorted(glob.glob(os.path.join(prefix, 'include', '*', '')))
    lib = os.path.join(prefix, 'lib')
    # The ROS wheels keep their bundled libraries in site-packages/<wheel>.libs and some
    # of their libraries link libpython: both go on the run path (RPATH, so that the
    # libraries' own dependencies find them too).
    run_path = [lib] + sorted(glob.glob(os.path.join(sysconfig.get_paths()['purelib'],
                                                     '*.libs')))
    python = []
    libdir, library = sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var(
        'LDLIBRARY') or ''
    if libdir and library.endswith('.so') and os.path.isfile(os.path.join(libdir, library)):
        run_path.append(libdir)
        python = [f'-L{libdir}', '-l' + library[len('lib'):-len('.so')]]
    return ([compiler, '-O2', '-o', output, SOURCE] + [f'-I{d}' for d in include]
            + [f'-L{lib}', '-Wl,--disable-new-dtags']
            + [f'-Wl,-rpath,{d}' for d in run_path]
            # Their indirect dependencies resolve at run time through that path.
            + ['-Wl,--allow-shlib-undefined', '-Wl,--no-as-needed'] + python
            + [f'-l{name}' for name in LIBRARIES] + ['-lm'])


def build_floor(directory: str) -> FloorBuild:
    """Compile floor.c into ``directory``; the executable, or None and the reason."""
    compiler = shutil.which(os.environ.get('CC', 'cc'))
    if compiler is None:
        return FloorBuild(None, f'no C compiler ({os.environ.get("CC", "cc")}) on PATH')
    if not os.path.isfile(SOURCE):
        return FloorBuild(None, f'{SOURCE} is not installed')
    prefix = _ros_prefix()
    if prefix is None:
        return FloorBuild(None, 'no rcl headers (include/rcl/rcl/rcl.h) in this venv or '
                                'AMENT_PREFIX_PATH')
    output = os.path.join(directory, 'iscm_bench_floor')
    try:
        result = subprocess.run(compile_command(compiler, prefix, output),
                                capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as error:
        return FloorBuild(None, f'{compiler} failed: {error}')
    if result.returncode != 0:
        errors = [line for line in result.stderr.splitlines() if 'error' in line]
        return FloorBuild(None, f'{compiler} failed on floor.c: '
                                + ('; '.join(errors[:3]) or result.stderr.strip()[-300:]))
    return FloorBuild(output, f'built with {compiler} against {prefix}')


def floor_command(executable: str, rate: float, depth: int, joint_states_topic: str,
                  joint_names: Sequence[str], float_topics: Sequence[str]) -> list[str]:
    """Return the command line of the built program (see floor.c)."""
    return [executable, repr(float(rate)), str(depth), joint_states_topic,
            ','.join(joint_names)] + list(float_topics)
