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
The shipped damper recording: a bump and a rebound as a strut potentiometer logs them.

``config/macpherson_damper_bump.csv`` (header ``time,strut_length``, SI) is what a linear
potentiometer on the damper of ``config/macpherson.yaml``'s corner would log at 200 Hz while
the wheel goes through one bump and one rebound in 2 s:

    wheel_travel(t_k) = A sin(2 pi t_k / T),  A = 60 mm, T = 2 s,  t_k = k / 200 Hz, k = 0..399
    strut_length_k = strut_length(wheel_travel(t_k)) + n_k,  n_k ~ N(0, sigma^2), sigma = 0.3 mm

``strut_length(.)`` is the model, :meth:`MacPhersonCorner.states_at_wheel_travel`; the noise
is ``numpy.random.default_rng(SEED).normal``; the logger writes whole micrometres.  The
recording ends one sample before it would start again, so ``iscm-replay --loop`` plays it
without a seam.  Regenerate it, bit for bit::

    python -m iscm_ros.tools.damper_recording --params-file config/macpherson.yaml \
        --out config/macpherson_damper_bump.csv

ROS-free.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from iscm_ros.drives import sine_motions
from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.suspension import MacPhersonCorner, SuspensionError
from iscm_ros.tools.recording import Recording, write_recording
import numpy as np
from numpy.typing import NDArray

#: Sample rate of the logger [Hz] and length of the manoeuvre [s].
SAMPLE_RATE_HZ = 200.0
DURATION_S = 2.0
#: Peak wheel travel of the bump (and of the rebound) [m].
AMPLITUDE_M = 0.06
#: Standard deviation of the potentiometer's noise [m].
NOISE_SIGMA_M = 0.3e-3
#: Decimals of the logged strut length in metres (6: whole micrometres).
LOGGED_DECIMALS = 6
#: Seed of the noise: the issue that asked for the recording.
SEED = 11
STRUT_COLUMN = 'strut_length'
#: Its name in config/ (installed to share/iscm_ros/config/).
RECORDING_FILE = 'macpherson_damper_bump.csv'

Array = NDArray[np.float64]


def sample_times() -> Array:
    """Return t_k = k / rate for one manoeuvre, without its closing sample [s]."""
    return np.arange(round(SAMPLE_RATE_HZ * DURATION_S), dtype=np.float64) / SAMPLE_RATE_HZ


def bump_and_rebound(times: Array) -> Array:
    """Return the wheel travel A sin(2 pi t / T) [m]: bump first, then rebound."""
    return sine_motions(0.0, AMPLITUDE_M, 1.0 / DURATION_S, times)[0]


def model_strut_lengths(corner: MacPhersonCorner, times: Array) -> Array:
    """Return the noise-free strut length of ``corner`` through the manoeuvre [m]."""
    return corner.states_at_wheel_travel(bump_and_rebound(times))['strut_length']


def damper_recording(corner: MacPhersonCorner, seed: int = SEED) -> Recording:
    """Return the recording: the model's strut lengths plus Gaussian noise (``seed``), logged."""
    times = sample_times()
    noise = np.random.default_rng(seed).normal(0.0, NOISE_SIGMA_M, times.size)
    # Whole units divided by 10^d: the double nearest each decimal, written short.
    scale = 10.0 ** LOGGED_DECIMALS
    logged = np.rint((model_strut_lengths(corner, times) + noise) * scale) / scale
    return Recording(STRUT_COLUMN, times, logged)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write the recording of the corner in ``--params-file`` to ``--out``; 2 on bad input."""
    parser = argparse.ArgumentParser(
        prog='python -m iscm_ros.tools.damper_recording',
        description=__doc__.strip().split('\n\n', 1)[0])
    parser.add_argument('--params-file', required=True, metavar='FILE',
                        help='parameter YAML of macpherson_node, e.g. config/macpherson.yaml')
    parser.add_argument('--out', required=True, metavar='CSV', help='where to write it')
    args = parser.parse_args(argv)
    try:
        config, _ = load_corner_file(args.params_file)
    except (OSError, SuspensionError) as error:
        print(f'{parser.prog}: error: {error}', file=sys.stderr)
        return 2
    write_recording(args.out, damper_recording(config.corner))
    return 0


if __name__ == '__main__':
    sys.exit(main())
