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

"""iscm_node's drives over real DDS: joint_state (forward, inverse), oscillate, QoS overrides."""

import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
import drive_client
from drive_client import DRIVE_TOPIC, START_NS, STEP_NS, values
from helpers import angle_difference
from iscm_ros.drives import Refusal, sine_motion
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.node.diagnostics import DRIVE_ACCEPTED_KEY, DRIVE_AGE_KEY, REFUSED_KEY
from lifecycle_client import change_state
from lifecycle_msgs.msg import Transition
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import (get_parameters, Listener, NodeProcess, run_node_to_exit,
                         set_parameters, stamp_ns)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from streams import assert_in_order, lost_ticks

pytestmark = pytest.mark.ros

DEFAULT = Geometry()
NODE_STATUS = 'iscm_node: kinematics'
JOINT_NAMES = ['crank_joint', 'slider_joint', 'coupler_joint']
COUPLER_TOPICS = ('coupler_length', 'coupler_velocity', 'coupler_acceleration')


def joint_state_node(domain, namespace, **parameters) -> NodeProcess:
    parameters = {'drive.mode': 'joint_state', **parameters}
    return NodeProcess(domain, namespace=namespace, parameters=parameters)


def lossless(namespace: str) -> dict:
    """Return the overrides that make the drive subscription reliable and deep (no drops)."""
    return drive_client.lossless(f'{namespace}/{DRIVE_TOPIC}')


class Driver(drive_client.Driver):
    """The test's side of iscm_node's drive_joint_states."""

    def __init__(self, listener: Listener, namespace: str, input_topic: str = DRIVE_TOPIC,
                 float_topics=COUPLER_TOPICS) -> None:
        super().__init__(listener, namespace, 'iscm_node', NODE_STATUS, float_topics,
                         input_topic)


def assert_state(message, expected, tolerance: float = 1e-9) -> None:
    """Assert a JointState equals ``expected`` (a MechanismState) in every field it carries."""
    assert angle_difference(message.position[0], expected.crank_angle) == pytest.approx(
        0.0, abs=tolerance)
    assert message.position[1] == pytest.approx(expected.slider_angle, abs=tolerance)
    assert message.position[2] == pytest.approx(expected.coupler_length, abs=tolerance)
    if len(message.velocity):
        assert list(message.velocity) == pytest.approx(
            [expected.crank_velocity, expected.slider_angular_velocity,
             expected.coupler_velocity], rel=1e-9, abs=tolerance)


def test_forward_crank_joint_reproduces_solve_state(domain):
    namespace = '/fwd'
    angles = [0.3 + 0.05 * k for k in range(12)]  # 5 rad/s at STEP_NS
    with Listener(domain) as listener, joint_state_node(domain, namespace):
        driver = Driver(listener, namespace)
        with_velocity = [driver.send_and_receive(START_NS + k * STEP_NS, ['crank_joint'],
                                                 [angle], [-2.0 - k])
                         for k, angle in enumerate(angles)]
        # A message without velocities: the node estimates them from 2 samples on.
        base = START_NS + 10 * 1_000_000_000
        estimated = [driver.send_and_receive(base + k * STEP_NS, ['other', 'crank_joint'],
                                             [7.0, angle])
                     for k, angle in enumerate(angles)]
        n = len(angles)
        driver.wait_for_counts({'coupler_length': 2 * n, 'coupler_velocity': 2 * n - 1,
                                'coupler_acceleration': 2 * n - 3})
        floats = {topic: [m.data for m in driver.outputs(topic)] for topic in COUPLER_TOPICS}
        markers = driver.outputs('mechanism_markers')
    for k, (message, angle) in enumerate(zip(with_velocity, angles)):
        assert stamp_ns(message) == START_NS + k * STEP_NS  # the input's stamp
        assert list(message.name) == JOINT_NAMES
        assert_state(message, solve_state(DEFAULT, angle, -2.0 - k))
    for k, (message, angle) in enumerate(zip(estimated, angles)):
        assert stamp_ns(message) == base + k * STEP_NS
        # The first sample of a series (after a gap > drive.timeout) knows no velocity yet.
        assert len(message.velocity) == (0 if k == 0 else 3)
        # A ramp: the filtered finite difference is its exact rate.
        omega = message.velocity[0] if k else 0.0
        assert omega == pytest.approx(0 if k == 0 else 5.0, rel=1e-9)
        assert_state(message, solve_state(DEFAULT, angle, omega))
    # Float64: positions always, velocities from the 2nd, accelerations from the 3rd sample
    # of each series (the first series carried velocities: accelerations from its 2nd).
    assert len(floats['coupler_length']) == 2 * n
    assert len(floats['coupler_velocity']) == 2 * n - 1
    assert len(floats['coupler_acceleration']) == (n - 1) + (n - 2)
    # The ramp's estimated alpha2 is 0: the coupler acceleration is that of omega2 = 5 alone.
    assert floats['coupler_acceleration'][-1] == pytest.approx(
        solve_state(DEFAULT, angles[-1], 5.0, 0.0).coupler_acceleration, rel=1e-6)
    assert markers, 'markers stopped: marker_divider counts accepted samples'


