"""The client side of the ROS tests: talks to igprm_planner over DDS from its own process
and prints one JSON line of what it saw (tests/test_ros.py reads it).

Modes: ``roundtrip`` (sentence + goals -> /plan, timings, the same through ComputePathToPose,
the action's error codes), ``masks OUT_DIR`` (the mask topics saved as .npy values),
``fuzz N`` (N malformed messages, each answered by a refusal, then a good request),
``nomap`` (a goal and an action request before any map), ``params`` (setting parameters).
Usage: client.py MODE [ARG] [--regions FILE] [--instruction TEXT].
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Callable

from igprm.ros.env import check_loopback, use_interfaces

check_loopback()  # before rclpy is imported: DDS on loopback only
use_interfaces()

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Path as PathMsg  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from igprm.ros.convert import grid_from_map_message  # noqa: E402
from igprm.ros.node import LATCHED  # noqa: E402

#: Goals (x, y) m on the Willow map at 0.05 m/px and the start: the kitchen lies between the
#: start and the first goals, so the shortest way runs through it.
START = (14.5, 21.0)
GOALS = [(14.5, 33.0), (16.0, 33.0), (22.0, 30.0), (22.0, 36.0), (25.0, 17.5), (30.0, 17.5), (42.0, 27.0),
         (40.0, 12.0), (18.0, 10.0), (27.0, 6.0), (30.0, 40.0), (5.0, 8.0)]
#: New sentences for the "new sentence -> path" timing (each prepared once).
SENTENCES = ["keep to the wide corridors", "drive carefully", "take the shortest route",
             "stay out of the lobby", "stay out of the kitchen and the lobby", "go through the west corridor"]


class Client:
    """Subscriptions that keep what arrived (with arrival times) and publishers."""

    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node("igprm_test_client")
        self.readings: list[tuple[float, dict[str, Any]]] = []
        self.plans: list[tuple[float, PathMsg]] = []
        self.latest: dict[str, Any] = {}
        n = self.node
        n.create_subscription(String, "/igprm/reading",
                              lambda m: self.readings.append((time.perf_counter(), json.loads(m.data))), LATCHED)
        n.create_subscription(PathMsg, "/plan", lambda m: self.plans.append((time.perf_counter(), m)), 10)
        for topic, kind in (("/igprm/keepout_mask", OccupancyGrid), ("/igprm/cost_mask", OccupancyGrid),
                            ("/map", OccupancyGrid), ("/igprm/places", MarkerArray)):
            n.create_subscription(kind, topic, lambda m, t=topic: self.keep(t, m), LATCHED)
        self.instruction = n.create_publisher(String, "/igprm/instruction", 10)
        self.goal = n.create_publisher(PoseStamped, "/goal_pose", 10)
        self.initialpose = n.create_publisher(PoseWithCovarianceStamped, "/initialpose", 10)
        self.map = n.create_publisher(OccupancyGrid, "/map", LATCHED)

    def keep(self, topic: str, msg: Any) -> None:
        """Keep the latest message of ``topic``; of /map the first (map_server's, not the fuzz maps)."""
        if topic != "/map" or topic not in self.latest:
            self.latest[topic] = msg

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        end = time.perf_counter() + timeout
        while time.perf_counter() < end:
            if done():
                return True
            rclpy.spin_once(self.node, timeout_sec=0.005)
        return done()

    def wait_subscribers(self, publisher: Any, timeout: float = 20.0) -> None:
        if not self.spin_until(lambda: publisher.get_subscription_count() > 0, timeout):
            raise SystemExit(f"no subscriber on {publisher.topic_name} after {timeout} s")

    def wait_reading(self, check: Callable[[dict[str, Any]], bool], since: int = 0,
                     timeout: float = 60.0) -> dict[str, Any] | None:
        found: list[dict[str, Any]] = []

        def done() -> bool:
            for _, r in self.readings[since:]:
                if check(r):
                    found.append(r)
                    return True
            return False

        self.spin_until(done, timeout)
        return found[0] if found else None

    def pose(self, x: float, y: float, frame: str = "map") -> PoseStamped:
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        msg.pose.orientation.w = 1.0
        return msg

    def send_start(self, x: float, y: float) -> None:
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.pose.pose = self.pose(x, y).pose
        self.initialpose.publish(msg)

    def say(self, text: str) -> dict[str, Any] | None:
        """Publish a sentence and wait for its reading (or refusal)."""
        since = len(self.readings)
        self.instruction.publish(String(data=text))
        return self.wait_reading(lambda r: r["instruction"] == text, since)

    def plan_after(self, send: Callable[[], None], timeout: float = 30.0) -> tuple[float, PathMsg | None]:
        """Seconds from ``send()`` to the next /plan, and that plan (None on timeout)."""
        count = len(self.plans)
        t = time.perf_counter()
        send()
        if not self.spin_until(lambda: len(self.plans) > count, timeout):
            return math.inf, None
        arrived, msg = self.plans[count]
        return arrived - t, msg

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.try_shutdown()


def path_points(msg: PathMsg) -> np.ndarray:
    return np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], dtype=np.float64).reshape(-1, 2)


