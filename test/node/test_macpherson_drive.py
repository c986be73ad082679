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
macpherson_node's joint_state drive over real DDS, every node in its own process.

A corner following the shaker-driven corner's own joint_states (remapped onto its
drive_joint_states) reproduces its outputs, sample for sample, through the lower-arm joint
(forward) and through the strut joint (inverse); refusals are counted and never published;
the input timeout reaches ERROR; every publisher takes QoS overrides.
"""

import bisect
import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
import drive_client
from drive_client import lossless, START_NS, STEP_NS, values
from iscm_ros.drives import RateEstimator, Refusal
from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_JOINT_NAMES,
                                MACPHERSON_NODE_NAME)
from iscm_ros.node.diagnostics import DRIVE_ACCEPTED_KEY, DRIVE_AGE_KEY, REFUSED_KEY
from lifecycle_client import change_state
from lifecycle_msgs.msg import Transition
from macpherson_harness import (assert_floats_are_the_library, CONFIG, corner_node, executable,
                                file_config, matches_corner, subscribe_all)
import pytest
from rclpy.qos import ReliabilityPolicy
from ros_harness import get_parameters, Listener, run_node_to_exit, stamp_ns
from sensor_msgs.msg import JointState
from streams import assert_in_order, lost_ticks, median_period

pytestmark = pytest.mark.ros

CORNER = file_config(CONFIG).corner
DESIGN_CAMBER = CORNER.state(0.0).camber_angle
LOWER_ARM, _, STRUT = MACPHERSON_JOINT_NAMES
STATUS_NAME = 'macpherson_node: corner kinematics'


def drive_node(domain, namespace, joint=LOWER_ARM, remaps=None, **parameters):
    parameters = {'drive.mode': 'joint_state', 'drive.joint': joint, **parameters}
    return corner_node(domain, namespace=namespace, parameters=parameters, remaps=remaps)


class Driver(drive_client.Driver):
    """The test's side of one driven corner: a publisher on its input and its outputs."""

    def __init__(self, listener: Listener, namespace: str) -> None:
        super().__init__(listener, namespace, MACPHERSON_NODE_NAME, STATUS_NAME,
                         MACPHERSON_FLOAT_TOPICS)


