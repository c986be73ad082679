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
Tests of macpherson_node's joint_state drive core: lower-arm or strut joint in, corner out.

The states reproduce the shaker's (the library at the same wheel travel) for the same
inputs; refused samples give nothing and are counted; the timeout and runtime changes
reach the parts.
"""

import math

from iscm_ros.drives import Level, Refusal
from iscm_ros.drives.corner_drive import CornerDrive
from iscm_ros.interface import CORNER_JOINT_ROLES, MACPHERSON_JOINT_NAMES
from iscm_ros.parameters.macpherson_node import build_config
import numpy as np
import pytest

MS = 1_000_000  # ns
NAMES = list(MACPHERSON_JOINT_NAMES)
CORNER = build_config({}).corner
DESIGN_CAMBER = CORNER.state(0.0).camber_angle


def make_drive(role, corner=CORNER, max_rate=100.0):
    joint = NAMES[0] if role == 'lower_arm' else NAMES[2]
    return CornerDrive(corner, role, joint, timeout=0.5, cutoff_frequency=20.0,
                       max_rate=max_rate, start_ns=0)


def shaker(amplitude=0.05, frequency=2.0, count=400):
    """Stamps [ns], wheel travel and its rate of a 2 Hz shaker sampled at 1 kHz."""
    stamps = (np.arange(count) + 1) * MS
    phase = 2 * math.pi * frequency * stamps * 1e-9
    return stamps, amplitude * np.sin(phase), amplitude * 2 * math.pi * frequency * np.cos(phase)


def message(travel, travel_rate, with_velocity=True):
    """Return the state and JointState positions/velocities of the shaker at ``travel``."""
    state = CORNER.state_at_wheel_travel(float(travel))
    arm_rate = travel_rate / CORNER.wheel_travel_rate(state.lower_arm_angle)
    positions = [state.lower_arm_angle, DESIGN_CAMBER - state.camber_angle, state.strut_length]
    velocities = [arm_rate, -state.camber_gain * travel_rate, -state.motion_ratio * travel_rate]
    return state, positions, velocities if with_velocity else []


@pytest.mark.parametrize('role', CORNER_JOINT_ROLES)
def test_both_joints_reproduce_the_shaker_states(role):
    drive = make_drive(role)
    for stamp, travel, rate in zip(*shaker()):
        expected, positions, velocities = message(travel, rate)
        result = drive.offer(int(stamp), NAMES, positions, velocities, receipt_ns=int(stamp))
        got = result.corner
        assert got.stamp_ns == stamp and not got.velocity_estimated
        if role == 'lower_arm':
            assert got.state == expected
            assert got.lower_arm_velocity == velocities[0]
        else:
            assert got.state == pytest.approx(expected, rel=1e-9, abs=1e-9)
            assert got.lower_arm_velocity == pytest.approx(velocities[0], rel=1e-9, abs=1e-9)
    assert drive.gate.accepted == 400 and not any(drive.gate.refused.values())


@pytest.mark.parametrize('role', CORNER_JOINT_ROLES)
def test_without_a_message_velocity_it_is_estimated_from_the_arm_angle(role):
    drive = make_drive(role)
    stamps, travels, rates = shaker()
    results = [drive.offer(int(s), NAMES, message(t, r, with_velocity=False)[1], [], int(s))
               .corner for s, t, r in zip(stamps, travels, rates)]
    assert results[0].lower_arm_velocity is None and results[1].lower_arm_acceleration is None
    assert results[2].lower_arm_acceleration is not None
    assert all(result.velocity_estimated for result in results[1:])
    # The low-pass delays by tau + dt/2: compare with the true rate that long ago.
    lag = 1.0 / (2 * math.pi * 20.0) + 0.5e-3
    delayed = [message(*shaker_at(s * 1e-9 - lag))[2][0] for s in stamps[100:]]
    errors = [abs(result.lower_arm_velocity - want)
              for result, want in zip(results[100:], delayed)]
    peak = max(abs(v) for v in delayed)
    assert max(errors) < 0.02 * peak


def shaker_at(time, amplitude=0.05, frequency=2.0):
    phase = 2 * math.pi * frequency * time
    return amplitude * math.sin(phase), amplitude * 2 * math.pi * frequency * math.cos(phase)


@pytest.mark.parametrize('role, index, outside', [
    ('lower_arm', 0, CORNER.lower_arm_angle_range[1] + 1e-6),
    ('lower_arm', 0, CORNER.lower_arm_angle_range[0] - 1e-6),
    ('strut', 2, CORNER.strut_length_range[1] + 1e-6),
    ('strut', 2, CORNER.strut_length_range[0] - 1e-6),
])
def test_the_travel_limits_bound_both_joints(role, index, outside):
    drive = make_drive(role)
    _, positions, _ = message(0.0, 0.0)
    positions[index] = outside
    result = drive.offer(MS, NAMES, positions, [], MS)
    assert result.corner is None and result.verdict.refusal is Refusal.OUT_OF_RANGE
    # Both ends of the range itself are in.
    low, high = (CORNER.lower_arm_angle_range if role == 'lower_arm'
                 else CORNER.strut_length_range)
    for k, end in enumerate((low, high)):
        positions[index] = end
        assert make_drive(role, max_rate=1e9).offer(MS * (k + 1), NAMES, positions, [],
                                                    MS).corner is not None


def test_refused_samples_give_nothing_are_counted_and_keep_the_reference():
    drive = make_drive('strut', max_rate=0.5)
    _, positions, velocities = message(0.0, 0.1)
    assert drive.offer(10 * MS, NAMES, positions, velocities, 10 * MS).corner is not None
    jumped = positions[:2] + [positions[2] + 0.01]  # 10 mm in 1 ms: 10 m/s > 0.5 m/s
    cases = [
        (11 * MS, NAMES, positions[:2], [], Refusal.WRONG_LENGTH),
        (11 * MS, NAMES, positions, velocities[:1], Refusal.WRONG_LENGTH),
        (11 * MS, NAMES[:2], positions[:2], [], Refusal.JOINT_MISSING),
        (11 * MS, NAMES, positions[:2] + [math.nan], [], Refusal.NOT_FINITE),
        (11 * MS, NAMES, positions, velocities[:2] + [math.inf], Refusal.NOT_FINITE),
        (10 * MS, NAMES, positions, [], Refusal.DUPLICATE),
        (9 * MS, NAMES, positions, [], Refusal.OUT_OF_ORDER),
        (11 * MS, NAMES, jumped, [], Refusal.TOO_FAST),
    ]
    for stamp, names, values, rates, reason in cases:
        result = drive.offer(stamp, names, values, rates, receipt_ns=stamp)
        assert result.corner is None and result.verdict.refusal is reason, reason
        assert result.verdict.detail.startswith(reason.value)
    assert drive.gate.refused[Refusal.WRONG_LENGTH] == drive.gate.refused[
        Refusal.NOT_FINITE] == 2
    assert sum(drive.gate.refused.values()) == len(cases) and drive.gate.accepted == 1
    assert drive.last_receipt_ns == 10 * MS
    # The same step, slow enough from the last accepted sample, is accepted.
    assert drive.offer(40 * MS, NAMES, jumped, [], 40 * MS).corner is not None


def test_the_age_is_from_the_last_accepted_receipt():
    drive = make_drive('lower_arm')
    assert drive.age(400 * MS).level is Level.OK
    assert drive.age(600 * MS).level is Level.WARN
    assert drive.age(1600 * MS).level is Level.ERROR
    _, positions, _ = message(0.0, 0.0)
    drive.offer(5, NAMES, positions, [], receipt_ns=1000 * MS)
    assert drive.age(1400 * MS).level is Level.OK
    drive.offer(6, NAMES, [math.nan] + positions[1:], [], receipt_ns=1600 * MS)
    age = drive.age(2600 * MS)
    assert age.level is Level.ERROR and age.age == pytest.approx(1.6)


def test_runtime_changes_reach_the_gate_and_the_estimator():
    drive = make_drive('strut')
    shorter = build_config({'travel.bump': 0.05, 'travel.rebound': 0.04}).corner
    drive.set_corner(shorter)
    assert (drive.gate.lower, drive.gate.upper) == shorter.strut_length_range
    arm = make_drive('lower_arm')
    arm.set_corner(shorter)
    assert (arm.gate.lower, arm.gate.upper) == shorter.lower_arm_angle_range
    drive.set_limits(timeout=2.0, cutoff_frequency=5.0, max_rate=0.5)
    assert (drive.age(1_500 * MS).level, drive.gate.max_rate) == (Level.OK, 0.5)
    assert (drive.estimator.cutoff_frequency, drive.estimator.max_gap_ns) == (5.0, 2e9)
    state = shorter.state_at_wheel_travel(0.045)
    result = drive.offer(MS, NAMES, [0.0, 0.0, state.strut_length], [], MS)
    assert result.corner.state == pytest.approx(state, rel=1e-9, abs=1e-9)


def test_an_unknown_role_is_refused():
    with pytest.raises(ValueError, match="role = 'crank'"):
        make_drive('crank')
