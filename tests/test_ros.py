"""igprm_planner over real DDS, on loopback only (tests/ros_support.py): one process plays
map_server with the Willow map at 0.05 m/px, one runs the node with the Willow regions, and
tests/ros_scripts/client.py talks to it from a third. Skipped with their reason without the
``ros`` extra (and, for the action, without ``make ros``'s nav2_msgs)."""

from __future__ import annotations

import statistics
import subprocess
import sys

import numpy as np
import pytest

from igprm.errors import ParameterError
from ros_support import (
    ROOT,
    SCRIPTS,
    WILLOW,
    WILLOW_REGIONS,
    domain_id,
    needs_nav2_msgs,
    needs_ros,
    node_args,
    ros_env,
    run_client,
    start,
    stop,
)

pytestmark = needs_ros


@pytest.fixture(scope="module")
def willow(tmp_path_factory):
    """(environment, log folder) of a running map_server player and igprm_planner."""
    logs = tmp_path_factory.mktemp("ros_logs")
    env = ros_env(domain_id())
    server = start([str(SCRIPTS / "map_server.py"), str(WILLOW)], env, logs / "map_server.log")
    node = start(node_args(f"regions_file:={WILLOW_REGIONS}"), env, logs / "node.log")
    yield env, logs
    node_rc, server_rc = stop(node), stop(server)
    assert node_rc == 0, (logs / "node.log").read_text()[-3000:]
    assert server_rc == 0, (logs / "map_server.log").read_text()[-3000:]


