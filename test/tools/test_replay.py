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
The shipped damper recording and ``iscm-replay``.

The recording (``config/macpherson_damper_bump.csv``) is the model's strut length through a
bump and a rebound plus Gaussian noise: its residuals from the model must look like that
noise, and its generator must write it again bit for bit.  The replay, a process of its own
on a random localhost-only domain, must publish every row in order, with stamps spaced
exactly as recorded (divided by the rate scale), near the time it plays.
"""

import math
import os
import signal
import subprocess
import sys
import time

from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.tools import damper_recording
from iscm_ros.tools.recording import (read_recording, Recording, RecordingError, replay_rows,
                                      write_recording)
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config', 'macpherson.yaml')
SHIPPED = os.path.join(REPO, 'config', damper_recording.RECORDING_FILE)
CORNER = load_corner_file(CONFIG)[0].corner


def _residuals():
    recording = read_recording(SHIPPED)
    return recording, recording.positions - damper_recording.model_strut_lengths(
        CORNER, recording.times)


def test_the_recording_is_the_model_plus_its_documented_noise():
    recording, residuals = _residuals()
    sigma = damper_recording.NOISE_SIGMA_M
    assert recording.column == 'strut_length'
    np.testing.assert_array_equal(recording.times, damper_recording.sample_times())
    assert recording.times.size == 400 and recording.period == pytest.approx(2.0, abs=1e-15)
    # N(0, sigma^2) over 400 samples: mean within 4 standard errors, the sample deviation
    # within 4 of its standard errors (sigma / sqrt(2 n)), no sample beyond 4.5 sigma.
    n = residuals.size
    assert abs(residuals.mean()) < 4.0 * sigma / math.sqrt(n)
    assert abs(residuals.std(ddof=1) - sigma) < 4.0 * sigma / math.sqrt(2.0 * n)
    assert np.abs(residuals).max() < 4.5 * sigma


def test_the_recording_is_a_bump_then_a_rebound_inside_the_strut_range():
    recording, _ = _residuals()
    shortest, longest = CORNER.strut_length_range
    assert shortest < recording.positions.min() and recording.positions.max() < longest
    # The strut shortens in bump: shortest near t = T/4, longest near 3T/4.
    quarter = damper_recording.DURATION_S / 4.0
    assert abs(recording.times[recording.positions.argmin()] - quarter) < 0.1
    assert abs(recording.times[recording.positions.argmax()] - 3.0 * quarter) < 0.1


def test_the_generator_writes_the_shipped_file_bit_for_bit(tmp_path):
    out = tmp_path / 'again.csv'
    assert damper_recording.main(['--params-file', CONFIG, '--out', str(out)]) == 0
    with open(SHIPPED, 'rb') as shipped:
        assert out.read_bytes() == shipped.read()


def test_another_seed_is_another_noise():
    other = damper_recording.damper_recording(CORNER, seed=damper_recording.SEED + 1)
    assert not np.array_equal(other.positions, read_recording(SHIPPED).positions)


def test_a_recording_survives_writing_and_reading(tmp_path):
    times = np.array([0.0, 0.1, 0.25, 1.0 / 3.0])
    recording = Recording('crank_angle', times, np.array([-math.pi, 0.0, 1e-300, 7.5]))
    path = str(tmp_path / 'r.csv')
    write_recording(path, recording)
    again = read_recording(path)
    assert again.column == 'crank_angle'
    np.testing.assert_array_equal(again.times, recording.times)
    np.testing.assert_array_equal(again.positions, recording.positions)


@pytest.mark.parametrize('text, reason', [
    ('', 'line 1: header'),
    ('t,x\n0,1\n1,2\n', "line 1: header 't,x'"),
    ('time,x,y\n0,1,2\n1,2,3\n', 'line 1: header'),
    ('time,x\n0,1\n1,two\n', "line 3: '1,two': must be two numbers"),
    ('time,x\n0,1\n1,2,3\n', 'line 3'),
    ('time,x\n0,1\n1,nan\n', "line 3: '1,nan': must be finite"),
    ('time,x\n0,1\n0.5,2\n0.5,3\n', 'line 4: time 0.5 s not after 0.5 s: times must increase'),
    ('time,x\n0,1\n', '1 row(s): a recording needs at least 2'),
])
def test_a_bad_recording_is_refused_in_one_line(tmp_path, text, reason):
    path = tmp_path / 'bad.csv'
    path.write_text(text)
    with pytest.raises(RecordingError) as error:
        read_recording(str(path))
    message = str(error.value)
    assert '\n' not in message and message.startswith(str(path)) and reason in message


def test_replay_rows_keep_the_recorded_spacing_scaled_and_loop_one_period_on():
    recording = Recording('x', np.array([1.0, 1.5, 2.5]), np.array([3.0, 4.0, 5.0]))
    assert recording.period == 2.25  # the span, 1.5 s, and the mean spacing, 0.75 s
    once = list(replay_rows(recording, rate_scale=2.0))
    assert once == [(0, 3.0), (250_000_000, 4.0), (750_000_000, 5.0)]
    rows = replay_rows(recording, rate_scale=2.0, loop=True)
    looped = [next(rows) for _ in range(7)]
    assert looped[:3] == once
    assert looped[3:6] == [(offset + 1_125_000_000, position) for offset, position in once]
    assert looped[6] == (2_250_000_000, 3.0)


# --- the player, over real DDS ----------------------------------------------------------------
def _replay(domain, *args):
    from iscm_ros.tools.ros_env import isolated_environment

    env = isolated_environment(domain)
    env['PYTHONPATH'] = os.pathsep.join([REPO] + [p for p in env.get('PYTHONPATH', '')
                                                  .split(os.pathsep) if p])
    return subprocess.Popen([sys.executable, '-m', 'iscm_ros.tools.replay'] + list(args), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _stamp_ns(message):
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


@pytest.mark.ros
def test_the_replay_publishes_every_row_in_order_stamped_as_recorded():
    from ros_harness import Listener, random_domain_id
    from sensor_msgs.msg import JointState

    recording = read_recording(SHIPPED)
    rate_scale = 2.0
    domain = random_domain_id()
    with Listener(domain) as listener:
        listener.subscribe('/drive_joint_states', JointState, depth=1000)
        started_ns = time.time_ns()
        replay = _replay(domain, SHIPPED, '--rate-scale', repr(rate_scale))
        stdout, stderr = replay.communicate(timeout=60)
        assert replay.returncode == 0, stderr
        assert listener.wait_for(
            lambda: len(listener.received('/drive_joint_states')) >= recording.times.size, 10)
        messages = listener.received('/drive_joint_states')
        arrived_ns = listener.messages['/drive_joint_states'][0][0] * 1e9
    assert len(messages) == recording.times.size
    assert all(list(m.name) == ['strut_joint'] and len(m.velocity) == 0 for m in messages)
    assert [m.position[0] for m in messages] == recording.positions.tolist()
    stamps = np.array([_stamp_ns(m) for m in messages], dtype=np.int64)
    expected = np.round((recording.times - recording.times[0]) / rate_scale * 1e9)
    np.testing.assert_array_equal(stamps - stamps[0], expected.astype(np.int64))
    # The first stamp is the clock when the replay began: after the test started it and
    # before its first message arrived.
    assert started_ns <= stamps[0] <= arrived_ns
    assert f'published {recording.times.size} rows' in stdout


@pytest.mark.ros
def test_a_looped_replay_runs_on_seamlessly_remapped_until_ctrl_c(tmp_path):
    from ros_harness import Listener, random_domain_id
    from sensor_msgs.msg import JointState

    path = str(tmp_path / 'crank.csv')
    write_recording(path, Recording('crank_angle', np.arange(50) / 500.0,
                                    np.arange(50) * 0.01))
    domain = random_domain_id()
    with Listener(domain) as listener:
        listener.subscribe('/rig/crank_input', JointState, depth=1000)
        replay = _replay(domain, path, '--joint', 'crank_joint', '--loop', '--ros-args', '-r',
                         '__ns:=/rig', '-r', 'drive_joint_states:=crank_input')
        try:
            messages = listener.wait_for_messages('/rig/crank_input', 120, timeout=20)
        finally:
            replay.send_signal(signal.SIGINT)
            stdout, stderr = replay.communicate(timeout=20)
    assert replay.returncode == 0, stderr
    assert len(messages) >= 120
    assert all(list(m.name) == ['crank_joint'] for m in messages)
    positions = [m.position[0] for m in messages]
    assert positions[:100] == 2 * [0.01 * k for k in range(50)]
    stamps = np.array([_stamp_ns(m) for m in messages], dtype=np.int64)
    np.testing.assert_array_equal(np.diff(stamps), np.full(stamps.size - 1, 2_000_000))
    assert 'full pass(es)' in stdout


@pytest.mark.ros
@pytest.mark.parametrize('namespace, topic', [
    ('', '/drive_joint_states'), ('rig', '/rig/drive_joint_states'),
    ('/car/front_left/', '/car/front_left/drive_joint_states'),
])
def test_the_lossless_overrides_name_the_topic_resolved_in_the_namespace(namespace, topic):
    from iscm_ros.tools.replay import LOSSLESS_DEPTH, lossless_drive_overrides

    assert lossless_drive_overrides(namespace) == {
        f'qos_overrides.{topic}.subscription.reliability': 'reliable',
        f'qos_overrides.{topic}.subscription.depth': LOSSLESS_DEPTH}


@pytest.mark.ros
@pytest.mark.parametrize('args, reason', [
    (['/nonexistent/recording.csv'], '/nonexistent/recording.csv: cannot read'),
    ([SHIPPED, '--rate-scale', '0'], "--rate-scale = '0': must be > 0"),
    ([SHIPPED, '--wait-subscribers', '-1'], "--wait-subscribers = '-1': must be >= 0 s"),
    ([SHIPPED, '--joint', ' '], "--joint = ' ': must not be blank"),
])
def test_bad_input_exits_2_with_one_line(args, reason):
    from ros_harness import random_domain_id

    replay = _replay(random_domain_id(), *args)
    stdout, stderr = replay.communicate(timeout=30)
    assert replay.returncode == 2
    assert stderr.count('\n') == 1 and stderr.startswith('iscm-replay: error: ')
    assert reason in stderr, stderr


@pytest.mark.ros
@pytest.mark.slow
def test_the_replay_drives_macpherson_node_row_for_row():
    from iscm_ros.tools.bench import replay_demo

    recording = read_recording(SHIPPED)
    outputs = replay_demo.run_demo(CONFIG, SHIPPED, recording.times.size)
    replay_demo.check_rows(recording, outputs)  # one output per row, in order
    # Each output is the corner at that row's measured strut length (the inverse solve).
    expected = CORNER.states_at_strut_length(recording.positions)
    np.testing.assert_allclose(outputs.wheel_travel, expected['wheel_travel'], rtol=0, atol=1e-9)
    np.testing.assert_allclose(outputs.camber_angle, expected['camber_angle'], rtol=0, atol=1e-9)
    # And so, within the noise, the manoeuvre: the travel error is the strut noise over the
    # motion ratio (~0.9 here), a few tenths of a millimetre.
    travel, _ = replay_demo.model_outputs(CORNER, recording.times)
    rms = math.sqrt(np.mean((outputs.wheel_travel - travel) ** 2))
    assert rms < 2.0 * damper_recording.NOISE_SIGMA_M / CORNER.state(0.0).motion_ratio


@pytest.mark.ros
def test_the_demo_table_and_figure_report_the_outputs_against_the_model(tmp_path):
    from iscm_ros.tools.bench import replay_demo

    recording = read_recording(SHIPPED)
    states = CORNER.states_at_strut_length(recording.positions)
    outputs = replay_demo.DemoOutputs(recording.positions, states['wheel_travel'],
                                      states['camber_angle'])
    table = replay_demo.summary_table(CORNER, recording, outputs).splitlines()
    assert table[0].startswith('| 400 rows at 200 Hz |') and len(table) == 8
    travel, _ = replay_demo.model_outputs(CORNER, recording.times)
    rms_mm = 1e3 * math.sqrt(np.mean((outputs.wheel_travel - travel) ** 2))
    assert f'| RMS error wheel_travel [mm] | {rms_mm:.3f} | 0 |' in table
    path = tmp_path / 'replay.png'
    replay_demo.draw(str(path), CORNER, recording, outputs)
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    with pytest.raises(RuntimeError, match=r'399 outputs for 400 rows; rows without an '
                                           r'output: \[7\]'):
        replay_demo.check_rows(recording, replay_demo.DemoOutputs(
            np.delete(recording.positions, 7), np.zeros(399), np.zeros(399)))
