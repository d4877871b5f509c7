"""ROS 2 messages <-> igprm values, checked. Nothing here imports rclpy: the functions read
and fill message objects by their field names, so they are tested without ROS.

nav_msgs/OccupancyGrid stores rows bottom-up (row 0 at ``info.origin``, y up), igprm's
arrays top-down (row 0 at the top of the image): the rows are flipped both ways. Cell values
are decoded by the one map_server rule, :func:`igprm.mapio.grid_from_values` (100 obstacle,
-1 unknown and an obstacle, 0..99 free with the ``occupancy_prob`` layer).
"""

from __future__ import annotations

import array
import math
from typing import Any

import numpy as np

from igprm.errors import MapError, PointError
from igprm.grid import Grid
from igprm.maplimits import check_map_size
from igprm.mapio import grid_from_values

#: Largest map origin coordinate accepted, in metres (1,000 km: float64 keeps micrometres).
MAX_ORIGIN_M = 1e6


def yaw_of(q: Any) -> float:
    """Yaw in radians of a geometry_msgs/Quaternion (rotation about z); PointError when it
    is not finite or has length 0."""
    x, y, z, w = (float(q.x), float(q.y), float(q.z), float(q.w))
    if not all(math.isfinite(v) for v in (x, y, z, w)) or x * x + y * y + z * z + w * w == 0.0:
        raise PointError(f"orientation ({x:g}, {y:g}, {z:g}, {w:g}) is not a rotation (NaN, infinite or zero)")
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_of(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by ``yaw`` radians about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def grid_from_map_message(msg: Any) -> Grid:
    """A :class:`Grid` from a nav_msgs/OccupancyGrid, as map_server encodes it.

    Raises:
        MapError: width or height 0, data length not width x height, more cells than
            :func:`igprm.maplimits.max_map_pixels`, resolution not a positive finite
            number, origin not finite, values outside -1..100.
    """
    info = msg.info
    width, height = int(info.width), int(info.height)
    if width <= 0 or height <= 0:
        raise MapError(f"map is empty: {width} x {height} cells")
    check_map_size((height, width), "map message")
    data = np.asarray(msg.data)
    if data.size != width * height:
        raise MapError(f"map data holds {data.size} values, width x height is {width} x {height} = "
                       f"{width * height}")
    # the message holds a float32: read it as the shortest decimal that gives that float32
    # (0.05 in a map YAML arrives as 0.0500000007 and is read back as 0.05)
    resolution = float(str(np.float32(info.resolution)))
    if not math.isfinite(resolution) or resolution <= 0:
        raise MapError(f"map resolution must be a positive number of m/cell, got {resolution:g}")
    position = info.origin.position
    ox, oy = float(position.x), float(position.y)
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise MapError(f"map origin ({ox:g}, {oy:g}) is not finite")
    if max(abs(ox), abs(oy)) > MAX_ORIGIN_M:
        raise MapError(f"map origin ({ox:g}, {oy:g}) m lies more than {MAX_ORIGIN_M:g} m from the frame's origin: "
                       "cells that far out cannot be told apart in metres")
    try:
        yaw = yaw_of(info.origin.orientation)
    except PointError as exc:
        raise MapError(f"map origin {exc}") from None
    if data.dtype.kind not in "iu":
        raise MapError(f"map data must be integers, got {data.dtype}")
    values = np.flipud(data.astype(np.int16, copy=False).reshape(height, width))
    return grid_from_values(values, resolution=resolution, origin=(ox, oy, yaw))


def fill_map_message(msg: Any, values: np.ndarray, grid: Grid, frame_id: str, stamp: Any) -> Any:
    """Fill a nav_msgs/OccupancyGrid ``msg`` with ``values`` (int (H, W) in image row order,
    -1..100) placed as ``grid`` (resolution, origin); returns ``msg``."""
    v = np.asarray(values)
    if v.shape != grid.shape:
        raise MapError(f"values have shape {v.shape}, the map has {grid.shape}")
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.info.map_load_time = stamp
    msg.info.resolution = float(grid.resolution)
    msg.info.width, msg.info.height = int(grid.width), int(grid.height)
    msg.info.origin.position.x, msg.info.origin.position.y = float(grid.origin[0]), float(grid.origin[1])
    msg.info.origin.position.z = 0.0
    q = msg.info.origin.orientation
    q.x, q.y, q.z, q.w = quaternion_of(grid.origin[2])
    msg.data = array.array("b", np.ascontiguousarray(np.flipud(v), dtype=np.int8).tobytes())  # 1000x faster than a list
    return msg


def point_of(pose: Any, what: str) -> tuple[float, float]:
    """(x, y) metres of a geometry_msgs/Pose; PointError naming ``what`` when not finite."""
    x, y = float(pose.position.x), float(pose.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise PointError(f"{what} ({x:g}, {y:g}) is not a finite point")
    return x, y


def check_frame(frame_id: str, map_frame: str, what: str) -> None:
    """PointError when ``frame_id`` is set and is not the map's frame (the node has no TF)."""
    if frame_id and frame_id != map_frame:
        raise PointError(f"{what} is in frame {frame_id!r}, the map in {map_frame!r}: igprm_planner takes "
                         "poses in the map frame (it does no TF lookups)")


def fill_path_message(msg: Any, pose_type: type, path_doc: dict[str, Any], stamp: Any) -> Any:
    """Fill a nav_msgs/Path ``msg`` from the dict of :func:`igprm.exports.path_to_nav_msgs`
    (its headers get ``stamp``); ``pose_type`` is geometry_msgs/PoseStamped."""
    frame = path_doc["header"]["frame_id"]
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    poses = []
    for item in path_doc["poses"]:
        pose = pose_type()
        pose.header.frame_id = frame
        pose.header.stamp = stamp
        p, o = item["pose"]["position"], item["pose"]["orientation"]
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = p["x"], p["y"], p["z"]
        pose.pose.orientation.x, pose.pose.orientation.y = o["x"], o["y"]
        pose.pose.orientation.z, pose.pose.orientation.w = o["z"], o["w"]
        poses.append(pose)
    msg.poses = poses
    return msg