def test_a_ros_process_cannot_start_without_the_loopback_set_up(tmp_path):
    env = ros_env(domain_id())
    del env["FASTRTPS_DEFAULT_PROFILES_FILE"]
    with pytest.raises(ParameterError, match="FASTRTPS_DEFAULT_PROFILES_FILE"):
        start(node_args(), env, tmp_path / "never.log")
    # the scripts check for themselves, before rclpy is imported
    done = subprocess.run([sys.executable, str(SCRIPTS / "client.py"), "nomap"], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode != 0 and "FASTRTPS_DEFAULT_PROFILES_FILE" in done.stderr


@needs_nav2_msgs
def test_stay_out_of_the_kitchen_over_dds(willow):
    env, logs = willow
    out = run_client("roundtrip", env, "--regions", str(WILLOW_REGIONS))
    assert out["reading"]["reading"]["avoid"] == ["kitchen"] and out["reading"]["refusal"] is None
    first = out["first"]
    assert first["frame"] == "map" and first["stamp"][0] > 0 and first["poses"] >= 2
    assert first["poses_free"] and first["segments_free"] and first["avoided"], first
    assert out["warm_ok"]
    action = out["action"]
    assert action["error"] == "NONE" and action["frame"] == "map", action
    assert action["poses_free"] and action["segments_free"] and action["avoided"], action
    assert out["action_errors"] == {"goal_outside": "GOAL_OUTSIDE_MAP", "start_outside": "START_OUTSIDE_MAP",
                                    "goal_occupied": "GOAL_OCCUPIED", "start_occupied": "START_OCCUPIED",
                                    "invalid_planner": "INVALID_PLANNER", "tf_error": "TF_ERROR"}
    refused = out["refused_reading"]
    assert refused["refused"] == "instruction" and "bathroom" in refused["refusal"]
    assert refused["reading"]["unknown_places"] == ["bathroom"]
    assert out["refused_action"]["error"] == "NO_VALID_PATH"
    assert out["refused_action"]["error_msg"] == refused["refusal"]
    assert out["places"] == 20  # ten regions: an outline and a label each
    # timings from the client process (docs/ros.md has the figures of a quiet machine);
    # bounds here are loose: CI shares its two cores
    warm = statistics.median(out["warm_ms"])
    sentence = statistics.median(out["new_sentence_ms"])
    print(f"ROS timings: warm goal -> /plan median {warm:.1f} ms (max {max(out['warm_ms']):.1f}), "
          f"new sentence -> /plan median {sentence:.0f} ms, action median "
          f"{statistics.median(out['action_warm_ms']):.1f} ms")
    assert warm < 1000 and sentence < 10000


def test_masks_equal_the_files_igprm_plan_writes(willow, tmp_path):
    from igprm.mapio import read_map_values

    env, _ = willow
    out = run_client("masks", env, str(tmp_path))
    assert out["reading"]["refusal"] is None and set(out["saved"]) == {"keepout_mask", "cost_mask"}
    for name in ("keepout_mask", "cost_mask"):
        meta = out["saved"][name]
        assert meta["frame"] == "map" and meta["origin"] == [0.0, 0.0]
        assert (meta["width"], meta["height"]) == (1165, 945)
    cmd = [sys.executable, "-m", "igprm.cli", "plan", "--map", str(WILLOW), "--regions", str(WILLOW_REGIONS),
           "--instruction", "stay out of the kitchen", "--start", "14.5,21", "--goal", "14.5,33",
           "--keepout", str(tmp_path / "keepout.yaml"), "--nav2-mask", str(tmp_path / "cost.yaml")]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    for topic, file in (("keepout_mask", "keepout.yaml"), ("cost_mask", "cost.yaml")):
        values, meta = read_map_values(tmp_path / file)
        received = np.load(tmp_path / f"{topic}.npy")
        assert received.shape == values.shape
        assert np.array_equal(received, values), f"{topic}: {(received != values).sum()} cells differ"
        assert abs(out["saved"][topic]["resolution"] - meta.resolution) < 1e-7
    assert int(np.load(tmp_path / "keepout_mask.npy").max()) == 100


def test_500_malformed_messages_then_a_good_request(willow):
    env, logs = willow
    out = run_client("fuzz", env, "520")
    assert out["sent"] >= 500 and not out["unanswered"], out
    assert set(out["refused"]) <= {"map", "goal", "start", "instruction"} and sum(out["refused"].values()) == 520
    good = out["good"]
    assert good is not None and good["poses_free"] and good["segments_free"], out
    log = (logs / "node.log").read_text()
    assert "Traceback" not in log


def test_parameters(willow):
    env, _ = willow
    out = run_client("params", env)
    for name in ("regions_file", "instruction", "model", "nodes", "seed", "start", "planner_ids",
                 "planner_timeout", "map_topic", "plan_topic", "reading_topic", "keepout_mask_topic",
                 "cost_mask_topic", "speed_mask_topic", "places_topic", "action_name", "max_speed"):
        assert name in out["listed"]
    assert out["values"][0] == str(WILLOW_REGIONS) and out["values"][2] == ["igprm"]
    assert out["set_instruction"]["successful"] and out["reading"]["reading"]["avoid"] == ["lobby"]
    assert not out["set_seed"]["successful"] and "start-up" in out["set_seed"]["reason"]
    assert not out["set_bad_start"]["successful"] and "start must be" in out["set_bad_start"]["reason"]
    assert out["set_start"]["successful"]


@needs_nav2_msgs
def test_goal_before_any_map(tmp_path):
    env = ros_env(domain_id())
    node = start(node_args(), env, tmp_path / "node.log")
    try:
        out = run_client("nomap", env)
    finally:
        assert stop(node) == 0, (tmp_path / "node.log").read_text()[-3000:]
    assert out["goal"]["refused"] == "goal" and "no map yet" in out["goal"]["refusal"]
    assert out["action"]["error"] == "UNKNOWN" and "no map yet" in out["action"]["error_msg"]


@pytest.mark.parametrize("params, needle", [
    (["regions_file:=/nonexistent/regions.yaml"], "regions file not found"),
    (["nodes:=1"], "nodes must be"),
    (["nodes:=many"], "nodes"),
])
def test_bad_start_up_parameters_exit_with_one_line(tmp_path, params, needle):
    env = ros_env(domain_id())
    proc = start(node_args(*params), env, tmp_path / "node.log")
    assert proc.wait(60) == 1
    log = (tmp_path / "node.log").read_text()
    assert needle in log and "Traceback" not in log


def test_igprm_ros_is_the_same_node(tmp_path):
    env = ros_env(domain_id())
    proc = start(["-m", "igprm.cli", "ros", "--ros-args", "-p", "nodes:=1"], env, tmp_path / "cli.log")
    assert proc.wait(60) == 1
    assert "igprm ros: error: nodes must be" in (tmp_path / "cli.log").read_text()
