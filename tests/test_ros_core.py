"""igprm.ros without ROS: the loopback rule, message decoding (map_server's rule), and the
node's state (refusals as Nav2's error codes, masks as the file exports). These run in
`make test` whether or not the ``ros`` extra is installed; tests/test_ros.py runs the node."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace as NS

import numpy as np
import pytest

from igprm.errors import MapError, ParameterError, PointError
from igprm.grid import Grid
from igprm.mapio import bundled_map_path, grid_to_values, load_map
from igprm.ros import env as rosenv
from igprm.ros.convert import (
    check_frame,
    fill_map_message,
    fill_path_message,
    grid_from_map_message,
    point_of,
    quaternion_of,
    yaw_of,
)
from igprm.ros.planner import ERROR_CODES, PlanFailure, PlannerState, Settings


# --------------------------------------------------------------------------- messages
def map_message(width: int = 0, height: int = 0, data=(), resolution: float = 0.05, origin=(0.0, 0.0),
                q=(0.0, 0.0, 0.0, 1.0)) -> NS:
    """A duck-typed nav_msgs/OccupancyGrid."""
    quat = NS(x=q[0], y=q[1], z=q[2], w=q[3])
    info = NS(width=width, height=height, resolution=resolution, map_load_time=None,
              origin=NS(position=NS(x=origin[0], y=origin[1], z=0.0), orientation=quat))
    return NS(header=NS(frame_id="map", stamp=None), info=info, data=list(data))


def empty_map_message() -> NS:
    return map_message()


def test_map_message_decodes_as_load_map_reads_the_file():
    grid = load_map(bundled_map_path("willow-full-0.05"))
    msg = fill_map_message(map_message(), grid_to_values(grid), grid, "map", None)
    msg.info.resolution = float(np.float32(msg.info.resolution))  # the message's float32
    back = grid_from_map_message(msg)
    assert np.array_equal(back.occupancy, grid.occupancy)
    assert back.resolution == grid.resolution == 0.05 and back.origin == grid.origin
    assert sorted(back.layers) == sorted(grid.layers)
    # rows: OccupancyGrid row 0 is the bottom of the image
    assert list(msg.data[: grid.width]) == grid_to_values(grid)[-1].tolist()


def test_map_values_follow_map_server():
    # -1 unknown (an obstacle), 100 occupied, 0..99 free with occupancy_prob
    msg = map_message(3, 2, [0, 50, 100, -1, 99, 0], resolution=0.5, origin=(1.0, -2.0),
                      q=quaternion_of(math.pi / 2))
    grid = grid_from_map_message(msg)
    assert grid.occupancy.tolist() == [[True, False, False], [False, False, True]]
    assert grid.origin[:2] == (1.0, -2.0) and grid.origin[2] == pytest.approx(math.pi / 2)
    assert grid.layers["occupancy_prob"][1, 1] == pytest.approx(0.5)


@pytest.mark.parametrize("msg, needle", [
    (map_message(0, 0), "empty"),
    (map_message(4, 3, [0] * 11), "width x height"),
    (map_message(2, 2, [0] * 4, resolution=0.0), "resolution"),
    (map_message(2, 2, [0] * 4, resolution=math.nan), "resolution"),
    (map_message(2, 2, [0] * 4, resolution=-1.0), "resolution"),
    (map_message(2, 2, [0] * 4, origin=(math.nan, 0.0)), "origin"),
    (map_message(2, 2, [0] * 4, origin=(0.0, math.inf)), "origin"),
    (map_message(2, 2, [0] * 4, origin=(-1e308, 0.0)), "origin"),
    (map_message(2, 2, [0] * 4, q=(0.0, 0.0, 0.0, 0.0)), "origin"),
    (map_message(2, 2, [0, 101, 0, 0]), "-1..100"),
    (map_message(2, 2, [0, -2, 0, 0]), "-1..100"),
    (map_message(100_000, 100_000, []), "limit"),
])
def test_bad_map_messages_are_refused_in_one_line(msg, needle):
    with pytest.raises(MapError) as info:
        grid_from_map_message(msg)
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_poses_and_frames():
    assert yaw_of(NS(**dict(zip("xyzw", quaternion_of(1.2))))) == pytest.approx(1.2)
    with pytest.raises(PointError, match="not a finite point"):
        point_of(NS(position=NS(x=math.nan, y=0.0)), "goal")
    assert point_of(NS(position=NS(x=1, y=2)), "goal") == (1.0, 2.0)
    check_frame("", "map", "goal")
    check_frame("map", "map", "goal")
    with pytest.raises(PointError, match="frame 'odom'"):
        check_frame("odom", "map", "goal")


def test_path_message_carries_the_export_poses():
    from igprm.exports import path_to_nav_msgs

    doc = path_to_nav_msgs([[0.0, 0.0], [1.0, 1.0]], frame_id="map")

    def stamped() -> NS:
        return NS(header=NS(frame_id="", stamp=None),
                  pose=NS(position=NS(x=0, y=0, z=0), orientation=NS(x=0, y=0, z=0, w=1)))

    msg = fill_path_message(NS(header=NS(frame_id="", stamp=None), poses=[]), stamped, doc, "t")
    assert msg.header.frame_id == "map" and msg.header.stamp == "t" and len(msg.poses) == 2
    assert msg.poses[0].pose.orientation.z == pytest.approx(math.sin(math.pi / 8))


# --------------------------------------------------------------------------- loopback rule
def test_loopback_environment_passes_the_check():
    env = rosenv.loopback_environment(17, base={})
    rosenv.check_loopback(env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST" and env["ROS_DOMAIN_ID"] == "17"
    shared = Path(__file__).resolve().parents[2] / "shared" / "ros" / "fastdds-loopback.xml"
    if shared.exists():  # the repo's copy is the shared profile
        assert rosenv.LOOPBACK_PROFILE.read_text() == shared.read_text()


@pytest.mark.parametrize("change, needle", [
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": None}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
    ({"FASTRTPS_DEFAULT_PROFILES_FILE": None}, "FASTRTPS_DEFAULT_PROFILES_FILE"),
    ({"ROS_DOMAIN_ID": None}, "ROS_DOMAIN_ID"),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}, "LOCALHOST"),
    ({"FASTRTPS_DEFAULT_PROFILES_FILE": "/nonexistent.xml"}, "cannot read"),
    ({"ROS_DOMAIN_ID": "250"}, "0..101"),
])
def test_a_ros_process_without_the_loopback_set_up_is_refused(change, needle):
    env = rosenv.loopback_environment(3, base={})
    for key, value in change.items():
        if value is None:
            env.pop(key)
        else:
            env[key] = value
    with pytest.raises(ParameterError, match=needle):
        rosenv.check_loopback(env)


def test_a_profile_that_lets_traffic_out_is_refused(tmp_path):
    profile = tmp_path / "open.xml"
    profile.write_text("<profiles><participant profile_name='x' is_default_profile='true'/></profiles>")
    env = {**rosenv.loopback_environment(3, base={}), "FASTRTPS_DEFAULT_PROFILES_FILE": str(profile)}
    with pytest.raises(ParameterError, match="not a loopback-only profile"):
        rosenv.check_loopback(env)


def test_igprm_ros_fills_in_the_loopback_defaults_only_where_unset():
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    assert rosenv.apply_loopback_defaults(env) == ["FASTRTPS_DEFAULT_PROFILES_FILE"]
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(rosenv.LOOPBACK_PROFILE)
    with pytest.raises(ParameterError):
        rosenv.loopback_environment(102)


# --------------------------------------------------------------------------- node state
@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    """A 12 m x 8 m room at 0.05 m/px: a wall across the middle with a door at each end;
    a 'kitchen' around the lower door."""
    occ = np.zeros((160, 240), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[78:82, :] = True
    occ[78:82, 10:40] = False  # west door
    occ[78:82, 200:230] = False  # east door
    grid = Grid(occ, 0.05, (0.0, 0.0, 0.0))
    regions = tmp_path_factory.mktemp("ros") / "regions.yaml"
    regions.write_text("regions:\n  - name: kitchen\n    polygon: [[0.2, 3.0], [3.0, 3.0], [3.0, 5.0], [0.2, 5.0]]\n")
    return grid, str(regions)


def test_state_refuses_as_planner_server_does(small_map):
    grid, regions = small_map
    state = PlannerState(Settings(regions_file=regions, nodes=400))
    with pytest.raises(PlanFailure) as info:
        state.plan((1.0, 1.0), (1.0, 7.0))
    assert info.value.code == "UNKNOWN" and "no map yet" in str(info.value)
    state.set_map(grid)
    assert state.report()["refusal"] is None and state.report()["map"]["width"] == 240
    cases = {(None, (1.0, 7.0)): "TF_ERROR", ((1.0, 1.0), (50.0, 7.0)): "GOAL_OUTSIDE_MAP",
             ((-3.0, 1.0), (1.0, 7.0)): "START_OUTSIDE_MAP", ((1.0, 1.0), (0.01, 7.0)): "GOAL_OCCUPIED",
             ((6.0, 3.95), (1.0, 7.0)): "START_OCCUPIED", ((1.0, 1.0), (math.nan, 7.0)): "GOAL_OUTSIDE_MAP"}
    for (start, goal), code in cases.items():
        with pytest.raises(PlanFailure) as info:
            state.plan(start, goal)
        assert info.value.code == code, (start, goal, str(info.value))
        assert ERROR_CODES[code] >= 200 and "\n" not in str(info.value)
    with pytest.raises(PlanFailure) as info:
        state.check_planner_id("GridBased")
    assert info.value.code == "INVALID_PLANNER"
    state.check_planner_id("")
    state.check_planner_id("igprm")
    assert state.plan((1.0, 1.0), (1.0, 7.0)).success


def test_state_reads_a_sentence_once_and_refuses_a_bad_one(small_map):
    from igprm.exports import cost_to_mask_values, keepout_masks, keepout_values, regions_entered

    grid, regions = small_map
    state = PlannerState(Settings(regions_file=regions, nodes=400))
    state.set_instruction("stay out of the kitchen")  # before any map: kept, prepared on the map
    assert state.report()["map"] is None and state.prepared is None
    state.set_map(grid)
    report = state.report()
    assert report["reading"]["avoid"] == ["kitchen"] and report["refusal"] is None
    result = state.plan((1.0, 1.0), (1.0, 7.0))
    assert result.success and regions_entered(result.path_world, grid, state.regions) == []
    masks = state.masks()
    assert np.array_equal(masks["keepout"], keepout_values(keepout_masks(grid, state.regions, ["kitchen"])))
    assert np.array_equal(masks["cost"], cost_to_mask_values(result.cost_map, grid.occupancy))
    assert masks["speed"].shape == grid.shape and not masks["speed"].any()  # no zone said: no limit anywhere
    state.set_instruction("slow down in the kitchen")
    speed = state.masks()["speed"]
    inside = keepout_masks(grid, state.regions, ["kitchen"])["kitchen"] & ~grid.occupancy
    assert (speed[inside] == 50).all() and not speed[~inside].any()
    state.set_instruction("stay out of the kitchen")
    prepared = state.prepared
    state.set_instruction("keep to the wide corridors")
    state.set_instruction("stay out of the kitchen")
    assert state.prepared is prepared  # read once: the prepared map is kept
    for text, needle in (("", "empty"), ("stay out of the bathroom", "bathroom"),
                         ("take the wide and the narrow passages", "opposite")):
        state.set_instruction(text)
        report = state.report()
        assert report["refused"] == "instruction" and needle in report["refusal"]
        # the reading is shown beside the refusal where the sentence can be read at all
        assert (report["reading"] is None) == (text == "")
        assert state.masks() == {}
        with pytest.raises(PlanFailure) as info:
            state.plan((1.0, 1.0), (1.0, 7.0))
        assert info.value.code == "NO_VALID_PATH" and needle in str(info.value)
    state.set_instruction("what is the weather like?")
    report = state.report()
    assert "nothing about the route" in report["refusal"]
    assert report["reading"]["not_understood"] == ["what is the weather like"]
    state.set_instruction(None)  # no sentence: the shortest path, cost mask 0
    assert state.plan((1.0, 1.0), (1.0, 7.0)).success
    assert int(state.masks()["keepout"].max()) == 0


def test_a_plan_slower_than_the_timeout_is_answered_timeout(small_map):
    grid, regions = small_map
    state = PlannerState(Settings(nodes=400, timeout_s=1e-9))
    state.set_map(grid)
    with pytest.raises(PlanFailure) as info:
        state.plan((1.0, 1.0), (1.0, 7.0))
    assert info.value.code == "TIMEOUT" and "planner_timeout" in str(info.value)


@pytest.mark.parametrize("kwargs, needle", [
    ({"nodes": 1}, "nodes"), ({"nodes": -5}, "nodes"), ({"seed": -1}, "seed"),
    ({"timeout_s": math.nan}, "planner_timeout"), ({"timeout_s": -1.0}, "planner_timeout"),
])
def test_bad_settings_are_refused(kwargs, needle):
    with pytest.raises(ParameterError, match=needle):
        Settings(**kwargs)


def test_a_bad_regions_file_is_refused_at_start(tmp_path):
    from igprm.errors import RegionError

    with pytest.raises(RegionError):
        PlannerState(Settings(regions_file=str(tmp_path / "missing.yaml")))


def test_max_speed_setting_converts_speeds_in_metres_per_second():
    from igprm.errors import ParameterError
    from igprm.ros.planner import Settings

    with pytest.raises(ParameterError, match="max_speed"):
        Settings(max_speed=-1.0)
    assert Settings(max_speed=0.6).max_speed == 0.6
