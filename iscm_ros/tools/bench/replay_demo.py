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

r"""
The replay demo, measured: macpherson_node following the shipped damper recording.

Usage (the figure and table of docs/replay.md)::

    python -m iscm_ros.tools.bench.replay_demo --params-file config/macpherson.yaml \
        --recording config/macpherson_damper_bump.csv --plot docs/images/replay_damper.png

macpherson_node (``drive.mode:=joint_state``, ``drive.joint:=strut_joint``) and
``iscm-replay`` of the recording run in their own processes on a random localhost-only
domain, as ``launch/replay.launch.py`` starts them; this process records the node's
``joint_states``, ``wheel_travel`` and ``camber_angle``.  Every row must come back once, in
order, its strut length unchanged (to 1e-9 m): the node publishes once per accepted sample.
The outputs are compared with the manoeuvre without the noise
(:mod:`iscm_ros.tools.damper_recording`: the model's wheel travel and camber at each time);
a Markdown table goes to stdout, the figure (strut length, wheel travel, camber against
time) to ``--plot``.  Exit status 1 when the demo fails, with one line saying why.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import subprocess
import sys
import tempfile
import time
from typing import Callable, Optional, Sequence

from iscm_ros.interface import JOINT_STATES_TOPIC, MACPHERSON_JOINT_NAMES
from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.suspension import MacPhersonCorner
from iscm_ros.tools.bench.files import macpherson_command, ros_environment
from iscm_ros.tools.bench.node_run import stop_process
from iscm_ros.tools.bench.recorder import Recorder
from iscm_ros.tools.damper_recording import bump_and_rebound, model_strut_lengths
from iscm_ros.tools.recording import read_recording, Recording
from iscm_ros.tools.replay import lossless_drive_overrides
from iscm_ros.tools.ros_env import random_domain_id
import numpy as np
from numpy.typing import NDArray

STRUT_JOINT = MACPHERSON_JOINT_NAMES[2]
OUTPUT_TOPICS = ('wheel_travel', 'camber_angle')
#: Depth of the demo's subscriptions (reliable): every row of the recording kept.
OUTPUT_DEPTH = 1000
#: The node follows the strut, as launch/replay.launch.py starts it: losing no row.
REPLAY_PARAMETERS = {'drive.mode': 'joint_state', 'drive.joint': STRUT_JOINT,
                     **lossless_drive_overrides()}
#: The strut length the node publishes is the one it was given (inverse, then forward).
STRUT_TOLERANCE_M = 1e-9
MM = 1e3
Array = NDArray[np.float64]


@dataclass(frozen=True)
class DemoOutputs:
    """What the node published for each row of the recording, in row order (SI)."""

    strut_length: Array
    wheel_travel: Array
    camber_angle: Array


def output_recorder(domain_id: int) -> tuple[Recorder, dict[str, list[float]]]:
    """Start a recorder of the node's strut length, wheel travel and camber, in order."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    recorder = Recorder(domain_id, 'iscm_replay_demo')
    values: dict[str, list[float]] = {topic: [] for topic in (JOINT_STATES_TOPIC,)
                                      + OUTPUT_TOPICS}
    recorder.subscribe(JointState, JOINT_STATES_TOPIC, lambda message: values[
        JOINT_STATES_TOPIC].append(message.position[2]), depth=OUTPUT_DEPTH)
    for topic in OUTPUT_TOPICS:
        recorder.subscribe(Float64, topic, lambda message, topic=topic: values[topic].append(
            message.data), depth=OUTPUT_DEPTH)
    return recorder.start(), values


def _wait(condition: Callable[[], bool], timeout: float, what: str,
          process: subprocess.Popen) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if process.poll() is not None:
            raise RuntimeError(f'the node exited while waiting for {what}')
        if time.monotonic() > deadline:
            raise RuntimeError(f'no {what} after {timeout:g} s')
        time.sleep(0.05)


def run_demo(params_file: str, recording_path: str, rows: int,
             timeout: float = 60.0) -> DemoOutputs:
    """Run the node and the replay once; return the node's outputs, one per row."""
    domain = random_domain_id()
    env = ros_environment(domain)
    recorder, values = output_recorder(domain)
    log = tempfile.TemporaryFile(mode='w+')  # a pipe could fill and block the node
    node = None
    try:
        arguments = ['--ros-args', '--params-file', params_file]
        for name, value in REPLAY_PARAMETERS.items():
            arguments += ['-p', f'{name}:={value}']
        node = subprocess.Popen(macpherson_command() + arguments, env=env,
                                stdout=subprocess.DEVNULL, stderr=log)
        _wait(lambda: recorder.publishers_found(values), timeout, "the node's publishers",
              node)
        time.sleep(0.5)  # discovered is not yet matched
        replay = subprocess.run(
            [sys.executable, '-m', 'iscm_ros.tools.replay', recording_path, '--joint',
             STRUT_JOINT, '--wait-subscribers', repr(timeout)],
            env=env, capture_output=True, text=True, timeout=timeout + 60.0)
        if replay.returncode != 0:
            raise RuntimeError(f'iscm-replay exited {replay.returncode}: '
                               f'{replay.stderr.strip()[-300:]}')
        deadline = time.monotonic() + 10.0
        while min(map(len, values.values())) < rows and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.2)  # anything beyond one output per row would arrive now
        counts = {topic: len(received) for topic, received in values.items()}
        if len(set(counts.values())) != 1:
            raise RuntimeError(f'{counts} outputs: not one per row on every topic')
        return DemoOutputs(*(np.array(values[topic])
                             for topic in (JOINT_STATES_TOPIC,) + OUTPUT_TOPICS))
    except RuntimeError as error:
        log.seek(0)
        raise RuntimeError(f'{error}; node stderr: {log.read().strip()[-1500:]}') from None
    finally:
        recorder.close()
        if node is not None:
            stop_process(node)
        log.close()