def check_path(points: np.ndarray, map_msg: OccupancyGrid, regions: Any, avoid: str | None) -> dict[str, Any]:
    """Whether every pose, and the segments between them every quarter cell, lie in cells
    map_server calls free (value 0), and which regions the path enters."""
    from igprm.exports import regions_entered

    grid = grid_from_map_message(map_msg)
    pix = grid.world_to_pixel(points)
    pose_free = bool(np.all(grid.is_free(pix)))
    samples = [pix[:1]]
    for a, b in zip(pix[:-1], pix[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) * 4)))
        samples.append(a + (np.arange(1, n + 1)[:, None] / n) * (b - a))
    s = np.concatenate(samples)
    values = np.flipud(np.asarray(map_msg.data, dtype=np.int16).reshape(grid.height, grid.width))
    inside = grid.contains(s)
    cells = values[np.floor(s[inside, 1]).astype(int), np.floor(s[inside, 0]).astype(int)]
    entered = regions_entered(points, grid, regions) if regions is not None and len(points) else []
    return {"poses": int(len(points)), "poses_free": pose_free, "segments_free": bool(inside.all() and (cells == 0).all()),
            "entered": entered, "avoided": avoid is None or avoid not in entered,
            "frame": map_msg.header.frame_id}


def action_call(client: Client, goal: tuple[float, float], start: tuple[float, float] | None = None,
                planner_id: str = "", frame: str = "map") -> dict[str, Any]:
    from nav2_msgs.action import ComputePathToPose

    if not hasattr(client, "action"):
        client.action = ActionClient(client.node, ComputePathToPose, "compute_path_to_pose")
        if not client.action.wait_for_server(timeout_sec=20.0):
            raise SystemExit("ComputePathToPose server not found")
    req = ComputePathToPose.Goal()
    req.goal = client.pose(*goal, frame=frame)
    req.planner_id = planner_id
    if start is not None:
        req.use_start = True
        req.start = client.pose(*start, frame=frame)
    t = time.perf_counter()
    sent = client.action.send_goal_async(req)
    client.spin_until(sent.done, 30.0)
    handle = sent.result()
    got = handle.get_result_async()
    client.spin_until(got.done, 60.0)
    res = got.result().result
    names = {getattr(ComputePathToPose.Result, n): n for n in dir(ComputePathToPose.Result)
             if n.isupper() and isinstance(getattr(ComputePathToPose.Result, n), int)}
    return {"ms": (time.perf_counter() - t) * 1e3, "error_code": int(res.error_code),
            "error": names.get(int(res.error_code)), "error_msg": res.error_msg, "poses": len(res.path.poses),
            "frame": res.path.header.frame_id, "points": path_points(res.path).tolist()}


