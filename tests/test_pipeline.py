"""The drop-in planner on real maps: resampling, tiled prediction, world coordinates,
collision checks on the original map, bad input, and the ``igprm plan`` command.

Models are tiny random-init networks with a fake embedder: nothing here depends on the
bundled weights (or on them being good).
"""

from __future__ import annotations

import json
import logging
import re

import numpy as np
import pytest
import torch
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from igprm import Grid, MapError, ParameterError, PointError, load_map
from igprm.envs import INTENTS
from igprm.cli import main
from igprm.embed import Projection
from igprm.exports import load_nav2_mask
from igprm.mapio import bundled_map_path, save_map
from igprm.model import CostModel, CostNet
from igprm.model.checkpoint import build_network, make_checkpoint, save_checkpoint
from igprm.dropin import MAX_MAP_PIXELS_ENV, build_map_roadmap, max_map_pixels, plan_on_map
from igprm.planning.collision import path_free, segments_free
from igprm.resample import (
    MAX_NODES,
    MIN_NODES,
    Resampling,
    choose_resampling,
    cost_to_original,
    cost_to_working,
    model_scale,
    node_count,
    resample_grid,
)
from igprm.costs import LearnedCost, make_request
from igprm.costs.tiling import predict_tiled, tile_windows

from fakes import seeded_embedder

EMBEDDER = "fake-dropin-embedder"


FakeEmbedder = seeded_embedder(EMBEDDER, 12)


def tiny_payload(scale: float = 0.25, source: str = "manifest", seed: int = 0) -> dict:
    torch.manual_seed(seed)
    net = CostNet("unet16", 4, layer_names=["step_height"], backbone_kwargs={"base": 4, "depth": 2}).eval()
    return make_checkpoint(net, embedder_name=EMBEDDER, embedder_dim=FakeEmbedder.dim,
                           projection_state=Projection(FakeEmbedder.dim, 4, seed=1).to_state(),
                           data={"env": "indoor", "intents": [], "manifest_hash": "test",
                                 "pixel_scale_m": scale, "pixel_scale_source": source},
                           training={"epochs": 0, "best_epoch": 0, "val_loss": 1.0, "seed": seed})


def tiny_model(**kw) -> CostModel:
    payload = tiny_payload(**kw)
    return CostModel(build_network(payload), payload, embedder=FakeEmbedder())


@pytest.fixture(scope="module")
def model() -> CostModel:
    return tiny_model()


@pytest.fixture(scope="module")
def willow() -> Grid:
    return load_map(bundled_map_path("willow-full-0.05"))


@pytest.fixture(scope="module")
def rilo() -> Grid:
    return load_map(bundled_map_path("rilo"))


