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
The lifecycle transitions of the package's managed nodes (iscm_node, macpherson_node).

:class:`ManagedNode` is rclpy's ``LifecycleNodeMixin`` with its ``on_*`` callbacks
written once, in terms of three hooks each node provides:

=======================  ==============================================================
hook                     what the node does in it
=======================  ==============================================================
``_config_in_force()``   validate the parameters in force; raise ``ConfigError``
``_create_outputs(c)``   take config ``c``; create the state and marker publishers
``_resume()``            start publishing (timer or drive) on from the last sample
=======================  ==============================================================

and the output bookkeeping both nodes share, on their attributes: ``_stop_ticks()``
(destroy the tick timer or the drive subscription: the motion is frozen),
``_release_outputs()`` (stop, then destroy every publisher made since
``_publishers_before_outputs`` was taken; idempotent) and ``_create_marker_publisher()``.

configure validates first: a refused set is FAILURE (stays unconfigured), its one-line
reason in the log and in ``_refusal`` for the node's diagnostics.  Any exception
inside a transition is one ERROR line and ERROR, so rclpy goes to error processing, whose
``on_error`` releases everything and returns to unconfigured: never a traceback.  The
mixin does nothing until the node calls ``LifecycleNodeMixin.__init__`` (only when
``managed`` is true), so an unmanaged node has no lifecycle services.
"""

from __future__ import annotations

from typing import Any, Callable, Optional

from iscm_ros.interface import MARKERS_TOPIC
from iscm_ros.node.drive_input import QOS_OVERRIDES, qos_overrides_checked
from iscm_ros.parameters import ConfigError
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray


class ManagedNode(LifecycleNodeMixin):
    """Lifecycle callbacks and output bookkeeping over the hooks above; mix in before ``Node``."""

    #: Whether the node runs managed (the read-only parameter ``managed``).
    managed: bool = False
    #: Why the last configure failed, None after a successful one (for the diagnostics).
    _refusal: Optional[str] = None

    @property
    def lifecycle_state(self) -> Optional[str]:
        """Return the lifecycle state's label ('active', ...); None for an unmanaged node."""
        return self._state_machine.current_state[1] if self.managed else None

    # --- hooks ----------------------------------------------------------------------------
    def _config_in_force(self) -> Any:
        raise NotImplementedError

    def _create_outputs(self, config: Any) -> None:
        raise NotImplementedError

    def _resume(self) -> None:
        raise NotImplementedError

    # --- outputs ----------------------------------------------------------------------------
    def _create_marker_publisher(self) -> Any:
        # One latched topic holds the whole picture (static parts + the latest moving
        # parts), so RViz or Foxglove joining late draws the complete mechanism.
        with qos_overrides_checked(MARKERS_TOPIC):
            return self.create_publisher(
                MarkerArray, MARKERS_TOPIC,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL),
                qos_overriding_options=QOS_OVERRIDES)

    def _stop_ticks(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        if self._drive_input is not None:
            self._drive_input.destroy()
            self._drive_input = None

    def _release_outputs(self) -> None:
        self._stop_ticks()
        if self._config is None:
            return
        for publisher in [p for p in self.publishers
                          if p not in self._publishers_before_outputs]:
            self.destroy_publisher(publisher)
        self._state_publisher = None
        self._markers = self._marker_publisher = None
        self._config = self._timeline = self._ticks = None

    # --- transitions ----------------------------------------------------------------------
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