def roundtrip(client: Client, regions_file: str) -> dict[str, Any]:
    from igprm.regions import load_regions

    regions = load_regions(regions_file)
    ready = client.wait_reading(lambda r: r["map"] is not None and r["refusal"] is None, timeout=90.0)
    if ready is None or not client.spin_until(lambda: "/map" in client.latest, 20.0):
        raise SystemExit("the node never reported a prepared map")
    map_msg = client.latest["/map"]
    for pub in (client.goal, client.initialpose, client.instruction):
        client.wait_subscribers(pub)
    reading = client.say("stay out of the kitchen")
    client.send_start(*START)
    client.spin_until(lambda: False, 0.3)
    out: dict[str, Any] = {"reading": reading}
    first_s, plan = client.plan_after(lambda: client.goal.publish(client.pose(*GOALS[0])))
    if plan is None:
        return {**out, "error": "no /plan for the first goal", "readings": [r for _, r in client.readings[-3:]]}
    out["first"] = {"s": first_s, "stamp": [plan.header.stamp.sec, plan.header.stamp.nanosec],
                    **check_path(path_points(plan), map_msg, regions, "kitchen")}
    warm, checks = [], []
    for goal in GOALS * 2:
        s, plan = client.plan_after(lambda g=goal: client.goal.publish(client.pose(*g)))
        warm.append(s * 1e3)
        checks.append(check_path(path_points(plan), map_msg, regions, "kitchen") if plan is not None else None)
    out["warm_ms"] = warm
    out["warm_ok"] = all(c is not None and c["poses_free"] and c["segments_free"] and c["avoided"] for c in checks)
    new = []
    for text in SENTENCES:
        s, plan = client.plan_after(lambda t=text: client.instruction.publish(String(data=t)))
        new.append(s * 1e3)
    out["new_sentence_ms"] = new
    client.say("stay out of the kitchen")
    client.spin_until(lambda: False, 0.3)
    act = action_call(client, GOALS[0], START)
    act.update(check_path(np.asarray(act.pop("points")).reshape(-1, 2), map_msg, regions, "kitchen"))
    out["action"] = act
    out["action_warm_ms"] = [action_call(client, g, START)["ms"] for g in GOALS]
    wall = (0.2, 0.2)  # the map's border is wall
    out["action_errors"] = {
        "goal_outside": action_call(client, (500.0, 500.0), START)["error"],
        "start_outside": action_call(client, GOALS[0], (-100.0, 3.0))["error"],
        "goal_occupied": action_call(client, wall, START)["error"],
        "start_occupied": action_call(client, GOALS[0], wall)["error"],
        "invalid_planner": action_call(client, GOALS[0], START, planner_id="GridBased")["error"],
        "tf_error": action_call(client, GOALS[0], START, frame="odom")["error"],
    }
    refused = client.say("stay out of the bathroom")
    out["refused_reading"] = refused
    out["refused_action"] = {k: v for k, v in action_call(client, GOALS[0], START).items() if k != "points"}
    out["places"] = len(client.latest["/igprm/places"].markers) if "/igprm/places" in client.latest else 0
    return out


def masks(client: Client, out_dir: str, instruction: str) -> dict[str, Any]:
    client.wait_reading(lambda r: r["map"] is not None, timeout=90.0)
    client.wait_subscribers(client.instruction)
    reading = client.say(instruction)
    stamp_after = time.perf_counter()
    client.spin_until(lambda: False, 1.0)  # the masks follow the reading
    out = Path(out_dir)
    saved = {}
    for topic in ("/igprm/keepout_mask", "/igprm/cost_mask"):
        msg = client.latest.get(topic)
        if msg is None:
            continue
        values = np.flipud(np.asarray(msg.data, dtype=np.int16).reshape(msg.info.height, msg.info.width))
        name = topic.rsplit("/", 1)[1]
        np.save(out / f"{name}.npy", values)
        saved[name] = {"frame": msg.header.frame_id, "resolution": msg.info.resolution,
                       "origin": [msg.info.origin.position.x, msg.info.origin.position.y],
                       "width": msg.info.width, "height": msg.info.height}
    return {"reading": reading, "saved": saved, "waited_s": time.perf_counter() - stamp_after}