def two_rooms(h: int = 60, w: int = 80, door: bool = True) -> np.ndarray:
    """bool (h, w): a border wall and a wall at x = 40..41 with a 10 px door (or none)."""
    occ = np.zeros((h, w), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[:, 40:42] = True
    if door:
        occ[25:35, 40:42] = False
    return occ


# ------------------------------------------------------------------ coordinates
@settings(max_examples=40, deadline=None)
@given(x=st.floats(0, 1234.99), y=st.floats(0, 1199.99))
def test_world_pixel_round_trip_on_rilo(rilo, x, y):
    assert rilo.origin[:2] == (-42.5, -33.0)
    px = np.array([x, y])
    world = rilo.pixel_to_world(px)
    assert np.allclose(rilo.world_to_pixel(world), px, atol=1e-9)
    assert np.allclose(rilo.pixel_to_world(rilo.world_to_pixel(world)), world, atol=1e-9)


def test_rilo_lower_left_corner_is_the_origin(rilo):
    assert np.allclose(rilo.pixel_to_world(np.array([0.0, rilo.height])), (-42.5, -33.0))
    assert np.allclose(rilo.world_to_pixel(np.array([-42.5 + 0.05, -33.0 + 0.05])), (1.0, rilo.height - 1.0))


@settings(max_examples=30, deadline=None)
@given(down=st.integers(1, 7), up=st.integers(1, 3), x=st.floats(0, 1), y=st.floats(0, 1),
       yaw=st.sampled_from([0.0, 0.3]))
def test_working_grid_places_pixels_at_the_same_world_points(rilo, down, up, x, y, yaw):
    rs = Resampling(down=down) if up == 1 else Resampling(up=up)
    grid = Grid(rilo.occupancy[:37, :53], rilo.resolution, (-42.5, -33.0, yaw))
    work = resample_grid(grid, rs)
    assert work.shape == rs.working_shape(grid.shape)
    assert work.resolution == pytest.approx(grid.resolution * rs.down / rs.up)
    p = np.array([x * work.width, y * work.height])
    assert np.allclose(work.pixel_to_world(p), grid.pixel_to_world(rs.to_original(p)), atol=1e-9)
    assert np.allclose(rs.to_working(rs.to_original(p)), p)


# ------------------------------------------------------------------ resampling
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), down=st.integers(2, 6), h=st.integers(5, 30), w=st.integers(5, 30))
def test_any_obstacle_resampling_is_conservative(seed, down, h, w):
    rng = np.random.default_rng(seed)
    occ = rng.random((h, w)) < 0.08
    rs = Resampling(down=down)
    work = resample_grid(Grid(occ), rs).occupancy
    # Every original obstacle lies in a working obstacle cell, padding counts as obstacle.
    rows, cols = np.nonzero(occ)
    assert work[rows // down, cols // down].all()
    assert work[-1, :].all() if h % down else True
    # Segments free on the working map are free on the original map.
    hw, ww = work.shape
    p0 = rng.random((60, 2)) * [ww, hw]
    p1 = rng.random((60, 2)) * [ww, hw]
    ok = segments_free(work, p0, p1)
    assert segments_free(occ, rs.to_original(p0[ok]), rs.to_original(p1[ok])).all()


def test_choose_resampling_rounds_to_integer_factors():
    assert choose_resampling(0.05, 0.23) == Resampling(down=5)
    assert choose_resampling(0.05, 0.186) == Resampling(down=4)
    assert choose_resampling(0.5, 0.23) == Resampling(up=2)
    assert choose_resampling(0.05, None) == Resampling()
    with pytest.raises(ParameterError, match="scale"):
        choose_resampling(0.05, -1.0)
    with pytest.raises(ParameterError, match="coarser"):
        choose_resampling(10.0, 0.1)


def test_model_scale_uses_the_checkpoint_or_the_documented_fallback():
    assert model_scale(tiny_model(scale=0.3)) == pytest.approx(0.3)
    assert model_scale(tiny_model(scale=1.0, source="default")) is None  # the map's own pixels


def test_cost_maps_go_to_working_scale_and_back():
    rng = np.random.default_rng(0)
    rs = Resampling(down=3)
    work = rng.random((4, 5)).astype(np.float32)
    orig = cost_to_original(work, rs, (11, 14))
    assert orig.shape == (11, 14)
    assert orig[5, 7] == work[1, 2]
    back = cost_to_working(orig, rs)
    assert back.shape == (4, 5)
    assert np.array_equal(back[:3, :4], work[:3, :4])
    assert np.all(back[3, :] == 1.0) and np.all(back[:, 4] == 1.0)  # padded blocks cost 1
    up = Resampling(up=2)
    fine = cost_to_working(work, up)
    assert fine.shape == (8, 10)
    assert np.allclose(cost_to_original(fine, up, (4, 5)), work)


def test_node_count_follows_free_area_within_bounds():
    assert node_count(10_000, 0.2) == 2000
    assert node_count(10, 0.2) == MIN_NODES
    assert node_count(10**9, 0.2) == MAX_NODES
    assert node_count(10_000) == 2000                       # the default: 0.2 per pixel
    assert node_count(10_000, resolution=0.25) == 2000      # 3.2 per m2: under the cap
    assert node_count(100_000, resolution=0.1) == 3200      # capped at 3.2 per free m2
    assert node_count(100_000, 0.2, resolution=0.1) == 20000  # a given density is used as it is
    with pytest.raises(ParameterError, match="density"):
        node_count(100, 0.0)


@settings(max_examples=80, deadline=None)
@given(size=st.integers(1, 2000), tile=st.integers(64, 300), margin=st.integers(0, 12),
       align=st.sampled_from([1, 4, 8]))
def test_tile_cores_partition_the_axis(size, tile, margin, align):
    windows = tile_windows(size, tile, margin, align)
    cores = np.concatenate([np.arange(c0, c1) for _, _, c0, c1 in windows])
    assert np.array_equal(cores, np.arange(size))
    for w0, w1, c0, c1 in windows:
        assert w1 - w0 <= tile or len(windows) == 1
        assert w0 <= c0 < c1 <= w1 and w0 % align == 0
        assert c0 - w0 >= min(margin, c0) and w1 - c1 == min(margin, size - c1)


class LocalModel:
    """A stand-in network whose output at a cell depends on the 5 x 5 cells around it."""

    layer_names = ("step_height",)

    def __init__(self):
        self.shapes = []

    def map_channels(self, grid):
        from igprm.model.channels import grid_channels

        return grid_channels(grid, self.layer_names)

    def predict_embedded(self, maps, emb):
        self.shapes.append(maps.shape[-2:])
        x = maps[:, 0] + maps[:, 1] * 2 + emb[:, :1, None]
        return np.stack([ndimage.uniform_filter(v, 5, mode="constant") / 4 for v in x]).clip(0, 1)


def test_tiled_prediction_equals_whole_map_prediction_for_a_local_model():
    rng = np.random.default_rng(3)
    grid = Grid(rng.random((150, 230)) < 0.2, layers={"step_height": rng.random((150, 230)) * 0.2})
    emb = np.full(3, 0.25, dtype=np.float32)
    whole = predict_tiled(LocalModel(), grid, emb, tile=512)
    tiled_model = LocalModel()
    tiled = predict_tiled(tiled_model, grid, emb, tile=64, margin=4)
    assert len(tiled_model.shapes) > 4 and max(max(s) for s in tiled_model.shapes) <= 64
    assert np.allclose(tiled, whole, atol=1e-6)


def test_one_window_prediction_equals_costmodel_predict(model):
    rng = np.random.default_rng(4)
    # a grid at the model's working scale: CostModel.predict resamples others to it first
    grid = Grid(rng.random((40, 50)) < 0.2, model.pixel_scale,
                layers={"step_height": (rng.random((40, 50)) < 0.1) * 0.5})
    source = LearnedCost(model)
    assert np.allclose(source.cost(grid, make_request("hug the walls")), model.predict(grid, "hug the walls"))
    # A map without the model's step layer reads it as zeros.
    bare = Grid(grid.occupancy, model.pixel_scale)
    zeros = grid.with_layers({"step_height": np.zeros((40, 50))})
    assert np.allclose(source.cost(bare, make_request("go")), model.predict(zeros, "go"))


# ------------------------------------------------------------------ planning on real maps
def test_world_path_on_willow_lies_in_free_space_of_the_original_map(willow, model):
    start, goal = (12.0, 40.0), (50.0, 8.0)
    r = plan_on_map(willow, start, goal, "keep away from the walls", model=model)
    assert r.success, r.message
    assert r.coordinates == "world"
    assert np.allclose(r.path_world[0], start) and np.allclose(r.path_world[-1], goal)
    pixels = willow.world_to_pixel(r.path_world)
    assert np.allclose(pixels, r.path_pixels)
    assert path_free(willow.occupancy, pixels)
    assert r.roadmap.resampling == Resampling(down=5)
    assert r.roadmap.working.shape == (189, 233)
    assert r.cost_map.shape == willow.shape and r.cost_map.dtype == np.float32
    assert r.length_m == pytest.approx(np.hypot(*np.diff(r.path_world, axis=0).T).sum())
    assert r.length_m >= np.hypot(50 - 12, 8 - 40)
    assert r.interpretation["text"] == "keep away from the walls"
    assert set(r.interpretation["probabilities"]) == set(INTENTS["indoor"])
    assert r.interpretation["intent"] in INTENTS["indoor"]
    for stage in ("load_ms", "resample_ms", "predict_ms", "build_ms", "query_ms", "total_ms"):
        assert r.timings[stage] >= 0


def test_same_seed_same_path_other_seed_other_roadmap(willow, model):
    a = plan_on_map(willow, (12.0, 40.0), (50.0, 8.0), "go", model=model, seed=3)
    b = plan_on_map(willow, (12.0, 40.0), (50.0, 8.0), "go", model=model, seed=3)
    c = plan_on_map(willow, (12.0, 40.0), (50.0, 8.0), "go", model=model, seed=4)
    assert np.array_equal(a.path_world, b.path_world)
    assert not np.array_equal(a.roadmap.roadmap.points, c.roadmap.roadmap.points)


def test_start_in_space_the_working_map_closes_is_joined_on_the_original_map():
    occ = np.zeros((100, 100), dtype=bool)
    occ[:, 50:52] = True           # a wall; its working cells (5 px) cover x = 50..54
    occ[45:55, 50:52] = False      # with a door
    grid = Grid(occ, 0.05)
    start = (52.5, 20.5)           # free here, but its working cell holds the wall
    rm = build_map_roadmap(grid, cost=np.zeros(occ.shape), scale=0.25, nodes=300)
    assert rm.working.occupancy[20 // 5, 52 // 5]
    r = rm.query(start, (10.5, 80.5), pixels=True)
    assert r.success, r.message
    assert np.allclose(r.path_pixels[0], start)
    assert path_free(occ, r.path_pixels)


def test_coarse_map_is_refined_and_path_is_free_on_it():
    occ = two_rooms(30, 40)
    occ[:, 20:21] = True
    occ[12:17, 20] = False
    grid = Grid(occ, 1.0, (3.0, -2.0, 0.0))
    r = plan_on_map(grid, grid.pixel_to_world(np.array([5.5, 5.5])), grid.pixel_to_world(np.array([35.5, 25.5])),
                    cost=np.zeros(occ.shape), scale=0.25)
    assert r.roadmap.resampling == Resampling(up=4)
    assert r.success, r.message
    assert path_free(occ, r.path_pixels)


@pytest.mark.parametrize("planner", ["igprm", "prm", "astar"])
def test_every_planner_gives_a_free_path(planner):
    occ = two_rooms()
    cost = np.zeros(occ.shape, dtype=np.float32)
    cost[20:40, 30:50] = 1.0
    r = plan_on_map(occ, (5.5, 5.5), (70.5, 50.5), cost=cost if planner != "prm" else None, planner=planner,
                    scale=None)
    assert r.success, r.message
    assert r.coordinates == "pixels"
    assert path_free(occ, r.path_pixels)


def test_unreachable_goal_is_a_no_path_result_not_an_error():
    occ = two_rooms(door=False)
    r = plan_on_map(occ, (5.5, 5.5), (70.5, 50.5), planner="prm")
    assert not r.success
    assert r.message.startswith("no path")
    assert r.path_world.shape == (0, 2) and r.length_m == np.inf


# ------------------------------------------------------------------ bad input
def _nearest(message: str) -> np.ndarray:
    m = re.search(r"nearest free point: \(([-\d.]+), ([-\d.]+)\)", message)
    assert m, message
    return np.array([float(m.group(1)), float(m.group(2))])


def test_start_in_an_obstacle_names_the_nearest_free_point_in_world_metres(rilo):
    obstacles = np.argwhere(rilo.occupancy)
    bad = rilo.pixel_to_world(obstacles[len(obstacles) // 2][::-1] + 0.5)
    free = rilo.pixel_to_world(np.argwhere(~rilo.occupancy)[0][::-1] + 0.5)
    with pytest.raises(PointError, match=r"start \(.*\) m lies in an obstacle cell") as exc:
        plan_on_map(rilo, bad, free, planner="prm")
    near = _nearest(str(exc.value))
    assert rilo.is_free(rilo.world_to_pixel(near))[0]
    assert np.hypot(*(near - bad)) < 1.0


def test_point_errors_use_the_callers_coordinates():
    occ = two_rooms()
    grid = Grid(occ, 0.5, (10.0, 20.0, 0.0))
    with pytest.raises(PointError, match=r"goal \(500, 0\) m is outside the map \(x in \[10, 50\], y in \[20, 50\] m\)"):
        plan_on_map(grid, (13.0, 45.0), (500.0, 0.0), planner="prm")
    with pytest.raises(PointError, match=r"goal \(40.5, 10.5\) lies in obstacle cell") as exc:
        plan_on_map(grid, (5.5, 5.5), (40.5, 10.5), planner="prm", pixels=True)
    near = _nearest(str(exc.value))
    assert grid.is_free(near)[0]
    with pytest.raises(PointError, match="finite"):
        plan_on_map(grid, (np.nan, 1.0), (5.5, 5.5), planner="prm")


def test_map_above_the_size_limit_is_refused(monkeypatch, tmp_path):
    path = save_map(Grid(two_rooms()), tmp_path / "m.yaml")
    monkeypatch.setenv(MAX_MAP_PIXELS_ENV, "4000")
    assert max_map_pixels() == 4000
    with pytest.raises(MapError, match=r"80x60 = 4,800 px, above the limit of 4,000 px"):
        plan_on_map(path, (5.5, 5.5), (70.5, 50.5), planner="prm", pixels=True)
    with pytest.raises(MapError, match="above the limit"):
        plan_on_map(two_rooms(), (5.5, 5.5), (70.5, 50.5), planner="prm")
    monkeypatch.setenv(MAX_MAP_PIXELS_ENV, "lots")
    with pytest.raises(ParameterError, match=MAX_MAP_PIXELS_ENV):
        plan_on_map(path, (5.5, 5.5), (70.5, 50.5), planner="prm")


def test_conflicting_or_missing_cost_sources_are_refused(model):
    occ = two_rooms()
    with pytest.raises(ParameterError, match="not both"):
        plan_on_map(occ, (5.5, 5.5), (70.5, 50.5), "go", model=model, cost=np.zeros(occ.shape))
    with pytest.raises(ParameterError, match="needs an instruction"):
        plan_on_map(occ, (5.5, 5.5), (70.5, 50.5))
    with pytest.raises(ParameterError, match="unknown planner"):
        plan_on_map(occ, (5.5, 5.5), (70.5, 50.5), planner="rrt")
    with pytest.raises(ParameterError, match="seed"):
        plan_on_map(occ, (5.5, 5.5), (70.5, 50.5), planner="prm", seed=-1)


# ------------------------------------------------------------------ the command
@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return str(save_checkpoint(tmp_path_factory.mktemp("model") / "tiny.pt", tiny_payload()))


@pytest.fixture()
def building(tmp_path):
    """A 0.05 m/px map_server map with a non-zero origin: two rooms joined by a door."""
    occ = np.kron(two_rooms(), np.ones((3, 3), dtype=bool))     # 240 x 180 px
    return save_map(Grid(occ, 0.05, (-3.0, 1.5, 0.0)), tmp_path / "building.yaml")


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_command_writes_nav_msgs_path_and_nav2_mask(tmp_path, capsys, building, checkpoint):
    out, mask = tmp_path / "path.yaml", tmp_path / "mask.yaml"
    code, stdout, _ = _run(capsys, "plan", "--map", building, "--start=-2.5,10", "--goal", "8.5,2.5",
                           "--instruction", "aim for wider paths", "--model", checkpoint, "--out", out,
                           "--nav2-mask", mask, "--plot", tmp_path / "plot.png", "--json")
    assert code == 0
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert summary["success"] and summary["coordinates"] == "world"
    assert summary["working"]["down"] == 5 and summary["instruction"] == "aim for wider paths"
    doc = yaml.safe_load(out.read_text())
    assert doc["header"]["frame_id"] == "map"
    xy = np.array([[p["pose"]["position"]["x"], p["pose"]["position"]["y"]] for p in doc["poses"]])
    assert np.allclose(xy, summary["path"]["world"])
    q = doc["poses"][0]["pose"]["orientation"]
    d = xy[1] - xy[0]
    assert np.isclose(2 * np.arctan2(q["z"], q["w"]), np.arctan2(d[1], d[0]))
    grid = load_map(building)
    assert path_free(grid.occupancy, grid.world_to_pixel(xy))
    # The mask: values in range, read back by our own map reader with the map's obstacles.
    back = load_map(mask)
    assert back.shape == grid.shape and back.resolution == grid.resolution and back.origin == grid.origin
    assert np.array_equal(back.occupancy, grid.occupancy)
    values = load_nav2_mask(mask)
    assert values.min() >= 0 and values.max() <= 1
    plan = plan_on_map(building, (-2.5, 10.0), (8.5, 2.5), "aim for wider paths", model=checkpoint)
    free = ~grid.occupancy
    assert np.abs(values[free] - plan.cost_map[free]).max() <= 0.0101
    assert (tmp_path / "plot.png").stat().st_size > 0


def test_plan_command_geojson_and_pixels(tmp_path, capsys, building, checkpoint):
    out = tmp_path / "path.out"
    code, stdout, _ = _run(capsys, "plan", "--map", building, "--pixels", "--start", "10.5,20.5", "--goal",
                           "220.5,160.5", "--instruction", "go", "--model", checkpoint, "--out", out,
                           "--format", "geojson", "--json")
    assert code == 0
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert summary["coordinates"] == "pixels"
    assert np.allclose(summary["path"]["pixels"][0], (10.5, 20.5))
    doc = json.loads(out.read_text())
    assert doc["type"] == "FeatureCollection"
    assert np.allclose(doc["features"][0]["geometry"]["coordinates"], summary["path"]["world"])


def test_plan_command_exit_codes(tmp_path, capsys):
    closed = save_map(Grid(two_rooms(door=False), 0.25), tmp_path / "closed.yaml")
    code, stdout, _ = _run(capsys, "plan", "--map", closed, "--planner", "prm", "--start", "2,2", "--goal", "18,2")
    assert code == 3 and len(stdout.strip().splitlines()) == 1 and stdout.startswith("no path")
    code, stdout, _ = _run(capsys, "plan", "--map", closed, "--planner", "prm", "--start", "2,2", "--goal", "18,2",
                           "--json")
    assert code == 3
    assert json.loads(stdout.strip().splitlines()[-1])["message"].startswith("no path")
    code, _, err = _run(capsys, "plan", "--map", closed, "--planner", "prm", "--start", "10.2,7", "--goal", "18,2")
    assert code == 1 and "nearest free point" in err and " m " in err
    code, _, err = _run(capsys, "plan", "--map", closed, "--planner", "prm", "--start", "2,2", "--goal", "18,2",
                        "--out", tmp_path / "p.txt")
    assert code == 1 and "cannot tell the path format" in err
    code, _, err = _run(capsys, "plan", "--map", closed, "--start", "2,2", "--goal", "18,2",
                        "--model", tmp_path / "missing.pt", "--instruction", "go")
    assert code == 1 and "does not exist" in err


def test_plan_command_reports_yaml_problems(tmp_path, capsys, caplog):
    save_map(Grid(two_rooms(), 0.25), tmp_path / "m.yaml")
    doc = yaml.safe_load((tmp_path / "m.yaml").read_text())
    (tmp_path / "extra.yaml").write_text(yaml.safe_dump({**doc, "frame": "map"}))
    with caplog.at_level(logging.WARNING, logger="igprm.mapio"):
        code, _, _ = _run(capsys, "plan", "--map", tmp_path / "extra.yaml", "--planner", "prm",
                          "--start", "2,2", "--goal", "18,2")
    assert code == 0
    assert "ignoring unknown map YAML key(s) frame" in caplog.text
    (tmp_path / "origin2.yaml").write_text(yaml.safe_dump({**doc, "origin": [0.0, 0.0]}))
    code, _, err = _run(capsys, "plan", "--map", tmp_path / "origin2.yaml", "--planner", "prm",
                        "--start", "2,2", "--goal", "18,2")
    assert code == 1 and "'origin' must be a list of 3 numbers" in err


def test_colliding_segment_is_replanned_on_the_original_map():
    occ = two_rooms()
    rm = build_map_roadmap(occ, planner="prm")
    path = np.array([[5.5, 5.5], [70.5, 10.5]])  # straight through the wall
    fixed, repaired = rm._verify(path)
    assert repaired == 1
    assert path_free(occ, fixed)
    assert np.allclose(fixed[0], path[0]) and np.allclose(fixed[-1], path[-1])


def test_tiled_prediction_inside_the_pipeline_reproduces_the_whole_map(willow):
    model = tiny_model(seed=2)
    with torch.no_grad():  # larger weights: costs that vary over the map (std about 0.3)
        for p in model.net.parameters():
            p.mul_(2.0)
    whole = build_map_roadmap(willow, "go", model=model, nodes=300)
    tiled = build_map_roadmap(willow, "go", model=model, nodes=300, tile=96, margin=24)
    assert tiled.cost.shape == whole.cost.shape == (189, 233)
    assert whole.cost.std() > 0.1
    # The tiny net's receptive field (about 41 px) fits in the margin on either side.
    assert np.abs(tiled.cost - whole.cost).max() < 1e-4
    cut = build_map_roadmap(willow, "go", model=model, nodes=300, tile=96, margin=0)
    assert np.abs(cut.cost - whole.cost).max() > 0.1


def serpentine() -> np.ndarray:
    """bool (40, 40): four walls with gaps at alternate ends; start band to goal band
    needs at least four turns."""
    occ = np.zeros((40, 40), dtype=bool)
    for i, row in enumerate((8, 16, 24, 32)):
        occ[row:row + 2, :] = True
        occ[row:row + 2, (0, 1, 2) if i % 2 else (37, 38, 39)] = False
    return occ


def test_roadmap_that_misses_a_connection_falls_back_to_grid_astar():
    occ = serpentine()
    r = plan_on_map(occ, (2.5, 2.5), (2.5, 37.5), planner="prm", nodes=2, k=1)
    assert r.success, r.message
    assert r.plan.planner == "astar" and r.summary()["grid_fallback"]
    assert "joined along the working grid (the 2-node roadmap did not join them)" in r.message
    assert path_free(occ, r.path_pixels)
    dense = plan_on_map(occ, (2.5, 2.5), (2.5, 37.5), planner="prm", nodes=800)
    assert dense.success and dense.plan.planner == "prm" and not dense.summary()["grid_fallback"]


def split_building() -> np.ndarray:
    """bool (400, 600): a full wall at column 300 (two free regions); the left one split by a
    wall at row 200 with a one-pixel door at column 20, which a sparse roadmap misses."""
    occ = np.zeros((400, 600), dtype=bool)
    occ[:, 300] = True
    occ[200, :300] = True
    occ[200, 20] = False
    return occ


def test_unconnected_pairs_answer_as_fast_as_connected_ones():
    """A pair in two free regions fails at once, and a pair the roadmap leaves unconnected in
    one region joins along the grid in a window, not by a search of the whole map (about
    0.1 s here against 0.6 s for the old pure-Python grid A* on an idle machine). Generous
    bounds for a shared machine; the real figures are `igprm bench bigmap`'s
    `query_ms_max`."""
    import time

    occ = split_building()
    yy, xx = np.mgrid[0:400, 0:600]
    cost = (0.2 + 0.2 * np.sin(xx / 7.0) * np.sin(yy / 5.0)).astype(np.float32)
    cost[185:216] = 0.6               # the door is costly: the cheap-region repair does not bridge it
    prepared = build_map_roadmap(occ, cost=cost, nodes=60, k=4, seed=0)
    prepared.query((100.5, 100.5), (150.5, 120.5))              # warm the caches
    t = time.perf_counter()
    apart = prepared.query((100.5, 100.5), (450.5, 100.5))
    apart_s = time.perf_counter() - t
    assert not apart.success and "not connected" in apart.message
    t = time.perf_counter()
    door = prepared.query((100.5, 100.5), (100.5, 300.5))
    door_s = time.perf_counter() - t
    assert door.success, door.message
    assert door.summary()["grid_fallback"] and "joined along the working grid" in door.message
    assert path_free(occ, door.path_pixels)
    assert apart_s < 0.45 and door_s < 0.45, (apart_s, door_s)
    again = prepared.query((100.5, 100.5), (100.5, 300.5))      # deterministic
    np.testing.assert_array_equal(again.path_pixels, door.path_pixels)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_exact_maps_check_segments_like_the_planner(seed):
    from igprm.planning.gridgraph import exact_maps
    from igprm.planning.collision import segments_free_fast

    rng = np.random.default_rng(seed)
    occ = rng.random((17, 23)) < 0.15
    p0 = rng.random((80, 2)) * [23, 17]
    p1 = p0 + rng.normal(0, 4, (80, 2))
    p1 = np.clip(p1, 0, [22.999, 16.999])
    assert np.array_equal(segments_free_fast(exact_maps(occ), p0, p1), segments_free(occ, p0, p1))


@pytest.mark.slow
def test_bigmap_benchmark_prints_one_json_line(capsys):
    code = main(["bench", "bigmap", "--scales", "0.5,1", "--threads", "1", "--json"])
    assert code == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["map_px"] == [1165, 945] and report["success"]
    assert [r["scale"] for r in report["scales"]] == [0.5, 1.0]
    assert 0 < report["warm_s"] < report["e2e_s"] and report["peak_mb"] > 0
    assert report["scales"][1]["pixels"] > 3.9 * report["scales"][0]["pixels"]
    replan = report["replan"]
    for key in ("sentence_ms", "reworded_ms", "dijkstra_ms", "query_ms", "query_refined_ms", "query_ms_max",
                "query_refined_ms_max"):
        assert replan[key] > 0, key
    assert replan["reworded_stages_ms"]["predict_ms"] < replan["sentence_stages_ms"]["predict_ms"]  # kept
    assert replan["query_ms_max"] >= replan["query_ms"] and replan["query_refined_ms_max"] >= replan["query_refined_ms"]
    assert len(replan["load_average"]["before"]) == 3
