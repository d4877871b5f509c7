"""The ROS 2 node ``igprm_planner`` (docs/ros.md): :class:`~igprm.ros.planner.PlannerState`
on topics and Nav2's ComputePathToPose action.

In: ``/map`` (nav_msgs/OccupancyGrid, transient-local), ``/igprm/instruction``
(std_msgs/String), ``/goal_pose`` (geometry_msgs/PoseStamped), ``/initialpose`` and
``/amcl_pose`` (PoseWithCovarianceStamped). Out: ``/plan`` (nav_msgs/Path), ``/igprm/reading``
(std_msgs/String, JSON, transient-local), ``/igprm/keepout_mask``, ``/igprm/cost_mask`` and
``/igprm/speed_mask`` (OccupancyGrid, transient-local), ``/igprm/places`` (MarkerArray, transient-local). Action
``compute_path_to_pose`` (nav2_msgs/action/ComputePathToPose) when nav2_msgs is importable.

Importing this module imports rclpy: set the DDS environment first (:mod:`igprm.ros.env`).
Every callback turns a bad message into one logged line and a refusal on /igprm/reading.
"""

from __future__ import annotations

import json
import math
import time
from typing import Any, Callable

import rclpy
import rclpy.executors
from geometry_msgs.msg import Point, PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import NameValidationException, ParameterException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from igprm.errors import IgprmError, ParameterError, PointError
from igprm.ros.convert import check_frame, fill_map_message, fill_path_message, grid_from_map_message, point_of
from igprm.ros.planner import ERROR_CODES, PlanFailure, PlannerState, Settings, one_line

NODE_NAME = "igprm_planner"
#: Transient-local, reliable, depth 1: as map_server publishes /map, and as the masks and the
#: reading are published (a late subscriber gets the last one).
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: name -> (default, description): the node's parameters (docs/ros.md lists them).
PARAMETERS: dict[str, tuple[Any, str]] = {
    "regions_file": ("", "named places: a regions YAML, GeoJSON, label image or keepout mask (igprm.load_regions)"),
    "instruction": ("", "the sentence to plan by; /igprm/instruction replaces it; empty: none (shortest path)"),
    "model": ("", "bundled cost model name or checkpoint path; empty: the building model"),
    "nodes": (0, "roadmap nodes; 0 sizes the roadmap by free area"),
    "seed": (0, "roadmap seed (same seed, same roadmap and path)"),
    "start": (Parameter.Type.DOUBLE_ARRAY, "start [x, y] in metres in the map frame until a pose arrives; "
                                           "empty: wait for /initialpose or /amcl_pose"),
    "planner_ids": (["igprm"], "planner_id values ComputePathToPose accepts (empty is always accepted)"),
    "planner_timeout": (0.0, "seconds; a plan slower than this is answered TIMEOUT (0: no limit)"),
    "max_speed": (0.0, "the robot's maximum speed in m/s: speeds said in m/s become zone percents (0: none)"),
    "map_topic": ("/map", "OccupancyGrid in (transient-local)"),
    "instruction_topic": ("/igprm/instruction", "std_msgs/String in: a sentence"),
    "goal_topic": ("/goal_pose", "PoseStamped in (RViz's 2D Goal Pose)"),
    "initialpose_topic": ("/initialpose", "PoseWithCovarianceStamped in: the start"),
    "amcl_pose_topic": ("/amcl_pose", "PoseWithCovarianceStamped in: the start"),
    "plan_topic": ("/plan", "nav_msgs/Path out"),
    "reading_topic": ("/igprm/reading", "std_msgs/String out: the reading or the refusal, JSON (transient-local)"),
    "keepout_mask_topic": ("/igprm/keepout_mask", "OccupancyGrid out: keepout filter mask, type 0"),
    "cost_mask_topic": ("/igprm/cost_mask", "OccupancyGrid out: the learned cost as a filter mask"),
    "speed_mask_topic": ("/igprm/speed_mask", "OccupancyGrid out: SpeedFilter mask, type 1 (percent, 0 = no limit)"),
    "places_topic": ("/igprm/places", "visualization_msgs/MarkerArray out: the named places"),
    "action_name": ("compute_path_to_pose", "nav2_msgs/action/ComputePathToPose served here"),
}
#: Parameters that may change while the node runs; the others are read at start-up.
LIVE_PARAMETERS = ("instruction", "start")