@pytest.mark.parametrize('side, sign', [('upper', 1.0), ('lower', -1.0)])
def test_inverse_coupler_joint_reproduces_solve_state(domain, side, sign):
    namespace = f'/inv_{side}'
    angles = [sign * (0.25 + 0.04 * k) for k in range(15)]
    omega = sign * 4.0
    with Listener(domain) as listener, joint_state_node(
            domain, namespace, **{'drive.joint': 'coupler_joint', 'drive.crank_side': side}):
        driver = Driver(listener, namespace)
        messages = []
        for k, angle in enumerate(angles):
            expected = solve_state(DEFAULT, angle, omega)
            messages.append(driver.send_and_receive(
                START_NS + k * STEP_NS, ['coupler_joint'], [expected.coupler_length],
                [expected.coupler_velocity]))
    for message, angle in zip(messages, angles):
        # The measured length and its rate give theta2 and omega2 back.
        assert_state(message, solve_state(DEFAULT, angle, omega))


def test_every_refusal_is_counted_and_nothing_published(domain):
    namespace = '/bad'
    lengths = (DEFAULT.min_coupler_length, DEFAULT.max_coupler_length)
    middle = sum(lengths) / 2
    coupler = ['coupler_joint']
    with Listener(domain) as listener, joint_state_node(
            domain, namespace, **{'drive.joint': 'coupler_joint', 'drive.max_rate': 1.0},
            **lossless(namespace)) as node:
        driver = Driver(listener, namespace)
        first = driver.send_and_receive(START_NS, coupler, [middle])
        refused = [
            (Refusal.WRONG_LENGTH, START_NS + 1 * STEP_NS, coupler, [], []),
            (Refusal.WRONG_LENGTH, START_NS + 2 * STEP_NS, coupler, [middle], [1.0, 2.0]),
            (Refusal.JOINT_MISSING, START_NS + 3 * STEP_NS, ['crank_joint'], [middle], []),
            (Refusal.NOT_FINITE, START_NS + 4 * STEP_NS, coupler, [math.nan], []),
            (Refusal.NOT_FINITE, START_NS + 5 * STEP_NS, coupler, [middle], [math.inf]),
            (Refusal.DUPLICATE, START_NS, coupler, [middle], []),
            (Refusal.OUT_OF_ORDER, START_NS - STEP_NS, coupler, [middle], []),
            (Refusal.OUT_OF_RANGE, START_NS + 6 * STEP_NS, coupler, [lengths[1] + 1e-6], []),
            (Refusal.OUT_OF_RANGE, START_NS + 6 * STEP_NS, coupler, [lengths[0] - 1e-6], []),
            # 1 mm in 1 ms = 1 m/s ... 2 mm: 2 m/s > drive.max_rate = 1 m/s
            (Refusal.TOO_FAST, START_NS + 1_000_000, coupler, [middle + 2e-3], []),
        ]
        for _, stamp, names, positions, velocities in refused:
            driver.send(stamp, names, positions, velocities)
        last = driver.send_and_receive(START_NS + 7 * STEP_NS, coupler, [middle + 1e-4])
        status = driver.wait_for_status(
            lambda s: values(s).get(DRIVE_ACCEPTED_KEY) == '2')
        time.sleep(1.1)  # past the WARN throttle's period
        driver.send(START_NS + 8 * STEP_NS, coupler, [math.nan])
        driver.wait_for_status(
            lambda s: values(s).get(REFUSED_KEY.format('not_finite')) == '3')
        published = driver.wait_for_counts(
            {'joint_states': 2, 'coupler_length': 2, 'coupler_velocity': 1})
        node.stop()
    assert [stamp_ns(first), stamp_ns(last)] == [START_NS, START_NS + 7 * STEP_NS]
    assert published == {'joint_states': 2, 'coupler_length': 2, 'coupler_velocity': 1}
    counts = values(status)
    for reason in Refusal:
        expected = sum(1 for entry in refused if entry[0] is reason)
        assert expected > 0, reason
        assert counts[REFUSED_KEY.format(reason.value)] == str(expected), reason
    # One WARN line for the burst (the first refusal), then one naming the held-back ones.
    warnings = [line for line in node.stderr.splitlines() if 'refused a sample' in line]
    assert len(warnings) == 2, warnings
    assert 'wrong_length' in warnings[0]
    assert 'not_finite' in warnings[1]
    assert f'{len(refused) - 1} more refused since the last warning' in warnings[1]


