"""``igprm ros [--ros-args -p regions_file:=FILE ...]``: run the ROS 2 node igprm_planner
(docs/ros.md); the same as ``python -m igprm.ros``. Needs ``pip install 'igprm[ros]'``."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm ros``."""
    p = subparsers.add_parser(
        "ros", help="run the ROS 2 node igprm_planner (/map, sentence and goal in; /plan and Nav2 masks out)",
        description="Start the ROS 2 node igprm_planner: it takes map_server's /map, a sentence on "
                    "/igprm/instruction and a goal on /goal_pose, publishes /plan, the reading, the Nav2 "
                    "keepout and cost masks and the places, and serves Nav2's ComputePathToPose action. "
                    "DDS stays on loopback unless ROS_AUTOMATIC_DISCOVERY_RANGE and "
                    "FASTRTPS_DEFAULT_PROFILES_FILE say otherwise. Parameters: docs/ros.md.")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, dest="ros_args", metavar="ARG",
                   help="ROS arguments, as for any ROS 2 node: -p NAME:=VALUE, -r FROM:=TO, ...")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from igprm.ros.__main__ import run as run_node

    ros_args = ["--ros-args", *args.ros_args] if args.ros_args else []
    return run_node(ros_args)