def _start_from(values: Any) -> tuple[float, float] | None:
    """The ``start`` parameter as (x, y), None when empty; ParameterError otherwise."""
    v = list(values or [])
    if not v:
        return None
    if len(v) not in (2, 3) or not all(math.isfinite(float(a)) for a in v):
        raise ParameterError(f"start must be [x, y] (or [x, y, yaw]) finite metres, got {v}")
    return float(v[0]), float(v[1])


class PlannerNode(Node):
    """``igprm_planner``: see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        for name, (default, text) in PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=text))
        p = self._param
        settings = Settings(model=p("model"), nodes=p("nodes"), seed=p("seed"), regions_file=p("regions_file"),
                            planner_ids=tuple(p("planner_ids") or ()), timeout_s=float(p("planner_timeout")),
                            max_speed=float(p("max_speed")))
        self.state = PlannerState(settings)
        self.start = _start_from(p("start"))
        self.goal: tuple[float, float] | None = None
        instruction = p("instruction")
        if instruction:
            self.state.instruction = instruction

        self.reading_pub = self.create_publisher(String, p("reading_topic"), LATCHED)
        self.plan_pub = self.create_publisher(Path, p("plan_topic"), 1)
        self.keepout_pub = self.create_publisher(OccupancyGrid, p("keepout_mask_topic"), LATCHED)
        self.cost_pub = self.create_publisher(OccupancyGrid, p("cost_mask_topic"), LATCHED)
        self.speed_pub = self.create_publisher(OccupancyGrid, p("speed_mask_topic"), LATCHED)
        self.places_pub = self.create_publisher(MarkerArray, p("places_topic"), LATCHED)
        self.create_subscription(OccupancyGrid, p("map_topic"), self._guard("map", self.on_map), LATCHED)
        self.create_subscription(String, p("instruction_topic"), self._guard("instruction", self.on_instruction), 10)
        self.create_subscription(PoseStamped, p("goal_topic"), self._guard("goal", self.on_goal), 10)
        for topic in (p("initialpose_topic"), p("amcl_pose_topic")):
            self.create_subscription(PoseWithCovarianceStamped, topic, self._guard("start", self.on_start), 10)
        self.add_on_set_parameters_callback(self.on_parameters)
        self.action_server = self._serve_action(p("action_name"))
        self.publish_places()
        self.publish_report()
        self.get_logger().info(f"ready: waiting for {p('map_topic')}")

    def _param(self, name: str) -> Any:
        """A parameter's value; None for one declared without a value (``start``)."""
        try:
            return self.get_parameter(name).value
        except ParameterUninitializedException:
            return None

    # ------------------------------------------------------------------ guards
    def _guard(self, what: str, callback: Callable[[Any], None]) -> Callable[[Any], None]:
        """``callback`` that turns any error into one logged line and a refusal of ``what``."""

        def guarded(msg: Any) -> None:
            try:
                callback(msg)
            except (IgprmError, PlanFailure) as exc:
                self.refuse(what, one_line(exc))
            except Exception as exc:  # a message the checks did not foresee: refuse it, keep serving
                self.refuse(what, f"cannot use this message ({type(exc).__name__}: {one_line(exc)})")

        return guarded

    def refuse(self, what: str, reason: str) -> None:
        """Log one line and publish the refusal of ``what`` on /igprm/reading."""
        self.get_logger().warning(f"refused {what}: {reason}")
        self.publish_report(what, reason)

    def publish_report(self, refused: str | None = None, refusal: str | None = None) -> None:
        self.reading_pub.publish(String(data=json.dumps(self.state.report(refused, refusal))))

    # ------------------------------------------------------------------ inputs
    def on_map(self, msg: OccupancyGrid) -> None:
        grid = grid_from_map_message(msg)  # a bad map is refused here; the old one stays
        self.state.set_map(grid, msg.header.frame_id or "map")
        self.get_logger().info(f"map {grid.width} x {grid.height} at {grid.resolution:g} m/cell")
        self.after_prepare()
        self.publish_places()

    def on_instruction(self, msg: String) -> None:
        self.state.set_instruction(msg.data)
        self.after_prepare()

    def after_prepare(self) -> None:
        """Publish the reading (or refusal), plan the last goal again, publish the masks."""
        if self.state.refusal:
            self.get_logger().warning(f"refused {self.state.refused}: {self.state.refusal}")
        self.publish_report()
        if self.goal is not None and self.state.prepared is not None:
            self.plan_and_publish(self.goal)
        self.publish_masks()

    def _pose(self, stamped: Any, what: str) -> tuple[float, float]:
        check_frame(stamped.header.frame_id, self.state.frame_id, what)
        return point_of(stamped.pose, what)

    def on_goal(self, msg: PoseStamped) -> None:
        goal = self._pose(msg, "goal")
        self.goal = goal
        self.plan_and_publish(goal)

    def on_start(self, msg: PoseWithCovarianceStamped) -> None:
        check_frame(msg.header.frame_id, self.state.frame_id, "start")
        start = point_of(msg.pose.pose, "start")
        self.state.check_on_map(start, "start")  # a start off the map is refused, the old one kept
        self.start = start

    def on_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for param in params:
            if param.name not in LIVE_PARAMETERS and param.name in PARAMETERS:
                return SetParametersResult(successful=False, reason=f"{param.name} is read at start-up; restart "
                                                                    "the node to change it")
        try:
            for param in params:
                if param.name == "start":
                    self.start = _start_from(param.value)
            for param in params:
                if param.name == "instruction":
                    self.state.set_instruction(param.value or None)
                    self.after_prepare()
        except IgprmError as exc:
            return SetParametersResult(successful=False, reason=one_line(exc))
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ outputs
    def plan_and_publish(self, goal: tuple[float, float]) -> None:
        try:
            result = self.state.plan(self.start, goal)
        except PlanFailure as exc:
            self.refuse("goal", f"{exc.code}: {exc}")
            return
        self.plan_pub.publish(self.path_message(result))
        self.publish_report()

    def path_message(self, result: Any) -> Path:
        from igprm.exports import path_to_nav_msgs

        doc = path_to_nav_msgs(result.path_world, frame_id=self.state.frame_id)
        return fill_path_message(Path(), PoseStamped, doc, self.get_clock().now().to_msg())

    def publish_masks(self) -> None:
        grid = self.state.grid
        masks = self.state.masks()
        if grid is None or not masks:
            return
        stamp = self.get_clock().now().to_msg()
        self.keepout_pub.publish(fill_map_message(OccupancyGrid(), masks["keepout"], grid, self.state.frame_id,
                                                  stamp))
        self.cost_pub.publish(fill_map_message(OccupancyGrid(), masks["cost"], grid, self.state.frame_id, stamp))
        self.speed_pub.publish(fill_map_message(OccupancyGrid(), masks["speed"], grid, self.state.frame_id, stamp))

    def publish_places(self) -> None:
        regions = self.state.regions
        if regions is None:
            return
        out = MarkerArray()
        stamp = self.get_clock().now().to_msg()
        for i, region in enumerate(regions):
            for j, (ring, _holes) in enumerate(region.world_parts()):
                line = Marker(ns="igprm_places", id=2 * (100 * i + j), type=Marker.LINE_STRIP, action=Marker.ADD)
                line.header.frame_id, line.header.stamp = self.state.frame_id, stamp
                line.scale.x = 0.1
                line.color.r, line.color.g, line.color.b, line.color.a = 0.1, 0.5, 1.0, 1.0
                line.pose.orientation.w = 1.0
                line.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in [*ring, ring[0]]]
                out.markers.append(line)
                if j == 0:
                    label = Marker(ns="igprm_places", id=2 * (100 * i + j) + 1, type=Marker.TEXT_VIEW_FACING,
                                   action=Marker.ADD, text=region.name)
                    label.header = line.header
                    label.pose.position.x, label.pose.position.y = (float(v) for v in ring.mean(axis=0))
                    label.pose.orientation.w = 1.0
                    label.scale.z = 0.6
                    label.color.r = label.color.g = label.color.b = label.color.a = 1.0
                    out.markers.append(label)
        self.places_pub.publish(out)

    # ------------------------------------------------------------------ action
    def _serve_action(self, name: str) -> Any:
        try:
            from nav2_msgs.action import ComputePathToPose
        except ImportError:
            self.get_logger().warning("nav2_msgs is not importable: ComputePathToPose not served (make ros builds it)")
            return None
        from rclpy.action import ActionServer

        self.action_type = ComputePathToPose
        return ActionServer(self, ComputePathToPose, name, self.execute)

    def _request_point(self, stamped: Any, what: str) -> tuple[float, float]:
        """(x, y) of a request's pose; PlanFailure TF_ERROR in another frame, *_OUTSIDE_MAP
        when not finite."""
        try:
            check_frame(stamped.header.frame_id, self.state.frame_id, what)
        except PointError as exc:
            raise PlanFailure("TF_ERROR", one_line(exc)) from None
        try:
            return point_of(stamped.pose, what)
        except PointError as exc:
            raise PlanFailure(f"{what.upper()}_OUTSIDE_MAP", one_line(exc)) from None

    def execute(self, goal_handle: Any) -> Any:
        """ComputePathToPose: the path, or an error code of Nav2's with the reason in error_msg."""
        t = time.perf_counter()
        req = goal_handle.request
        result = self.action_type.Result()
        try:
            self.state.check_planner_id(req.planner_id)
            goal = self._request_point(req.goal, "goal")
            start = self._request_point(req.start, "start") if req.use_start else self.start
            planned = self.state.plan(start, goal)
        except PlanFailure as exc:
            result.error_code = getattr(self.action_type.Result, exc.code, ERROR_CODES[exc.code])
            result.error_msg = str(exc)
            self.refuse("request", f"{exc.code}: {exc}")
            goal_handle.abort()
            return result
        except Exception as exc:  # never let one request stop the server
            result.error_code = self.action_type.Result.UNKNOWN
            result.error_msg = f"{type(exc).__name__}: {one_line(exc)}"
            self.refuse("request", result.error_msg)
            goal_handle.abort()
            return result
        result.path = self.path_message(planned)
        elapsed = time.perf_counter() - t
        result.planning_time.sec = int(elapsed)
        result.planning_time.nanosec = int((elapsed - int(elapsed)) * 1e9)
        self.plan_pub.publish(result.path)
        goal_handle.succeed()
        return result


def spin(args: list[str] | None = None) -> int:
    """Start rclpy with ``args`` (``--ros-args ...``), run the node until shut down."""
    rclpy.init(args=args)
    try:
        node = PlannerNode()
    except IgprmError:
        rclpy.try_shutdown()
        raise
    except (ParameterException, NameValidationException) as exc:  # a parameter of the wrong type, a bad topic name
        rclpy.try_shutdown()
        raise ParameterError(f"{NODE_NAME}: {one_line(exc)}") from None
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


__all__ = ["LATCHED", "NODE_NAME", "PARAMETERS", "PlannerNode", "spin"]