def assert_same_sample(got: JointState, want: JointState) -> None:
    """Assert two corner JointStates are the same sample (1e-9, velocities relative)."""
    assert list(got.name) == list(want.name)
    assert stamp_ns(got) == stamp_ns(want)
    assert list(got.position) == pytest.approx(list(want.position), rel=0.0, abs=1e-9)
    assert list(got.velocity) == pytest.approx(list(want.velocity), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize('joint', [LOWER_ARM, STRUT])
def test_following_the_shaker_reproduces_its_samples(domain, joint):
    """The shaker corner's joint_states drive a second corner: the same samples come out."""
    source = '/shaker/joint_states'
    follower = '/follower'
    with Listener(domain) as listener, corner_node(domain, namespace='/shaker') as shaker, \
            drive_node(domain, follower, joint, remaps={'drive_joint_states': source},
                       **lossless(source)) as node:
        subscribe_all(listener, '/shaker')
        subscribe_all(listener, follower)
        # Both streams flowing (discovery done) before counting: then every output of the
        # follower has its input among the shaker's messages received.
        assert listener.wait_for(lambda: all(
            len(listener.received(f'{namespace}/{topic}')) >= 5
            for namespace in ('/shaker', follower)
            for topic in ('joint_states',) + MACPHERSON_FLOAT_TOPICS), 20.0)
        listener.clear()

        def matched() -> int:  # outputs whose input the listener saw too
            inputs = {stamp_ns(m) for m in listener.received('/shaker/joint_states')}
            return sum(stamp_ns(m) in inputs
                       for m in listener.received(f'{follower}/joint_states'))
        assert listener.wait_for(lambda: matched() >= 150, 60.0), matched()
        remapped_away = listener.node.count_subscribers(f'{follower}/drive_joint_states')
        # Declared, so named right: the override is the remapped topic's.
        declared = get_parameters(listener, f'{follower}/macpherson_node', list(lossless(source)))
        assert node.stop()[0] == 0
        assert shaker.stop()[0] == 0
        listener.wait_for(lambda: False, 0.5)  # the last messages land
        inputs = listener.received('/shaker/joint_states')
        followed = listener.received(f'{follower}/joint_states')
        floats = {topic: [m.data for m in listener.received(f'{follower}/{topic}')]
                  for topic in MACPHERSON_FLOAT_TOPICS}
    assert remapped_away == 0 and declared == lossless(source)
    clock = {stamp_ns(m): m for m in inputs}
    for got in followed:
        if stamp_ns(got) in clock:
            assert_same_sample(got, clock[stamp_ns(got)])
        assert matches_corner(got, CORNER, DESIGN_CAMBER, tolerance=1e-9)
    # The stamps are the inputs': one output per input, none resampled.  An output whose
    # input the listener did not see must sit where it lost a shaker sample (a gap).
    stamps = [stamp_ns(m) for m in followed]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    input_stamps = sorted(clock)
    period = median_period(input_stamps)
    for stamp in stamps:
        if stamp not in clock and input_stamps[0] < stamp < input_stamps[-1]:
            after = bisect.bisect(input_stamps, stamp)
            gap = (input_stamps[after] - input_stamps[after - 1]) * 1e-9
            assert gap > 1.5 * period, f'output at {stamp} ns between two adjacent inputs'
    assert_floats_are_the_library(floats, followed, CORNER)
    # Lossless input: the follower's wheel travels are the shaker's samples, in order, one
    # of them starting later; only those whose shaker sample the listener lost may differ.
    assert_in_order([CORNER.state(m.position[0]).wheel_travel for m in inputs],
                    floats['wheel_travel'], lost_ticks(input_stamps, period * 1e9), 100,
                    tolerance=1e-9, label='wheel_travel')


@pytest.mark.parametrize('joint, index', [(LOWER_ARM, 0), (STRUT, 2)])
def test_velocities_are_published_only_once_estimated(domain, joint, index):
    namespace = '/est'
    travels = [-0.03 + 0.004 * k for k in range(10)]
    states = [CORNER.state_at_wheel_travel(travel) for travel in travels]
    inputs = [state.lower_arm_angle if index == 0 else state.strut_length for state in states]
    with Listener(domain) as listener, drive_node(domain, namespace, joint,
                                                  **lossless(f'{namespace}/drive_joint_states')):
        driver = Driver(listener, namespace)
        messages = [driver.send_and_receive(START_NS + k * STEP_NS, ['other', joint],
                                            [7.0, position])
                    for k, position in enumerate(inputs)]
        driver.wait_for_counts({'wheel_travel': len(inputs),
                                'strut_velocity': len(inputs) - 1})
        strut_velocities = [m.data for m in driver.outputs('strut_velocity')]
        travels_out = [m.data for m in driver.outputs('wheel_travel')]
    assert len(messages[0].velocity) == 0  # one sample knows no rate
    assert all(len(message.velocity) == 3 for message in messages[1:])
    assert len(travels_out) == len(inputs) and len(strut_velocities) == len(inputs) - 1
    for message, state in zip(messages, states):
        assert matches_corner(message, CORNER, DESIGN_CAMBER, tolerance=1e-9)
        assert message.position[0] == pytest.approx(state.lower_arm_angle, abs=1e-9)
    # The filtered finite difference of the lower-arm angle, then the chain rule.
    estimator = RateEstimator(cutoff_frequency=20.0, max_gap=0.5)
    for k, (message, state) in enumerate(zip(messages, states)):
        rate = estimator.update(START_NS + k * STEP_NS, state.lower_arm_angle).velocity
        if k == 0:
            continue
        assert message.velocity[0] == pytest.approx(rate, rel=1e-9)
        travel_rate = rate * CORNER.wheel_travel_rate(state.lower_arm_angle)
        assert message.velocity[2] == pytest.approx(-state.motion_ratio * travel_rate, rel=1e-9)
    assert strut_velocities == [m.velocity[2] for m in messages[1:]]


def test_every_refusal_is_counted_and_nothing_published(domain):
    namespace = '/bad'
    shortest, longest = CORNER.strut_length_range
    middle = CORNER.state(0.0).strut_length
    strut = [STRUT]
    with Listener(domain) as listener, drive_node(
            domain, namespace, STRUT, **{'drive.max_rate': 1.0},
            **lossless(f'{namespace}/drive_joint_states')) as node:
        driver = Driver(listener, namespace)
        first = driver.send_and_receive(START_NS, strut, [middle])
        refused = [
            (Refusal.WRONG_LENGTH, START_NS + 1 * STEP_NS, strut, [], []),
            (Refusal.WRONG_LENGTH, START_NS + 2 * STEP_NS, strut, [middle], [1.0, 2.0]),
            (Refusal.JOINT_MISSING, START_NS + 3 * STEP_NS, [LOWER_ARM], [0.0], []),
            (Refusal.NOT_FINITE, START_NS + 4 * STEP_NS, strut, [math.nan], []),
            (Refusal.NOT_FINITE, START_NS + 5 * STEP_NS, strut, [middle], [math.inf]),
            (Refusal.DUPLICATE, START_NS, strut, [middle], []),
            (Refusal.OUT_OF_ORDER, START_NS - STEP_NS, strut, [middle], []),
            (Refusal.OUT_OF_RANGE, START_NS + 6 * STEP_NS, strut, [longest + 1e-6], []),
            (Refusal.OUT_OF_RANGE, START_NS + 6 * STEP_NS, strut, [shortest - 1e-6], []),
            # 2 mm in 1 ms: 2 m/s > drive.max_rate = 1 m/s
            (Refusal.TOO_FAST, START_NS + 1_000_000, strut, [middle + 2e-3], []),
        ]
        for _, stamp, names, positions, velocities in refused:
            driver.send(stamp, names, positions, velocities)
        last = driver.send_and_receive(START_NS + 7 * STEP_NS, strut, [middle + 1e-4])
        status = driver.wait_for_status(lambda s: values(s).get(DRIVE_ACCEPTED_KEY) == '2')
        published = driver.wait_for_counts(
            {'joint_states': 2, 'wheel_travel': 2, 'strut_velocity': 1})
        node.stop()
    assert [stamp_ns(first), stamp_ns(last)] == [START_NS, START_NS + 7 * STEP_NS]
    assert published == {'joint_states': 2, 'wheel_travel': 2, 'strut_velocity': 1}
    counts = values(status)
    for reason in Refusal:
        expected = sum(1 for entry in refused if entry[0] is reason)
        assert expected > 0, reason
        assert counts[REFUSED_KEY.format(reason.value)] == str(expected), reason
    # The burst is one WARN line (rate-limited), naming the first refusal.
    warnings = [line for line in node.stderr.splitlines() if 'refused a sample' in line]
    assert len(warnings) == 1 and 'wrong_length' in warnings[0], warnings
    assert 'Traceback' not in node.stderr


def test_timeout_reaches_warn_then_error(domain):
    namespace = '/late'
    timeout = 0.6
    with Listener(domain) as listener, drive_node(domain, namespace,
                                                  **{'drive.timeout': timeout}):
        driver = Driver(listener, namespace)
        stamp, sent = START_NS, set()
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:  # feed until the diagnostics say OK
            stamp += STEP_NS
            sent.add(stamp)
            driver.send(stamp, [LOWER_ARM], [1e-4 * (stamp - START_NS) / STEP_NS])
            time.sleep(0.02)
            status = driver.status()
            if status is not None and status.level == DiagnosticStatus.OK \
                    and values(status)[DRIVE_ACCEPTED_KEY] != '0':
                break
        assert status.level == DiagnosticStatus.OK, status
        warn = driver.wait_for_status(lambda s: s.level == DiagnosticStatus.WARN)
        error = driver.wait_for_status(lambda s: s.level == DiagnosticStatus.ERROR)
    assert 'last input' in warn.message and 'drive.timeout = 0.6 s' in warn.message
    assert timeout < float(values(warn)[DRIVE_AGE_KEY]) <= 3 * timeout
    assert float(values(error)[DRIVE_AGE_KEY]) > 3 * timeout
    # Nothing extrapolated meanwhile: every output is one of the inputs, once.
    stamps = [stamp_ns(m) for m in driver.outputs()]
    assert set(stamps) <= sent and len(set(stamps)) == len(stamps), sorted(set(stamps) - sent)


def test_qos_overrides_reach_every_publisher_and_the_input(domain):
    namespace = '/qo'
    overrides = {
        f'qos_overrides.{namespace}/joint_states.publisher.reliability': 'best_effort',
        f'qos_overrides.{namespace}/camber_angle.publisher.depth': 3,
        f'qos_overrides.{namespace}/mechanism_markers.publisher.reliability': 'best_effort',
        'qos_overrides./diagnostics.publisher.depth': 7,
        f'qos_overrides.{namespace}/drive_joint_states.subscription.reliability': 'reliable',
    }
    with Listener(domain) as listener, drive_node(domain, namespace, **overrides) as node:
        graph = listener.node
        assert listener.wait_for(
            lambda: graph.get_publishers_info_by_topic(f'{namespace}/joint_states')
            and graph.get_subscriptions_info_by_topic(f'{namespace}/drive_joint_states'))

        def reliability(topic, kind='publishers'):
            infos = getattr(graph, f'get_{kind}_info_by_topic')(topic)
            return [info.qos_profile.reliability for info in infos
                    if info.node_name == 'macpherson_node']
        declared = get_parameters(listener, f'{namespace}/macpherson_node', list(overrides))
        endpoints = {
            'joint_states': reliability(f'{namespace}/joint_states'),
            'wheel_travel': reliability(f'{namespace}/wheel_travel'),
            'mechanism_markers': reliability(f'{namespace}/mechanism_markers'),
            'drive': reliability(f'{namespace}/drive_joint_states', 'subscriptions'),
        }
        node.stop()
    assert endpoints == {'joint_states': [ReliabilityPolicy.BEST_EFFORT],
                         'wheel_travel': [ReliabilityPolicy.RELIABLE],
                         'mechanism_markers': [ReliabilityPolicy.BEST_EFFORT],
                         'drive': [ReliabilityPolicy.RELIABLE]}
    assert declared == overrides
    assert 'unknown parameter' not in node.stderr and 'Traceback' not in node.stderr


def test_a_bad_qos_override_or_joint_ends_the_start_with_one_line(domain):
    for parameters, words in (
            ({'qos_overrides./wheel_travel.publisher.reliability': 'sometimes'},
             ('qos_overrides', 'sometimes')),
            ({'drive.mode': 'joint_state', 'drive.joint': 'strut_top_joint'},
             ("drive.joint = 'strut_top_joint'", 'lower-arm joint'))):
        result = run_node_to_exit(domain, params_file=CONFIG, parameters=parameters,
                                  executable=executable())
        assert result.returncode == 1, result.stderr
        lines = [line for line in result.stderr.splitlines() if 'FATAL' in line]
        assert len(lines) == 1 and all(word in lines[0] for word in words), result.stderr
        assert 'Traceback' not in result.stderr


def test_a_managed_corner_follows_only_while_active(domain):
    namespace = '/life'
    node_name = f'{namespace}/macpherson_node'
    topic = f'{namespace}/drive_joint_states'
    with Listener(domain) as listener, drive_node(domain, namespace, managed=True):
        graph = listener.node
        assert change_state(listener, node_name, Transition.TRANSITION_CONFIGURE)
        time.sleep(0.5)
        assert graph.count_subscribers(topic) == 0  # configured, not active: no input
        assert change_state(listener, node_name, Transition.TRANSITION_ACTIVATE)
        driver = Driver(listener, namespace)
        first = driver.send_and_receive(START_NS, [LOWER_ARM], [0.05])
        assert change_state(listener, node_name, Transition.TRANSITION_DEACTIVATE)
        assert listener.wait_for(lambda: graph.count_subscribers(topic) == 0)
        driver.send(START_NS + STEP_NS, [LOWER_ARM], [0.051])
        time.sleep(0.5)
        inactive = len(driver.outputs())
        # Activation starts a fresh drive: an earlier stamp is accepted again.
        assert change_state(listener, node_name, Transition.TRANSITION_ACTIVATE)
        assert listener.wait_for(lambda: driver.publisher.get_subscription_count() > 0)
        again = driver.send_and_receive(START_NS - STEP_NS, [LOWER_ARM], [0.04])
    assert inactive == 1
    assert matches_corner(first, CORNER, DESIGN_CAMBER) and first.position[0] == 0.05
    assert stamp_ns(again) == START_NS - STEP_NS and again.position[0] == 0.04