def model_outputs(corner: MacPhersonCorner, times: Array) -> tuple[Array, Array]:
    """Return the manoeuvre without noise: wheel travel [m] and camber [rad] at ``times``."""
    travel = bump_and_rebound(times)
    return travel, corner.states_at_wheel_travel(travel)['camber_angle']


def check_rows(recording: Recording, outputs: DemoOutputs) -> None:
    """Raise unless the node answered every row in order with its strut length."""
    if outputs.strut_length.size != recording.positions.size:
        answered = {int(np.argmin(np.abs(recording.positions - value)))
                    for value in outputs.strut_length}
        missing = sorted(set(range(recording.positions.size)) - answered)
        raise RuntimeError(f'{outputs.strut_length.size} outputs for '
                           f'{recording.positions.size} rows; rows without an output: '
                           f'{missing[:10]}')
    error = np.abs(outputs.strut_length - recording.positions)
    if not error.max() <= STRUT_TOLERANCE_M:
        row = int(error.argmax())
        raise RuntimeError(f'output {row}: strut_length {outputs.strut_length[row]!r} m, '
                           f'row {row} of the recording has {recording.positions[row]!r} m')


def summary_table(corner: MacPhersonCorner, recording: Recording,
                  outputs: DemoOutputs) -> str:
    """Return the Markdown table: peaks and camber of the node's output against the model."""
    travel, camber = model_outputs(corner, recording.times)
    rows = []
    for label, pick in (('peak bump', np.argmax), ('peak rebound', np.argmin)):
        node_k, model_k = int(pick(outputs.wheel_travel)), int(pick(travel))
        rows.append(f'| {label}: wheel_travel [mm] | {MM * outputs.wheel_travel[node_k]:+.2f} '
                    f'at {recording.times[node_k]:.3f} s | {MM * travel[model_k]:+.2f} at '
                    f'{recording.times[model_k]:.3f} s |')
        rows.append(f'| camber there [deg] | {math.degrees(outputs.camber_angle[node_k]):+.3f} '
                    f'| {math.degrees(camber[model_k]):+.3f} |')
    travel_error = outputs.wheel_travel - travel
    camber_error = outputs.camber_angle - camber
    rows.append(f'| RMS error wheel_travel [mm] | {MM * math.sqrt(np.mean(travel_error ** 2)):.3f}'
                f' | 0 |')
    rows.append(f'| RMS error camber [deg] | '
                f'{math.degrees(math.sqrt(np.mean(camber_error ** 2))):.4f} | 0 |')
    header = [f'| {recording.times.size} rows at {1.0 / np.mean(np.diff(recording.times)):.0f} '
              'Hz | macpherson_node, replayed | model, no noise |', '|---|---|---|']
    return '\n'.join(header + rows)


def draw(path: str, corner: MacPhersonCorner, recording: Recording,
         outputs: DemoOutputs) -> None:
    """Write the figure: strut length in, wheel travel and camber out, the errors, vs time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    travel, camber = model_outputs(corner, recording.times)
    strut = model_strut_lengths(corner, recording.times)
    figure = Figure(figsize=(7.0, 8.0), layout='constrained')
    FigureCanvasAgg(figure)
    axes = figure.subplots(4, 1, sharex=True)
    panels = (
        ('strut_length [mm]\n(input)', MM * recording.positions, MM * strut, 'recording'),
        ('wheel_travel [mm]', MM * outputs.wheel_travel, MM * travel, 'macpherson_node'),
        ('camber_angle [deg]', np.degrees(outputs.camber_angle), np.degrees(camber),
         'macpherson_node'),
    )
    for ax, (label, measured, model, source) in zip(axes, panels):
        ax.plot(recording.times, measured, '.', ms=2.5, color='tab:blue', label=source)
        ax.plot(recording.times, model, '-', lw=1.0, color='tab:orange',
                label='model, no noise')
        ax.set_ylabel(label)
    errors = axes[-1]
    errors.plot(recording.times, MM * (recording.positions - strut), '.', ms=2.5,
                color='tab:gray', label='strut_length noise (input)')
    errors.plot(recording.times, MM * (outputs.wheel_travel - travel), '.', ms=2.5,
                color='tab:blue', label='wheel_travel error (output)')
    errors.set_ylabel('minus model [mm]')
    errors.set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize='small')
    figure.suptitle(f'iscm-replay of {recording.times.size} strut lengths into macpherson_node',
                    fontsize='medium')
    figure.savefig(path, dpi=100)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the demo; print the table; write the figure; 1 when it fails."""
    parser = argparse.ArgumentParser(prog='python -m iscm_ros.tools.bench.replay_demo',
                                     description=__doc__.strip().split('\n\n', 1)[0])
    parser.add_argument('--params-file', required=True, metavar='FILE',
                        help='parameter YAML of macpherson_node, e.g. config/macpherson.yaml')
    parser.add_argument('--recording', required=True, metavar='CSV',
                        help='time,strut_length recording, e.g. '
                             'config/macpherson_damper_bump.csv')
    parser.add_argument('--plot', metavar='PNG', help='write the figure here')
    args = parser.parse_args(argv)
    corner = load_corner_file(args.params_file)[0].corner
    recording = read_recording(args.recording)
    try:
        outputs = run_demo(args.params_file, args.recording, recording.times.size)
        check_rows(recording, outputs)
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as error:
        print(f'replay demo: {error}', file=sys.stderr)
        return 1
    print(summary_table(corner, recording, outputs))
    if args.plot:
        draw(args.plot, corner, recording, outputs)
    return 0


if __name__ == '__main__':
    sys.exit(main())