def malformed(rng: np.random.Generator, i: int, client: Client) -> tuple[str, Callable[[], None]]:
    """One malformed message (kind, send) of a fixed cycle of kinds, values drawn from ``rng``."""
    kind = i % 8
    bad = [math.nan, math.inf, -math.inf, 1e308, -1e308][int(rng.integers(5))]
    if kind in (0, 1):  # maps: inconsistent, empty, zero/NaN resolution, NaN origin, bad values
        msg = OccupancyGrid()
        msg.header.frame_id = "map"
        w, h = int(rng.integers(0, 40)), int(rng.integers(0, 40))
        msg.info.width, msg.info.height = w, h
        msg.info.resolution = float([0.0, -0.05, math.nan, math.inf, 0.05][int(rng.integers(5))])
        msg.info.origin.orientation.w = 1.0
        n = w * h
        problem = int(rng.integers(4))
        if problem == 0 or n == 0:
            n = max(0, n + int(rng.integers(1, 5)) * (1 if rng.random() < 0.5 else -1))
            msg.info.resolution = 0.05
        elif problem == 1:
            msg.info.origin.position.x = bad
            msg.info.resolution = 0.05
        elif problem == 2:
            msg.info.origin.orientation.w = 0.0
            msg.info.resolution = 0.05
        data = rng.integers(-1, 101, size=max(n, 0)).astype(np.int8)
        if problem == 3 and n:
            msg.info.resolution = 0.05
            data[int(rng.integers(n))] = int(rng.choice([-128, -2, 101, 127]))
        msg.data = data.tolist()
        return "map", lambda: client.map.publish(msg)
    if kind in (2, 3):  # goals: NaN, off the map, in a wall, another frame
        choice = int(rng.integers(4))
        if choice == 0:
            msg = client.pose(bad, float(rng.uniform(0, 40)))
        elif choice == 1:
            msg = client.pose(float(rng.uniform(-500, -1)), float(rng.uniform(-500, 500)))
        elif choice == 2:
            msg = client.pose(0.01 * float(rng.integers(1, 5)), 0.02)  # the border wall
        else:
            msg = client.pose(*GOALS[0], frame=str(rng.choice(["odom", "base_link", "world"])))
        return "goal", lambda: client.goal.publish(msg)
    if kind == 4:  # start poses: NaN or another frame
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map" if rng.random() < 0.5 else "odom"
        msg.pose.pose.position.x = bad if msg.header.frame_id == "map" else 3.0
        return "start", lambda: client.initialpose.publish(msg)
    texts = ["", "   ", "\n\t", "stay out of the bathroom", "go through the garage", "x" * 5000,
             "take the wide and the narrow passages", "stay out of the attic and the cellar"]
    text = texts[int(rng.integers(len(texts)))] + ("" if rng.random() < 0.5 else " " * int(rng.integers(1, 4)))
    return "instruction", lambda: client.instruction.publish(String(data=text))


