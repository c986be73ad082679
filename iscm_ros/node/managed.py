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
The node skeleton of the package: lifecycle, parameter changes, diagnostics, ticks.

:class:`ManagedNode` (mix in before ``Node``) runs everything a node of the package does
the same way: the start-up (validate the start-up values once, declare the parameters
with :func:`parameter_descriptor`, /diagnostics, then start or wait unconfigured), the
lifecycle transitions (rclpy's ``LifecycleNodeMixin`` with its ``on_*`` callbacks), the
parameter-change cycle (validate a requested set whole, apply it, re-anchor, re-create
the tick timer at a new ``publish_rate``, the inputs kept), /diagnostics at 1 Hz, and the
ticks: a timer at ``publish_rate`` (on the process's
:class:`~iscm_ros.node.tick_loop.TickLoop` for wall-clock ticks under
:func:`~iscm_ros.node.runtime.run`, else an rclpy timer) or, in ``drive.mode:
joint_state``, one sample per accepted ``drive_joint_states`` message
(:class:`~iscm_ros.node.drive_input.DriveInput`).  Every sample is checked before it is
published, counted and logged when it is not (a guarded sample), and published on the
state topics (:class:`~iscm_ros.node.state_publisher.StatePublisher`) and, every N-th,
on the latched markers topic.

A node supplies only its own parts:

==========================  =============================================================
part                        what the node supplies
==========================  =============================================================
``table``                   its parameters (:class:`~iscm_ros.parameters.spec.NodeTable`:
                            name, specs, ``build_config``); the config it builds is a
                            :class:`~iscm_ros.parameters.node_wide.NodeWideConfig` with a
                            ``joint_drive`` (:class:`~iscm_ros.parameters.drive.JointDrive`)
``layout``                  its state topics (:class:`~iscm_ros.node.state_publisher.StateLayout`);
``_layout(c)``              optional: a mode's own (``layout`` by default)
``status_builder``          its diagnostics status (:mod:`iscm_ros.node.diagnostics`), and
``diagnostics_name``        the status name after the node's (``'kinematics'``)
``motion_name``             what the timeline moves, for the log (``'crank'``)
``_timeline_motion(c)``     a timer mode's (start, rate, acceleration) of the
                            :class:`~iscm_ros.kinematics.CrankTimeline` (a phase 2 pi f t,
                            a crank angle ...), evaluated at every tick; None for a
                            self-timed mode (a plant stepping on its own grid)
``_solve_tick(t, motion)``  the sample at a tick: node clock ``t`` [ns] and the timeline's
                            (position, rate, acceleration) there
``_step_tick(t)``           a self-timed mode's tick: ``(stamp_ns, sample)`` of its state
                            at node clock ``t`` [ns] (when the tick was due), or None
                            when nothing is new
``_create_drive(c, t)``     the pure joint_state drive (``offer``/``age``/``gate``/
                            ``set_limits``, e.g. :class:`~iscm_ros.drives.CrankDrive`)
``_solve_input(result)``    ``(stamp_ns, sample, order)`` of an accepted drive sample
                            (``order``: the derivatives known, 0 to 2)
``_create_markers(c)``      its markers (``update(sample, stamp_ns)``, ``complete``)
``_prepare(c)``             optional: what its solve needs from a new config
``_start_inputs()``,        optional: a timer mode's own input subscriptions, created
``_stop_inputs()``          with the ticks and destroyed with them
``input_modes``             the ``drive.mode`` values in which it subscribes to an input
                            topic (``joint_state``'s drive, and the modes of its
                            ``_start_inputs``): :attr:`ManagedNode.has_inputs`, which
                            ``executor: auto`` asks (:mod:`iscm_ros.node.runtime`)
``_runtime_refusal(v)``     optional: why a runtime change of ``v`` (name -> value) is
                            refused in the config in force, before it is validated
``_add_status(s, t)``       optional: add a mode's own judgement and values to the status
``_reconfigure(old, set)``  apply a runtime change to its parts (markers, drive model;
                            :meth:`ManagedNode._reanchor` keeps the motion continuous)
``_describe()``             the one log line of the config in force
==========================  =============================================================

A sample is any tuple of floats with named fields (a NamedTuple); a solve that must not
be published raises :class:`Unpublishable` with it.  A new node is a class
``NewNode(ManagedNode, Node)`` with these parts and a ``main`` calling
:func:`~iscm_ros.node.runtime.run`; a new timer mode is a branch of its
``_timeline_motion`` and ``_solve_tick`` (or, self-timed, of ``_step_tick``).

configure validates first: a refused set is FAILURE (stays unconfigured), its one-line
reason in the log and in ``_refusal`` for the diagnostics.  Any exception inside a
transition is one ERROR line and ERROR, so rclpy goes to error processing, whose
``on_error`` releases everything and returns to unconfigured: never a traceback.  The
mixin does nothing until the node calls ``LifecycleNodeMixin.__init__`` (only when
``managed`` is true), so an unmanaged node has no lifecycle services.  While inactive the
motion is frozen: activate re-anchors the timeline so that it resumes from the last
published sample, as if the pause had not happened; with the joint_state drive, activate
creates the subscription and a fresh drive, deactivate destroys it.
"""

from __future__ import annotations

from typing import Any, Callable, ClassVar, Optional

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import DIAGNOSTICS_QOS_DEPTH, DIAGNOSTICS_TOPIC, MARKERS_TOPIC
from iscm_ros.kinematics import CrankTimeline, TickClock
from iscm_ros.node.diagnostics import build_diagnostic_array, idle_status, RateMonitor
from iscm_ros.node.drive_input import (DriveInput, is_qos_override, QOS_OVERRIDES,
                                       qos_overrides_checked)
from iscm_ros.node.state_publisher import StateLayout, StatePublisher
from iscm_ros.node.tick_loop import TickLoop
from iscm_ros.parameters import ConfigError, ParameterSpec
from iscm_ros.parameters.drive import DRIVE_LIMIT_PARAMETERS, FOLLOW_MODE
from iscm_ros.parameters.spec import NodeTable, plain
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

DIAGNOSTICS_PERIOD = 1.0


def parameter_descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """Return the descriptor of ``spec``: its description, read-only flag and range."""
    # Dynamic typing lets a wrongly typed set_parameters reach our validation, whose
    # reason names the parameter and the fix (rclpy's own says only the two types).
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                                     dynamic_typing=True)
    if spec.maximum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=spec.minimum, to_value=spec.maximum, step=0.0)]
    return descriptor


class Unpublishable(Exception):
    """A solved (or half-solved) sample that must not be published: the node guards it."""

    def __init__(self, sample: Any, where: str = '') -> None:
        super().__init__(sample)
        #: What was refused (None when the solve raised before a sample existed).
        self.sample = sample
        #: Where, for the log line (e.g. ``' at wheel_travel 0.01 m'``).
        self.where = where


class ManagedNode(LifecycleNodeMixin):
    """
    The skeleton over the parts above; a node is ``class N(ManagedNode, Node)``.

    A plain Node unless the read-only parameter ``managed`` is true: only then does it
    initialise its lifecycle part (state machine and ``~/change_state`` services).
    """

    # --- the node's parts -----------------------------------------------------------------
    table: ClassVar[NodeTable]
    layout: ClassVar[StateLayout]
    status_builder: ClassVar[Callable[..., Any]]
    diagnostics_name: ClassVar[str]
    motion_name: ClassVar[str]
    #: The drive.mode values in which the node subscribes to an input topic.
    input_modes: ClassVar[frozenset[str]] = frozenset({FOLLOW_MODE})

    def _timeline_motion(self, config: Any) -> tuple[float, float, float]:
        raise NotImplementedError

    def _solve_tick(self, now_ns: int, motion: tuple[float, float, float]) -> Any:
        raise NotImplementedError

    def _step_tick(self, now_ns: int) -> Optional[tuple[int, Any]]:
        raise NotImplementedError

    def _create_drive(self, config: Any, start_ns: int) -> Any:
        raise NotImplementedError

    def _solve_input(self, result: Any) -> tuple[int, Any, int]:
        raise NotImplementedError

    def _create_markers(self, config: Any) -> Any:
        raise NotImplementedError

    def _prepare(self, config: Any) -> None:
        """Compute what the node's solve needs from ``config`` (nothing by default)."""

    def _layout(self, config: Any) -> StateLayout:
        """Return the state topics of ``config``'s mode (:attr:`layout` by default)."""
        return self.layout

    def _start_inputs(self) -> None:
        """Create a timer mode's own input subscriptions (none by default)."""

    def _stop_inputs(self) -> None:
        """Destroy what :meth:`_start_inputs` created (nothing by default); idempotent."""

    def _runtime_refusal(self, values: dict[str, Any]) -> Optional[str]:
        """Return why a runtime change of ``values`` is refused up front (None: validate)."""
        return None

    def _add_status(self, status: Any, now_ns: int) -> None:
        """Add a mode's own judgement and values to the diagnostics ``status`` (in place)."""

    def _reconfigure(self, old: Any, changed: set[str]) -> None:
        raise NotImplementedError

    def _describe(self) -> str:
        raise NotImplementedError

    # --- start-up -------------------------------------------------------------------------
    #: Whether the node runs managed (the read-only parameter ``managed``).
    managed: bool = False
    #: Why the last configure failed, None after a successful one (for the diagnostics).
    _refusal: Optional[str] = None

    def __init__(self, tick_loop: Optional[TickLoop] = None, **kwargs: Any) -> None:
        """
        Initialise the node: validate, declare, publish diagnostics, start.

        The one validation of the start-up values: those rcl resolved (file-key matching,
        precedence), checked before declaring so a refusal names the rule, not a type.  A
        managed node reports a refusal at configure instead, and stays up unconfigured;
        an unmanaged one creates its outputs and starts publishing.  ``tick_loop``: the
        spin loop's timers (None: the node ticks on rclpy timers, in any executor).
        """
        table = self.table
        self._last_sample: Any = None
        self._validated: Any = None
        Node.__init__(self, table.node_name, **kwargs)
        for warning in table.unknown_parameter_warnings(self._parameter_overrides):
            self.get_logger().warning(warning)
        startup = {key: parameter.value for key, parameter in self._parameter_overrides.items()}
        table.specs['managed'].check(startup.get('managed', False))
        self.managed = startup.get('managed', False)
        self._config = None
        refusal = None
        try:
            config = table.build_config(startup)
        except ConfigError as error:
            if not self.managed:
                raise
            refusal = error
        try:
            self.declare_parameters('', [(spec.name, spec.default, parameter_descriptor(spec))
                                         for spec in table.parameters])
        except ParameterException:
            if refusal is None:
                raise
            # A double outside its descriptor range: no parameter can hold it, so even a
            # managed node cannot start with it.
            raise refusal from None
        self._use_sim_time = self.get_parameter('use_sim_time').value
        # Sim time ticks on /clock, which only an rclpy timer follows.
        self._tick_loop = None if self._use_sim_time else tick_loop
        self._timeline = self._ticks = None
        self.guarded_samples = 0
        self._rate_monitor = RateMonitor()
        self._timer = self._drive_input = None
        with qos_overrides_checked(DIAGNOSTICS_TOPIC):
            self._diagnostics_publisher = self.create_publisher(
                DiagnosticArray, DIAGNOSTICS_TOPIC, QoSProfile(depth=DIAGNOSTICS_QOS_DEPTH),
                qos_overriding_options=QOS_OVERRIDES)
        self._diagnostics_timer = self.create_timer(DIAGNOSTICS_PERIOD,
                                                    self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_on_set_parameters_callback(self._refuse_clock_change)
        self.add_post_set_parameters_callback(self._apply_parameters)
        if self.managed:
            LifecycleNodeMixin.__init__(self)
            self.get_logger().info('managed node: unconfigured, waiting for configure')
        else:
            self._create_outputs(config)
            self._start_ticks()
        if self._use_sim_time and self.get_clock().now().nanoseconds == 0:
            # Timers on ROS time do not fire before the first /clock message.
            self.get_logger().info('use_sim_time is true: waiting for /clock')

    @property
    def has_inputs(self) -> bool:
        """
        Whether the node subscribes to an input topic: in its drive.mode, or /clock.

        Both are read-only.  With ``use_sim_time`` rclpy subscribes to /clock, and the
        node's timer runs on it: an input like the others (under a flood as well).
        """
        return (self.get_parameter('drive.mode').value in self.input_modes
                or bool(self.get_parameter('use_sim_time').value))

    @property
    def config(self) -> Any:
        """Return the parameter set in force (None while a managed node is unconfigured)."""
        return self._config

    @property
    def lifecycle_state(self) -> Optional[str]:
        """Return the lifecycle state's label ('active', ...); None for an unmanaged node."""
        return self._state_machine.current_state[1] if self.managed else None

    # --- outputs: what configure creates and cleanup releases -----------------------------
    def _create_outputs(self, config: Any) -> None:
        # Every publisher made from here on is an output (StatePublisher keeps only their
        # publish methods): cleanup destroys them all, also after a failure half-way.
        self._publishers_before_outputs = set(self.publishers)
        self._config = config
        # A timer mode's motion, anchored, never integrated; the joint_state drive and a
        # self-timed mode have none.
        motion = None if config.joint_drive.mode == FOLLOW_MODE else self._timeline_motion(
            config)
        self._timeline = None if motion is None else CrankTimeline(*motion)
        self._ticks = None if self._timeline is None else TickClock(self._timeline,
                                                                    self._use_sim_time)
        self._last_sample = None
        self._ticks_to_markers = 1
        self._marker_divider = config.marker_divider
        self._prepare(config)
        self._state_publisher = self._create_state_publisher(config)
        self._markers = self._create_markers(config)
        self._marker_publisher = self._create_marker_publisher()
        self.get_logger().info(self._describe())

    def _create_state_publisher(self, config: Any) -> StatePublisher:
        """Return the state topics' publisher, with their QoS overrides."""
        layout = self._layout(config)
        with qos_overrides_checked('the state topics'):
            publisher = StatePublisher(
                self, layout.fields, config.joint_names, layout.position_fields,
                layout.velocity_fields, layout.float_topics,
                qos_overriding_options=QOS_OVERRIDES,
                float_orders=[layout.float_orders[topic] for topic in layout.float_topics])
        if not publisher.serialised:
            self.get_logger().info('middleware encoding differs from CDR little endian: '
                                   'publishing typed messages')
        return publisher

    def _create_marker_publisher(self) -> Any:
        # One latched topic holds the whole picture (static parts + the latest moving
        # parts), so RViz or Foxglove joining late draws the complete mechanism.
        with qos_overrides_checked(MARKERS_TOPIC):
            return self.create_publisher(
                MarkerArray, MARKERS_TOPIC,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL),
                qos_overriding_options=QOS_OVERRIDES)

    def _release_outputs(self) -> None:
        """Stop, then destroy every publisher made since configure; idempotent."""
        self._stop_ticks()
        if self._config is None:
            return
        for publisher in [p for p in self.publishers
                          if p not in self._publishers_before_outputs]:
            self.destroy_publisher(publisher)
        self._state_publisher = None
        self._markers = self._marker_publisher = None
        self._config = self._timeline = self._ticks = None

    # --- ticks: a timer, or the joint_state drive -----------------------------------------
    def _start_ticks(self) -> None:
        """Start publishing: the tick timer, or (joint_state) the drive subscription."""
        config = self._config
        if config.joint_drive.mode != FOLLOW_MODE:
            self._start_inputs()
            self._start_timer()
            return
        drive = self._create_drive(config, self.get_clock().now().nanoseconds)
        self._drive_input = DriveInput(self, drive, self._follow)

    def _start_timer(self) -> None:
        """Create the tick timer at ``publish_rate``."""
        period_s = 1.0 / self._config.publish_rate
        callback = self._tick if self._ticks is not None else self._self_timed_tick
        if self._tick_loop is not None:
            self._timer = self._tick_loop.create_timer(period_s, callback)
        else:
            self._timer = self.create_timer(period_s, callback)

    def _stop_timer(self) -> None:
        if self._timer is not None:
            if self._tick_loop is not None:
                self._tick_loop.destroy_timer(self._timer)
            else:
                self.destroy_timer(self._timer)
            self._timer = None

    def _stop_ticks(self) -> None:
        """Destroy the tick timer (and its inputs) or the drive subscription: frozen."""
        self._stop_timer()
        self._stop_inputs()
        if self._drive_input is not None:
            self._drive_input.destroy()
            self._drive_input = None

    def _resume(self) -> None:
        if self._ticks is not None:
            # Carry the state of the last sample to now: no jump over the pause.
            self._ticks.resume(self.get_clock().now().nanoseconds)
        self._rate_monitor.reset()
        self._start_ticks()

    def _reanchor(self, **rates: Optional[float]) -> None:
        """
        Re-anchor the timeline now: the position stays continuous, ``rates`` apply from here.

        ``rates``: :meth:`~iscm_ros.kinematics.CrankTimeline.reanchor`'s ``velocity`` and
        ``acceleration``.  Inactive, the motion is frozen at the last tick: re-anchor there.
        """
        now_ns = self.get_clock().now().nanoseconds
        if self._timer is None and self._ticks.last_ns is not None:
            now_ns = self._ticks.last_ns
        self._timeline.reanchor(now_ns, now_ns, **rates)

    def _tick(self) -> None:
        # The clock handle's time point: the same ns as Clock.now(), without its Time object.
        now_ns = self.get_clock().handle.get_now().nanoseconds
        jumped_back_ns = self._ticks.advance(now_ns)
        if jumped_back_ns is None:
            return  # no /clock yet, or a paused one: no duplicate stamps
        if jumped_back_ns:
            self.get_logger().warning(
                f'clock jumped back {jumped_back_ns * 1e-9:.6g} s: re-anchoring '
                f'the {self.motion_name} at the new time')
            self._rate_monitor.reset()
        try:
            sample = self._solve_tick(now_ns, self._timeline.at(now_ns))
        except Unpublishable as refused:
            self._guard(now_ns, refused)
            return
        self._last_sample = sample
        self._publish(now_ns, sample)
        self._rate_monitor.tick(now_ns)

    def _self_timed_tick(self) -> None:
        # The node clock at the deadline the spin loop ran this tick for: a plant stepping
        # to the last grid time at or before it sees one step per tick however late (or
        # early) the wakes are, where the wake's own time would now and then find none due
        # and publish two steps at the next (an rclpy timer tells no lateness: 0).
        # (The lateness read next to the node clock: a stall before this line shifts both.)
        late_ns = 0 if self._tick_loop is None else (
            self._tick_loop.now_ns() - self._timer.deadline_ns)
        now_ns = self.get_clock().handle.get_now().nanoseconds
        due_ns = now_ns - late_ns
        try:
            stepped = self._step_tick(due_ns)
        except Unpublishable as refused:
            self._guard(now_ns, refused)
            return
        if stepped is None:
            return  # no step due, no clock yet, or a stopped plant: nothing new
        stamp_ns, sample = stepped
        self._last_sample = sample
        self._publish(stamp_ns, sample)
        self._rate_monitor.tick(now_ns)

    def _follow(self, result: Any, receipt_ns: int) -> None:
        """Publish one accepted drive sample, stamped with its own stamp."""
        try:
            stamp_ns, sample, order = self._solve_input(result)
        except Unpublishable as refused:
            self._guard(receipt_ns, refused)
            return
        self._last_sample = sample
        self._publish(stamp_ns, sample, order)
        self._rate_monitor.tick(receipt_ns)

    def _guard(self, now_ns: int, refused: Unpublishable) -> None:
        self.guarded_samples += 1
        self._rate_monitor.guard(now_ns)
        self.get_logger().warning(
            f'guarded an invalid sample ({self.guarded_samples} so far){refused.where}: '
            f'{refused.sample}', throttle_duration_sec=5.0)

    def _publish(self, stamp_ns: int, sample: Any, order: int = 2) -> None:
        """Publish ``sample`` (its fields known up to derivative ``order``) and the markers."""
        if order == 2:
            self._state_publisher.publish(stamp_ns, sample)
        else:
            self._state_publisher.publish_known(stamp_ns, sample, order)
        if self._marker_divider:
            self._ticks_to_markers -= 1
            if self._ticks_to_markers <= 0:
                self._ticks_to_markers = self._marker_divider
                self._markers.update(sample, stamp_ns)
                self._marker_publisher.publish(self._markers.complete)

    # --- parameters -----------------------------------------------------------------------
    def _values_in_force(self) -> dict[str, Any]:
        return {name: plain(self.get_parameter(name).value) for name in self.table.specs}

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        # rclpy declares (and checks) its own qos_overrides.* when a publisher is made.
        parameters = [p for p in parameters if not is_qos_override(p.name)]
        if not parameters:
            return SetParametersResult(successful=True)
        self._validated = None
        if self._config is not None:
            reason = self._runtime_refusal({p.name: p.value for p in parameters})
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
        values = self._values_in_force()
        values.update({parameter.name: parameter.value for parameter in parameters})
        try:
            # Kept for _apply_parameters: building a config can be the costly part.
            self._validated = self.table.build_config(values)
        except ConfigError as error:
            for parameter in parameters:
                # rclpy already copied the refused value's type into the (dynamically typed)
                # descriptor: give it back the type of the value in force.
                self.set_descriptor(parameter.name, self.describe_parameter(parameter.name))
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _refuse_clock_change(self, parameters: list[Parameter]) -> SetParametersResult:
        """Refuse a runtime change of use_sim_time: the ticks' clock is chosen at start-up."""
        for parameter in parameters:
            if parameter.name == 'use_sim_time' and parameter.value != self._use_sim_time:
                return SetParametersResult(
                    successful=False,
                    reason=f'use_sim_time = {parameter.value!r}: read once at start-up (the '
                           'tick timer follows the clock chosen then); restart the node '
                           'with -p use_sim_time:=... to change it')
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        changed = {p.name for p in parameters if not is_qos_override(p.name)}
        if not changed:
            return  # rclpy's qos_overrides.*, declared while creating a publisher
        # rclpy applies exactly the set _validate_parameters has just accepted.
        validated, self._validated = self._validated, None
        old = self._config
        if old is None:
            return  # a managed node, unconfigured: configure reads the values in force
        config = self._config = validated or self.table.build_config(self._values_in_force())
        self._marker_divider = config.marker_divider
        self._reconfigure(old, changed)
        if self._drive_input is not None and changed & set(DRIVE_LIMIT_PARAMETERS):
            drive = config.joint_drive
            self._drive_input.drive.set_limits(drive.timeout, drive.cutoff_frequency,
                                               drive.max_rate)
        if config.publish_rate != old.publish_rate and self._timer is not None:
            # A new timer; a timer mode's input subscriptions stay (no rediscovery gap).
            self._stop_timer()
            self._start_timer()
        self.get_logger().info(self._describe())

    # --- diagnostics ----------------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        name = f'{self.get_name()}: {self.diagnostics_name}'
        state = self.lifecycle_state
        if state in (None, 'active'):
            stats = self._rate_monitor.stats(now_ns, self._config.publish_rate)
            drive = None if self._drive_input is None else self._drive_input.health(now_ns)
            status = self.status_builder(name, self.get_fully_qualified_name(), self._config,
                                         stats, self.guarded_samples, self._last_sample,
                                         lifecycle_state=state, drive=drive)
            self._add_status(status, now_ns)
        else:
            status = idle_status(name, self.get_fully_qualified_name(), state, self._refusal)
        self._diagnostics_publisher.publish(build_diagnostic_array([status], now_ns))

    # --- transitions ----------------------------------------------------------------------
    def _config_in_force(self) -> Any:
        return self.table.build_config(self._values_in_force())

    def _transition(self, name: str, action: Callable[[], None]) -> TransitionCallbackReturn:
        """Run ``action``: SUCCESS, or ERROR with a one-line log (rclpy then calls on_error)."""
        try:
            action()
        except Exception as error:  # noqa: B902 - any failure goes to error processing
            self.get_logger().error(f'{name} failed: {type(error).__name__}: {error}')
            return TransitionCallbackReturn.ERROR
        self.get_logger().info(f'{name}: done')
        return TransitionCallbackReturn.SUCCESS

    def on_configure(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Validate the parameters in force; FAILURE (logged, in diagnostics) if refused."""
        try:
            config = self._config_in_force()
        except ConfigError as error:
            self._refusal = str(error)
            self.get_logger().error(f'configure refused: {error}')
            return TransitionCallbackReturn.FAILURE
        self._refusal = None
        return self._transition('configure', lambda: self._create_outputs(config))

    def on_activate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Start publishing; the motion resumes from the last published sample."""
        return self._transition('activate', self._resume)

    def on_deactivate(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing: nothing is published, the motion is frozen."""
        return self._transition('deactivate', self._stop_ticks)

    def on_cleanup(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release the publishers, the markers and the motion."""
        return self._transition('cleanup', self._release_outputs)

    def on_shutdown(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release everything but the diagnostics, which go on saying 'finalized'."""
        return self._transition('shutdown', self._release_outputs)

    def on_error(self, previous: LifecycleState) -> TransitionCallbackReturn:
        """Release everything and go back to unconfigured."""
        self.get_logger().error(f'error processing after a failed transition from '
                                f'{previous.label}: releasing outputs, back to unconfigured')
        self._release_outputs()
        return TransitionCallbackReturn.SUCCESS