def test_out_of_order_and_duplicate_stamps_are_dropped(domain):
    namespace = '/order'
    stamps = [1, 2, 2, 3, 1, 5, 4, 5, 6]  # in STEP_NS
    with Listener(domain) as listener, joint_state_node(domain, namespace,
                                                        **lossless(namespace)):
        driver = Driver(listener, namespace)
        for stamp in stamps:
            driver.send(START_NS + stamp * STEP_NS, ['crank_joint'], [0.01 * stamp])
        driver.wait_for_status(lambda s: values(s).get(DRIVE_ACCEPTED_KEY) == '5')
        driver.wait_for_counts({'joint_states': 5})
        messages = driver.outputs()
        status = values(driver.status())
    assert [(stamp_ns(m) - START_NS) // STEP_NS for m in messages] == [1, 2, 3, 5, 6]
    for message in messages:
        step = (stamp_ns(message) - START_NS) // STEP_NS
        assert message.position[0] == pytest.approx(0.01 * step, abs=1e-15)
    assert status[REFUSED_KEY.format('duplicate')] == '2'
    assert status[REFUSED_KEY.format('out_of_order')] == '2'


@pytest.mark.parametrize('side, extreme', [('lower', -math.pi), ('upper', 0.0)])
def test_branch_stays_continuous_through_a_sweep_of_lengths(domain, side, extreme):
    """Lengths up to an extreme (L3max at theta2 = -pi, L3min at 0) and back: one side."""
    namespace = f'/sweep_{side}'
    sign = -1.0 if side == 'lower' else 1.0
    span, half = 0.6, 12
    # theta2 from the extreme + span to the extreme and back, on the crank_side.
    angles = [extreme - sign * span * abs(k - half) / half if side == 'lower'
              else extreme + span * abs(k - half) / half for k in range(2 * half + 1)]
    bounds = (DEFAULT.min_coupler_length, DEFAULT.max_coupler_length)
    lengths = [min(max(solve_state(DEFAULT, angle).coupler_length, bounds[0]), bounds[1])
               for angle in angles]
    with Listener(domain) as listener, joint_state_node(
            domain, namespace, **{'drive.joint': 'coupler_joint', 'drive.crank_side': side}):
        driver = Driver(listener, namespace)
        messages = [driver.send_and_receive(START_NS + k * STEP_NS, ['coupler_joint'],
                                            [length]) for k, length in enumerate(lengths)]
    published = [m.position[0] for m in messages]
    for message, angle, length in zip(messages, angles, lengths):
        # Near an extreme the length fixes theta2 to about sqrt(eps); elsewhere to 1e-9.
        tolerance = 1e-9 if abs(math.sin(angle)) > 0.1 else 1e-7
        assert angle_difference(message.position[0], angle) == pytest.approx(
            0.0, abs=tolerance)
        assert message.position[2] == pytest.approx(length, rel=1e-12)
        assert sign * math.sin(message.position[0]) >= -1e-7  # never the other root
    for earlier, later in zip(published, published[1:]):
        assert abs(angle_difference(later, earlier)) <= span / half + 1e-7


def test_remapped_input_topic(domain):
    namespace = '/rm'
    with Listener(domain) as listener, NodeProcess(
            domain, namespace=namespace, parameters={'drive.mode': 'joint_state'},
            remaps={'drive_joint_states': '/rig/sensor'}):
        driver = Driver(listener, namespace, input_topic='/rig/sensor')
        message = driver.send_and_receive(START_NS, ['crank_joint'], [1.25])
        subscribers = listener.node.count_subscribers(f'{namespace}/drive_joint_states')
    assert subscribers == 0
    assert_state(message, solve_state(DEFAULT, 1.25))


def test_qos_overrides_change_the_endpoints(domain):
    namespace = '/qo'
    overrides = {
        f'qos_overrides.{namespace}/joint_states.publisher.reliability': 'best_effort',
        f'qos_overrides.{namespace}/drive_joint_states.subscription.reliability': 'reliable',
    }
    with Listener(domain) as listener, joint_state_node(domain, namespace,
                                                        **overrides) as node:
        graph = listener.node
        assert listener.wait_for(
            lambda: graph.get_publishers_info_by_topic(f'{namespace}/joint_states')
            and graph.get_subscriptions_info_by_topic(f'{namespace}/drive_joint_states'))
        joint_states = graph.get_publishers_info_by_topic(f'{namespace}/joint_states')
        coupler = graph.get_publishers_info_by_topic(f'{namespace}/coupler_length')
        drive = graph.get_subscriptions_info_by_topic(f'{namespace}/drive_joint_states')
        declared = get_parameters(listener, f'{namespace}/iscm_node', list(overrides))
        node.stop()
    assert [info.qos_profile.reliability for info in joint_states] == [
        ReliabilityPolicy.BEST_EFFORT]
    # The override is the topic's own: the other state topics stay reliable.
    assert [info.qos_profile.reliability for info in coupler] == [ReliabilityPolicy.RELIABLE]
    assert [info.qos_profile.reliability for info in drive] == [ReliabilityPolicy.RELIABLE]
    assert declared == overrides
    assert 'unknown parameter' not in node.stderr


def test_qos_overrides_from_a_parameter_file(domain, tmp_path):
    params = tmp_path / 'qos.yaml'
    params.write_text('/**:\n  ros__parameters:\n    qos_overrides:\n'
                      '      /pf/coupler_length:\n        publisher:\n'
                      '          reliability: best_effort\n')
    with Listener(domain) as listener, NodeProcess(domain, params_file=str(params),
                                                   namespace='/pf'):
        graph = listener.node
        assert listener.wait_for(lambda: graph.get_publishers_info_by_topic('/pf/joint_states')
                                 and graph.get_publishers_info_by_topic('/pf/coupler_length'))
        coupler = graph.get_publishers_info_by_topic('/pf/coupler_length')
        joint_states = graph.get_publishers_info_by_topic('/pf/joint_states')
    assert [info.qos_profile.reliability for info in coupler] == [ReliabilityPolicy.BEST_EFFORT]
    assert [info.qos_profile.reliability for info in joint_states] == [
        ReliabilityPolicy.RELIABLE]


def test_a_bad_qos_override_ends_the_start_with_one_line(domain):
    result = run_node_to_exit(domain, parameters={
        'qos_overrides./joint_states.publisher.reliability': 'sometimes'})
    assert result.returncode == 1
    assert 'Traceback' not in result.stderr
    lines = [line for line in result.stderr.splitlines() if 'FATAL' in line]
    assert len(lines) == 1 and 'qos_overrides' in lines[0] and 'sometimes' in lines[0], \
        result.stderr


def test_timeout_reaches_warn_then_error(domain):
    namespace = '/late'
    timeout = 0.6
    with Listener(domain) as listener, joint_state_node(domain, namespace,
                                                        **{'drive.timeout': timeout}):
        driver = Driver(listener, namespace)
        stamp, sent = START_NS, set()
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:  # feed until the diagnostics say OK
            stamp += STEP_NS
            sent.add(stamp)
            driver.send(stamp, ['crank_joint'], [1e-3 * (stamp - START_NS) / STEP_NS])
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
    assert 'last input' in error.message
    # Nothing extrapolated meanwhile: every output is one of the inputs, once.
    stamps = [stamp_ns(m) for m in driver.outputs()]
    assert set(stamps) <= sent and len(set(stamps)) == len(stamps), sorted(set(stamps) - sent)


def test_managed_node_follows_only_while_active(domain):
    namespace = '/life'
    node_name = f'{namespace}/iscm_node'
    topic = f'{namespace}/drive_joint_states'
    with Listener(domain) as listener, joint_state_node(domain, namespace, managed=True):
        graph = listener.node
        assert change_state(listener, node_name, Transition.TRANSITION_CONFIGURE)
        time.sleep(0.5)
        assert graph.count_subscribers(topic) == 0  # configured, not active: no input
        assert change_state(listener, node_name, Transition.TRANSITION_ACTIVATE)
        driver = Driver(listener, namespace)
        message = driver.send_and_receive(START_NS, ['crank_joint'], [0.5])
        assert change_state(listener, node_name, Transition.TRANSITION_DEACTIVATE)
        assert listener.wait_for(lambda: graph.count_subscribers(topic) == 0)
        driver.send(START_NS + STEP_NS, ['crank_joint'], [0.51])
        time.sleep(0.5)
        inactive = len(driver.outputs())
        # Activation starts a fresh drive: an earlier stamp is accepted again.
        assert change_state(listener, node_name, Transition.TRANSITION_ACTIVATE)
        assert listener.wait_for(lambda: driver.publisher.get_subscription_count() > 0)
        again = driver.send_and_receive(START_NS - STEP_NS, ['crank_joint'], [0.52])
    assert_state(message, solve_state(DEFAULT, 0.5))
    assert inactive == 1
    assert_state(again, solve_state(DEFAULT, 0.52))


def test_runtime_limits_and_geometry_apply_to_the_drive(domain):
    namespace = '/limits'
    node_name = f'{namespace}/iscm_node'
    with Listener(domain) as listener, joint_state_node(domain, namespace,
                                                        **lossless(namespace)):
        driver = Driver(listener, namespace)
        driver.send_and_receive(START_NS, ['crank_joint'], [0.0])
        # 0.5 rad in 10 ms = 50 rad/s: accepted at max_rate 100, refused at 10.
        results = set_parameters(listener, node_name, {'drive.max_rate': 10.0,
                                                       'ground_length': 0.040})
        assert all(result.successful for result in results), results
        driver.send(START_NS + STEP_NS, ['crank_joint'], [0.5])
        driver.wait_for_status(lambda s: values(s).get(REFUSED_KEY.format('too_fast')) == '1')
        message = driver.send_and_receive(START_NS + 2 * STEP_NS, ['crank_joint'], [0.05])
        refused = set_parameters(listener, node_name, {'drive.timeout': 0.0})
    assert not refused[0].successful and 'drive.timeout' in refused[0].reason
    assert_state(message, solve_state(Geometry(ground_length=0.040), 0.05, 2.5))


def test_oscillate_matches_sine_motion(domain):
    namespace = '/osc'
    offset, amplitude, frequency = 0.3, 0.4, 2.0
    angular = 2.0 * math.pi * frequency
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace, parameters={
            'drive.mode': 'oscillate', 'drive.offset': offset, 'drive.amplitude': amplitude,
            'drive.frequency': frequency}):
        listener.subscribe(f'{namespace}/joint_states', JointState)
        listener.subscribe(f'{namespace}/coupler_acceleration', Float64)
        listener.wait_for_messages(f'{namespace}/joint_states', 5)
        listener.clear()
        messages = listener.wait_for_messages(f'{namespace}/joint_states', 80)
        accelerations = [m.data for m in listener.received(f'{namespace}/coupler_acceleration')]
    first = messages[0]
    # The timeline starts at the node's first tick, before this listener saw one: the phase
    # of the first message received, from its theta2 and omega2.
    phase = math.atan2((first.position[0] - offset) / amplitude,
                       first.velocity[0] / (amplitude * angular))
    crank = []
    for message in messages:
        time_s = phase / angular + (stamp_ns(message) - stamp_ns(first)) * 1e-9
        angle, velocity, acceleration = sine_motion(offset, amplitude, frequency, time_s)
        crank.append((angle, velocity, acceleration))
        assert angle_difference(message.position[0], angle) == pytest.approx(0.0, abs=1e-9)
        assert message.velocity[0] == pytest.approx(velocity, abs=1e-9)
        assert_state(message, solve_state(DEFAULT, angle, velocity, acceleration))
    # alpha2 is in the coupler acceleration: the same ticks as joint_states, in order (a
    # value may miss its JointState only where the listener lost one).
    series = [solve_state(DEFAULT, *motion).coupler_acceleration for motion in crank]
    lost = lost_ticks([stamp_ns(m) for m in messages], 10_000_000)
    assert_in_order(series, accelerations, lost, 50, tolerance=1e-9, rel=1e-7,
                    label='coupler_acceleration')