def fuzz(client: Client, count: int) -> dict[str, Any]:
    rng = np.random.default_rng(26)
    client.wait_reading(lambda r: r["map"] is not None and r["refusal"] is None, timeout=90.0)
    if not client.spin_until(lambda: "/map" in client.latest, 20.0):  # map_server's, before any fuzz map
        raise SystemExit("no /map from map_server")
    for pub in (client.goal, client.initialpose, client.instruction, client.map):
        client.wait_subscribers(pub)
    client.say("stay out of the kitchen")
    client.send_start(*START)
    kinds: dict[str, int] = {}
    refused: dict[str, int] = {}
    unanswered = []
    t = time.perf_counter()
    for i in range(count):
        kind, send = malformed(rng, i, client)
        kinds[kind] = kinds.get(kind, 0) + 1
        since = len(client.readings)
        send()
        got = client.wait_reading(lambda r: r["refusal"] is not None, since, timeout=10.0)
        if got is None:
            unanswered.append((i, kind))
        else:
            refused[got["refused"]] = refused.get(got["refused"], 0) + 1
    fuzz_s = time.perf_counter() - t
    client.say("stay out of the kitchen")
    client.send_start(*START)
    client.spin_until(lambda: False, 0.3)
    s, plan = client.plan_after(lambda: client.goal.publish(client.pose(*GOALS[0])))
    good = None
    if plan is not None and "/map" in client.latest:
        good = check_path(path_points(plan), client.latest["/map"], None, None)
    return {"sent": count, "kinds": kinds, "refused": refused, "unanswered": unanswered, "fuzz_s": fuzz_s,
            "good_plan_s": s, "good": good, "last_readings": [r for _, r in client.readings[-3:]]}


def nomap(client: Client) -> dict[str, Any]:
    client.wait_reading(lambda r: True, timeout=30.0)
    client.wait_subscribers(client.goal)
    since = len(client.readings)
    client.goal.publish(client.pose(3.0, 4.0))
    goal = client.wait_reading(lambda r: r["refusal"] is not None, since, timeout=10.0)
    act = action_call(client, (3.0, 4.0), (1.0, 1.0))
    act.pop("points")
    return {"goal": goal, "action": act}


def params(client: Client) -> dict[str, Any]:
    from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters

    n = client.node
    client.wait_reading(lambda r: r["map"] is not None, timeout=90.0)

    def call(srv: Any, name: str, req: Any) -> Any:
        cli = n.create_client(srv, f"/igprm_planner/{name}")
        if not cli.wait_for_service(timeout_sec=20.0):
            raise SystemExit(f"no service {name}")
        fut = cli.call_async(req)
        client.spin_until(fut.done, 30.0)
        return fut.result()

    def set_param(name: str, value: ParameterValue) -> Any:
        req = SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
        res = call(SetParameters, "set_parameters", req).results[0]
        return {"successful": res.successful, "reason": res.reason}

    listed = sorted(call(ListParameters, "list_parameters", ListParameters.Request()).result.names)
    got = call(GetParameters, "get_parameters", GetParameters.Request(names=["regions_file", "nodes", "planner_ids"]))
    since = len(client.readings)
    text = "stay out of the lobby"
    set_instruction = set_param("instruction", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=text))
    reading = client.wait_reading(lambda r: r["instruction"] == text, since, timeout=30.0)
    return {
        "listed": listed,
        "values": [v.string_value or v.integer_value or list(v.string_array_value) for v in got.values],
        "set_instruction": set_instruction, "reading": reading,
        "set_seed": set_param("seed", ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=3)),
        "set_bad_start": set_param("start", ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                                           double_array_value=[1.0])),
        "set_start": set_param("start", ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                                       double_array_value=list(START))),
    }


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=("roundtrip", "masks", "fuzz", "nomap", "params"))
    parser.add_argument("arg", nargs="?")
    parser.add_argument("--regions")
    parser.add_argument("--instruction", default="stay out of the kitchen")
    args = parser.parse_args()
    client = Client()
    try:
        if args.mode == "roundtrip":
            out = roundtrip(client, args.regions)
        elif args.mode == "masks":
            out = masks(client, args.arg, args.instruction)
        elif args.mode == "fuzz":
            out = fuzz(client, int(args.arg or 500))
        elif args.mode == "nomap":
            out = nomap(client)
        else:
            out = params(client)
    finally:
        client.close()
    print(json.dumps(out, default=float), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
