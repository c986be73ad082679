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
A recorded replay as a figure: the strut length fed in and macpherson_node's outputs.

Makes docs/images/recording_replay.png (docs/recording.md)::

    python -m iscm_ros.tools.recording_figure RUN.mcap OUT.png

Reads the MCAP file with the ``mcap`` reader and ``mcap-ros2-support``'s decoder (the
file's own schemas, no rclpy):

- the input: the ``strut_joint`` entry of the JointState channel ``iscm-replay`` would
  take from the file (``drive_joint_states`` first, then ``joint_states``:
  :func:`~iscm_ros.tools.mcap_recording.joint_state_channels`), at its ``header.stamp``;
- macpherson_node's Float64 ``strut_length``, ``wheel_travel`` and ``camber_angle`` (those
  in the input's namespace, else the first such channel by name), at their publish time
  (the sender's source timestamp).

Times are seconds from the earliest message of the four, taken in integer nanoseconds, so
the input and the node's outputs share one time axis: a node that lags its input shows it.
Bad input (no such channel, not an MCAP file): one line, exit status 2; no Matplotlib: one
line, exit status 1.  Object-oriented Matplotlib on an Agg canvas (no global backend, no
window), imported when the figure is drawn.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import os
import sys
from typing import Any, Optional, Sequence

from iscm_ros.tools.cli import OneLineParser, run_command, ToolFailure, UsageError, write_output
from iscm_ros.tools.mcap_recording import FLOAT64, JOINT_STATE, joint_state_channels, STRUT_JOINT
import numpy as np
from numpy.typing import NDArray

PROG = 'python -m iscm_ros.tools.recording_figure'
#: macpherson_node's outputs the figure shows, one panel each after the strut length.
OUTPUTS = ('strut_length', 'wheel_travel', 'camber_angle')
MM = 1.0e3
DEG = 180.0 / math.pi

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Series:
    """One recorded signal: ``values[k]`` (SI) at ``times[k]`` [s] on the figure's axis."""

    topic: str
    times: Array
    values: Array


@dataclass(frozen=True)
class ReplayRecording:
    """The input strut length and the node's outputs (:data:`OUTPUTS`), on one time axis."""

    path: str
    strut_input: Series
    outputs: dict[str, Series]


def _strut_position(message: Any) -> Optional[float]:
    """Return the strut joint's position in a JointState, or None if it carries none."""
    names = list(message.name)
    if STRUT_JOINT not in names or names.index(STRUT_JOINT) >= len(message.position):
        return None
    return float(message.position[names.index(STRUT_JOINT)])


def _joint_rows(reader: Any, channels: list[Any]) -> tuple[str, list[tuple[int, float]]]:
    """Return the first channel (iscm-replay's order) with strut joint positions, its rows."""
    for channel in joint_state_channels(channels):
        rows = [(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec, position)
                for _, _, _, m in reader.iter_decoded_messages(topics=[channel.topic])
                if (position := _strut_position(m)) is not None]
        if rows:
            return channel.topic, rows
    return '', []


def _float_rows(reader: Any, channels: list[Any], name: str,
                namespace: str) -> tuple[str, list[tuple[int, float]]]:
    """
    Return the Float64 channel ``name`` of ``namespace`` and its rows.

    Without one in ``namespace`` (the input's), the first by topic whose last name is
    ``name``.
    """
    topics = sorted(c.topic for c in channels if c.topic.rsplit('/', 1)[-1] == name)
    if not topics:
        return '', []
    own = f'{namespace}/{name}'
    topic = own if own in topics else topics[0]
    return topic, [(message.publish_time, float(decoded.data)) for _, _, message, decoded
                   in reader.iter_decoded_messages(topics=[topic])]


def _read_rows(path: str) -> tuple[dict[str, tuple[str, list[tuple[int, float]]]], str]:
    """Return {'input' or output name: (topic, [(ns, value)])} and the file's channel list."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    try:
        with open(path, 'rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            if summary is None:
                raise UsageError(f'{path}: MCAP file without a summary (not closed?)')
            channels = list(summary.channels.values())

            def of_type(name: str) -> list[Any]:
                return [c for c in channels if summary.schemas[c.schema_id].name == name]

            rows = {'input': _joint_rows(reader, of_type(JOINT_STATE))}
            namespace = rows['input'][0].rsplit('/', 1)[0]
            rows.update((name, _float_rows(reader, of_type(FLOAT64), name, namespace))
                        for name in OUTPUTS)
            listed = ', '.join(sorted(f'{c.topic} ({summary.schemas[c.schema_id].name})'
                                      for c in channels)) or 'none'
    except OSError as error:
        raise UsageError(f'{path}: cannot read ({error.strerror})') from None
    except (McapError, ValueError, KeyError) as error:
        raise UsageError(f'{path}: not a readable MCAP file ({error})') from None
    return rows, listed


def read_replay_recording(path: str) -> ReplayRecording:
    """Read the input strut length and the node's outputs from ``path`` (see the module)."""
    rows, listed = _read_rows(path)
    missing = [f'JointState channel naming {STRUT_JOINT!r}' if name == 'input' else
               f'Float64 channel {name}' for name, (_, found) in rows.items() if not found]
    if missing:
        raise UsageError(f'{path}: no {", no ".join(missing)}; channels: {listed}')
    start = min(found[0][0] for _, found in rows.values())

    def series(topic: str, found: list[tuple[int, float]]) -> Series:
        times = np.array([stamp - start for stamp, _ in found], dtype=np.float64) * 1e-9
        return Series(topic, times, np.array([value for _, value in found], dtype=np.float64))

    return ReplayRecording(path, series(*rows['input']),
                           {name: series(*rows[name]) for name in OUTPUTS})


def plot_replay_recording(path: str, recording: ReplayRecording) -> None:
    """Draw the strut length (input and output), wheel travel and camber; save ``path``."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ToolFailure(f'the figure needs matplotlib ({error})') from None
    figure = Figure(figsize=(7.0, 6.2), layout='constrained')
    FigureCanvasAgg(figure)
    strut, travel, camber = figure.subplots(3, 1, sharex=True)
    fed = recording.strut_input
    # The input on top, in small dots: where the node keeps up they lie on its line.
    strut.plot(fed.times, MM * fed.values, '.', markersize=1.5, color='tab:blue', zorder=3,
               label=f'{fed.topic} {STRUT_JOINT} (header.stamp)')
    for axes, name, scale, unit, label in (
            (strut, 'strut_length', MM, 'mm', 'strut length'),
            (travel, 'wheel_travel', MM, 'mm', 'wheel travel'),
            (camber, 'camber_angle', DEG, 'deg', 'camber')):
        out = recording.outputs[name]
        axes.plot(out.times, scale * out.values, color='tab:orange', linewidth=2.0,
                  label=f'{out.topic} (macpherson_node, publish time)')
        axes.set_ylabel(f'{label} [{unit}]')
        axes.grid(True, alpha=0.3)
    figure.legend(*strut.get_legend_handles_labels(), loc='outside upper center', ncols=2,
                  fontsize=7, markerscale=3,
                  title=f'{os.path.basename(recording.path)}, read with the mcap reader',
                  title_fontsize=8)
    camber.set_xlabel('time [s]')
    figure.savefig(path, dpi=110)


def build_parser() -> argparse.ArgumentParser:
    """Return the command line: the MCAP file and the figure to write."""
    parser = OneLineParser(prog=PROG, description=__doc__.split('\n\n')[0])
    parser.add_argument('recording', help='MCAP file of a replay (iscm-record)')
    parser.add_argument('output', help='figure to write (the extension picks the format)')
    return parser


def run(args: argparse.Namespace) -> int:
    """Read the recording, write the figure; print one line naming what was plotted."""
    recording = read_replay_recording(args.recording)
    write_output(lambda partial: plot_replay_recording(partial, recording), args.output)
    print(f'{args.recording}: {recording.strut_input.times.size} inputs, '
          f'{recording.outputs["strut_length"].times.size} outputs -> {args.output}')
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line (``python -m iscm_ros.tools.recording_figure``)."""
    return run_command(PROG, build_parser(), run, argv)


if __name__ == '__main__':
    sys.exit(main())