def test_oscillate_follows_sim_time_exactly(domain):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock

    namespace = '/oscsim'
    offset, amplitude, frequency = -0.2, 0.7, 1.5
    topic = f'{namespace}/joint_states'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace, parameters={
            'drive.mode': 'oscillate', 'drive.offset': offset, 'drive.amplitude': amplitude,
            'drive.frequency': frequency, 'use_sim_time': True}):
        subscription = listener.subscribe(topic, JointState)
        clock = listener.node.create_publisher(Clock, '/clock', QoSProfile(depth=10))
        # Both matched before the first /clock: the first tick is received.
        assert listener.wait_for(lambda: subscription.get_publisher_count() > 0)
        assert listener.wait_for(lambda: clock.get_subscription_count() > 0)
        # Step the clock until 40 samples arrived (a tick the listener lost costs a step).
        step, deadline = 0, time.monotonic() + 30.0
        while len(listener.received(topic)) < 40 and time.monotonic() < deadline:
            sim_ns = 500 * 1_000_000_000 + step * 50_000_000
            clock.publish(Clock(clock=Time(sec=sim_ns // 1_000_000_000,
                                           nanosec=sim_ns % 1_000_000_000)))
            step += 1
            time.sleep(0.01)
        messages = listener.wait_for_messages(topic, 40)
    # The sine starts (phase 0) at the node's first tick: a /clock time.  The listener may
    # have lost that tick's message on a loaded host (the writer not matched yet): then the
    # start is the earliest clock time before the first received stamp that fits it.
    first = stamp_ns(messages[0])
    assert first >= 500 * 1_000_000_000 and (first - 500 * 1_000_000_000) % 50_000_000 == 0
    # (Angle and velocity: one angle of a sine fits a rising and a falling phase.)

    def fits(begin):
        angle, velocity, _ = sine_motion(offset, amplitude, frequency, (first - begin) * 1e-9)
        return (abs(angle_difference(messages[0].position[0], angle)) <= 1e-9
                and abs(messages[0].velocity[0] - velocity) <= 1e-9)

    starts = [begin for begin in range(500 * 1_000_000_000, first + 1, 50_000_000)
              if fits(begin)]
    assert starts, f'the first sample received ({first} ns) fits no start of the sine'
    start = starts[0]
    if start == first:
        assert messages[0].position[0] == pytest.approx(offset, abs=1e-12)  # phase 0
    for message in messages:
        assert (stamp_ns(message) - start) % 50_000_000 == 0  # the simulated times
        angle, velocity, _ = sine_motion(offset, amplitude, frequency,
                                         (stamp_ns(message) - start) * 1e-9)
        assert angle_difference(message.position[0], angle) == pytest.approx(0.0, abs=1e-9)
        assert message.velocity[0] == pytest.approx(velocity, abs=1e-9)


