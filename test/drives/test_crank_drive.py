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
Tests of iscm_node's joint_state drive core: crank and coupler joints in, crank states out.

The states solved from the drive's output reproduce the clock-driven states of the same
angles; refused samples give nothing; the timeout and runtime changes reach the parts.
"""

import math

from iscm_ros.drives import CrankDrive, Level, Refusal
from iscm_ros.kinematics import Geometry, solve_state, wrap_angle
import numpy as np
import pytest

MS = 1_000_000  # ns
PAPER = Geometry(0.030, 0.010, 0.005)
NAMES = ['crank_joint', 'slider_joint', 'coupler_joint']


def make_drive(role, side='upper', geometry=PAPER, max_rate=100.0):
    joint = 'crank_joint' if role == 'crank' else 'coupler_joint'
    return CrankDrive(geometry, role, joint, side, timeout=0.5, cutoff_frequency=20.0,
                      max_rate=max_rate, start_ns=0)


def message(angle, omega, geometry=PAPER, with_velocity=True):
    """Return the JointState position/velocity arrays of the clock-driven state at ``angle``."""
    state = solve_state(geometry, angle, omega)
    positions = [state.crank_angle, state.slider_angle, state.coupler_length]
    velocities = [omega, state.slider_angular_velocity, state.coupler_velocity]
    return positions, velocities if with_velocity else []


def rocking(centre, amplitude, count=400):
    """Stamps [ns], theta2 and omega2 of a crank rocking at 2 Hz, sampled at 1 kHz."""
    stamps = (np.arange(count) + 1) * MS
    times = stamps * 1e-9
    return (stamps, centre + amplitude * np.sin(4 * math.pi * times),
            amplitude * 4 * math.pi * np.cos(4 * math.pi * times))


def assert_same_states(geometry, angle, omega, crank):
    expected = solve_state(geometry, angle, omega)
    got = solve_state(geometry, crank.crank_angle, crank.crank_velocity)
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_the_crank_joint_drive_reproduces_the_clock_states_through_wrapping():
    drive = make_drive('crank', max_rate=1000.0)
    stamps, angles, omegas = rocking(math.pi, 2.0)  # crosses +-pi, wrapped in the message
    turns = set()
    for stamp, angle, omega in zip(stamps, angles, omegas):
        positions, velocities = message(float(angle), float(omega))
        crank = drive.offer(int(stamp), NAMES, positions, velocities, receipt_ns=int(stamp)).crank
        assert crank.stamp_ns == stamp and not crank.velocity_estimated
        turns.add(round((crank.crank_angle - angle) / (2 * math.pi), 9))  # continuous
        assert_same_states(PAPER, float(angle), float(omega), crank)
    assert turns == {-1.0} and drive.gate.accepted == len(stamps)


@pytest.mark.parametrize('side', ['upper', 'lower'])
def test_the_coupler_joint_drive_inverts_the_measured_length(side):
    drive = make_drive('coupler', side)
    sign = 1.0 if side == 'upper' else -1.0
    stamps, angles, omegas = rocking(sign * 1.5, 1.2)
    for stamp, angle, omega in zip(stamps, angles, omegas):
        positions, velocities = message(float(angle), float(omega))
        crank = drive.offer(int(stamp), NAMES, positions, velocities, int(stamp)).crank
        assert crank.crank_angle == pytest.approx(angle, abs=1e-9)
        assert crank.crank_velocity == pytest.approx(omega, rel=1e-9, abs=1e-9)
        assert_same_states(PAPER, float(angle), float(omega), crank)


def test_without_a_message_velocity_the_crank_velocity_is_estimated():
    drive = make_drive('coupler')
    stamps, angles, omegas = rocking(1.5, 1.2)
    results = [drive.offer(int(s), NAMES, message(float(a), 0.0, with_velocity=False)[0], [],
                           int(s)).crank for s, a in zip(stamps, angles)]
    assert results[0].crank_velocity is None and results[1].crank_acceleration is None
    assert all(crank.velocity_estimated for crank in results[1:])
    lag = 1.0 / (2 * math.pi * 20.0) + 0.5e-3
    delayed = 1.2 * 4 * math.pi * np.cos(4 * math.pi * (stamps * 1e-9 - lag))
    errors = [abs(crank.crank_velocity - expected)
              for crank, expected in zip(results[100:], delayed[100:])]
    assert max(errors) < 0.02 * float(np.max(np.abs(omegas)))


def test_at_the_extremes_the_velocity_falls_back_to_the_estimate():
    drive = make_drive('coupler')
    # Through L3min at theta2 = 0: reflects on the upper side; dL3/dt = 0 there says nothing.
    for k, angle in enumerate([0.002, 0.001, 0.0, 0.001, 0.002]):
        positions, velocities = message(angle, 1.0)
        crank = drive.offer((k + 1) * MS, NAMES, positions, velocities, (k + 1) * MS).crank
        assert crank.crank_angle == pytest.approx(angle, abs=1e-6)
        assert crank.velocity_estimated == (angle == 0.0)
        assert math.isfinite(crank.crank_velocity)


def test_a_refused_sample_gives_no_state_and_is_counted():
    drive = make_drive('coupler')
    positions, velocities = message(1.0, 0.0)
    assert drive.offer(MS, NAMES, positions, velocities, MS).crank is not None
    too_long = [positions[0], positions[1], PAPER.max_coupler_length * 1.001]
    for stamp, values, reason in ((2 * MS, too_long, Refusal.OUT_OF_RANGE),
                                  (MS, positions, Refusal.DUPLICATE),
                                  (3 * MS, positions[:2], Refusal.WRONG_LENGTH)):
        result = drive.offer(stamp, NAMES, values, [], stamp)
        assert result.crank is None and result.verdict.refusal is reason
    assert drive.gate.refused[Refusal.OUT_OF_RANGE] == 1 and drive.last_receipt_ns == MS


def test_the_age_is_from_the_last_accepted_receipt():
    drive = make_drive('crank')
    assert drive.age(400 * MS).level is Level.OK
    assert drive.age(600 * MS).level is Level.WARN
    drive.offer(5, NAMES, [0.0, 0.0, 0.03], [], receipt_ns=1000 * MS)
    assert drive.age(1400 * MS).level is Level.OK
    drive.offer(6, NAMES, [math.nan, 0.0, 0.03], [], receipt_ns=1600 * MS)
    assert drive.age(2600 * MS).level is Level.ERROR


def test_runtime_changes_reach_the_gate_and_the_estimator():
    drive = make_drive('coupler')
    longer = Geometry(0.040, 0.010, 0.005)
    drive.set_geometry(longer)
    assert (drive.gate.lower, drive.gate.upper) == (longer.min_coupler_length,
                                                    longer.max_coupler_length)
    drive.set_limits(timeout=2.0, cutoff_frequency=5.0, max_rate=0.5)
    assert (drive.age(1_500 * MS).level, drive.gate.max_rate) == (Level.OK, 0.5)
    assert (drive.estimator.cutoff_frequency, drive.estimator.max_gap_ns) == (5.0, 2e9)
    positions, _ = message(1.0, 0.0, longer)
    crank = drive.offer(MS, NAMES, positions, [], MS).crank
    assert wrap_angle(crank.crank_angle) == pytest.approx(1.0, abs=1e-9)


def test_an_unknown_role_is_refused():
    with pytest.raises(ValueError, match=r"^role = 'slider'"):
        make_drive('slider')
