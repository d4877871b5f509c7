"""Plays Nav2's map_server for the ROS tests: reads a map YAML by map_server's rule
(igprm.mapio.read_map_values) and publishes it once on /map, transient-local and reliable,
then spins until killed (or ``--seconds``). Usage: map_server.py MAP.yaml [--seconds S]."""

from __future__ import annotations

import argparse
import sys

from igprm.ros.env import check_loopback

check_loopback()  # before rclpy is imported: DDS on loopback only

import rclpy  # noqa: E402
import rclpy.executors  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402

from igprm.grid import Grid  # noqa: E402
from igprm.mapio import read_map_values  # noqa: E402
from igprm.ros.convert import fill_map_message  # noqa: E402
from igprm.ros.node import LATCHED  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("map")
    parser.add_argument("--seconds", type=float, default=600.0)
    args = parser.parse_args()
    values, meta = read_map_values(args.map)
    placement = Grid(values == 100, meta.resolution, meta.origin)
    rclpy.init()
    node = rclpy.create_node("map_server")
    pub = node.create_publisher(OccupancyGrid, "/map", LATCHED)
    pub.publish(fill_map_message(OccupancyGrid(), values, placement, "map", node.get_clock().now().to_msg()))
    print(f"map_server: published {args.map} ({values.shape[1]} x {values.shape[0]})", flush=True)
    end = node.get_clock().now().nanoseconds + int(args.seconds * 1e9)
    try:
        while rclpy.ok() and node.get_clock().now().nanoseconds < end:
            rclpy.spin_once(node, timeout_sec=0.2)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