def test_oscillate_frequency_change_keeps_the_phase_continuous(domain):
    namespace = '/oscf'
    amplitude = 0.4
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace, parameters={
            'drive.mode': 'oscillate', 'drive.amplitude': amplitude, 'drive.frequency': 2.0,
            'publish_rate': 200.0}):
        topic = f'{namespace}/joint_states'
        listener.subscribe(topic, JointState)
        listener.wait_for_messages(topic, 50)
        results = set_parameters(listener, f'{namespace}/iscm_node', {'drive.frequency': 0.5})
        assert results[0].successful, results[0].reason
        count = len(listener.received(topic))
        messages = listener.wait_for_messages(topic, count + 100)
    slow = 2.0 * math.pi * 0.5 * amplitude  # the largest |omega2| at 0.5 Hz
    assert abs(messages[-1].velocity[0]) <= slow + 1e-12
    fast = 2.0 * math.pi * 2.0 * amplitude
    for earlier, later in zip(messages, messages[1:]):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        # No jump: theta2 moves at most by the larger |omega2| times dt.
        assert abs(angle_difference(later.position[0], earlier.position[0])) \
            <= fast * dt + 1e-9


@pytest.mark.parametrize('age, level', [(0.4, DiagnosticStatus.OK), (0.6, DiagnosticStatus.WARN),
                                        (1.6, DiagnosticStatus.ERROR)])
def test_status_takes_the_drive_level_instead_of_the_rate(age, level):
    from iscm_ros.drives import input_age
    from iscm_ros.node.diagnostics import build_status, drive_health, RateMonitor
    from iscm_ros.parameters import build_config

    config = build_config({'drive.mode': 'joint_state'})
    now_ns = 10 * 1_000_000_000
    drive = drive_health('crank_joint', input_age(now_ns, now_ns - int(age * 1e9), 0, 0.5), 7,
                         {Refusal.TOO_FAST: 3})
    status = build_status('n', 'h', config, RateMonitor().stats(now_ns, 100.0), 0, None,
                          drive=drive)
    assert status.level == level
    assert ('drive input' in status.message) and ('no sample published' not in status.message)
    counts = values(status)
    assert counts[DRIVE_ACCEPTED_KEY] == '7' and counts[REFUSED_KEY.format('too_fast')] == '3'
    assert counts[REFUSED_KEY.format('duplicate')] == '0'
