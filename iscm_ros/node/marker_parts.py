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


"""The marker pieces both mechanism drawings are built of (one namespace each)."""

from __future__ import annotations

from typing import Union

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

#: A stamp as integer nanoseconds of the node clock or a builtin_interfaces/Time.
Stamp = Union[int, Time]


def new_marker(namespace: str, marker_id: int, kind: int, frame_id: str,
               rgba: tuple[float, ...], points: int = 0) -> Marker:
    """Return an ADD marker of ``kind`` with ``points`` zero points, identity pose."""
    marker = Marker()
    marker.header.frame_id = frame_id
    marker.ns = namespace
    marker.id = marker_id
    marker.type = kind
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    marker.points = [Point() for _ in range(points)]
    return marker


def set_stamp(marker: Marker, stamp: Stamp) -> None:
    """Set ``marker.header.stamp`` from integer nanoseconds or a Time message."""
    if isinstance(stamp, int):
        marker.header.stamp.sec, marker.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
    else:
        marker.header.stamp.sec = stamp.sec
        marker.header.stamp.nanosec = stamp.nanosec


def delete_all(namespace: str, frame_id: str) -> MarkerArray:
    """Build an array that deletes every marker of ``namespace`` (e.g. at shutdown)."""
    marker = Marker()
    marker.header.frame_id = frame_id
    marker.ns = namespace
    marker.action = Marker.DELETEALL
    return MarkerArray(markers=[marker])
