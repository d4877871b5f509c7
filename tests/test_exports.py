"""Exports: nav_msgs/Path dicts and files, GeoJSON, Nav2 cost masks (map_server round trip)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm import exports
from igprm.errors import CostMapError, IgprmError, MapError, ParameterError, PointError
from igprm.grid import Grid
from igprm.mapio import load_map, map_server_values, read_map_yaml

coord = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
paths = st.lists(st.tuples(coord, coord), min_size=1, max_size=12).map(lambda p: np.array(p, dtype=np.float64))


def _yaw(q: dict) -> float:
    return 2.0 * math.atan2(q["z"], q["w"])


def _same_angle(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, 2 * math.pi)) < 1e-9


# ------------------------------------------------------------------- nav_msgs
def test_nav_msgs_shape_and_header():
    msg = exports.path_to_nav_msgs([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]], frame_id="odom", stamp=12.25, z=0.5)
    assert set(msg) == {"header", "poses"}
    assert msg["header"] == {"stamp": {"sec": 12, "nanosec": 250_000_000}, "frame_id": "odom"}
    assert len(msg["poses"]) == 3
    for pose, (x, y) in zip(msg["poses"], [(0, 0), (1, 0), (1, 2)]):
        assert pose["header"] == msg["header"]
        assert pose["pose"]["position"] == {"x": x, "y": y, "z": 0.5}
        assert set(pose["pose"]["orientation"]) == {"x", "y", "z", "w"}
    yaws = [_yaw(p["pose"]["orientation"]) for p in msg["poses"]]
    assert yaws == pytest.approx([0.0, math.pi / 2, math.pi / 2])


def test_nav_msgs_default_stamp_is_zero_and_carry():
    assert exports.path_to_nav_msgs([[1.0, 2.0]])["header"]["stamp"] == {"sec": 0, "nanosec": 0}
    stamp = exports.path_to_nav_msgs([[1.0, 2.0]], stamp=2.9999999999)["header"]["stamp"]
    assert stamp == {"sec": 3, "nanosec": 0}


def test_single_pose_gets_yaw_zero_and_zero_segments_keep_yaw():
    (pose,) = exports.path_to_nav_msgs([[3.0, 4.0]])["poses"]
    assert pose["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    yaws = exports.path_yaws([[0, 0], [0, 0], [0, 1], [0, 1], [-1, 1]])
    assert yaws == pytest.approx([0.0, math.pi / 2, math.pi / 2, math.pi, math.pi])


@settings(max_examples=60, deadline=None)
@given(paths)
def test_orientation_is_unit_and_follows_leaving_segment(path):
    poses = exports.path_to_nav_msgs(path)["poses"]
    assert len(poses) == len(path)
    prev = 0.0
    for i, pose in enumerate(poses):
        q = pose["pose"]["orientation"]
        assert q["x"] == 0.0 and q["y"] == 0.0
        assert math.isclose(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2, 1.0, abs_tol=1e-12)
        if i + 1 < len(path):
            d = path[i + 1] - path[i]
            if d[0] != 0 or d[1] != 0:
                prev = math.atan2(d[1], d[0])
        assert _same_angle(_yaw(q), prev)


# ------------------------------------------------------------------- files
@pytest.mark.parametrize("name, fmt", [("p.yaml", "yaml"), ("p.yml", "yaml"), ("p.json", "json")])
def test_write_path_nav_msgs_files_read_back(tmp_path, name, fmt):
    path = np.array([[0.5, 1.5], [2.0, 1.5], [2.0, -3.25]])
    out = exports.write_path(path, tmp_path / "sub" / name, stamp=7.5)
    text = out.read_text(encoding="utf-8")
    doc = yaml.safe_load(text) if fmt == "yaml" else json.loads(text)
    assert doc == exports.path_to_nav_msgs(path, stamp=7.5)


def test_write_path_geojson_and_explicit_format(tmp_path):
    path = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 8.0]])
    doc = json.loads(exports.write_path(path, tmp_path / "p.geojson").read_text(encoding="utf-8"))
    assert doc == exports.path_to_geojson(path)
    forced = exports.write_path(path, tmp_path / "p.txt", format="json")
    assert json.loads(forced.read_text(encoding="utf-8"))["poses"][2]["pose"]["position"]["y"] == 8.0


def test_geojson_structure():
    path = [[0.0, 0.0], [3.0, 4.0], [3.0, 8.0]]
    doc = exports.path_to_geojson(path, properties={"instruction": "aim for wider paths"})
    assert doc["type"] == "FeatureCollection" and "crs" not in doc
    line, start, goal = doc["features"]
    assert line["geometry"] == {"type": "LineString", "coordinates": path}
    assert start["geometry"] == {"type": "Point", "coordinates": [0.0, 0.0]}
    assert goal["geometry"] == {"type": "Point", "coordinates": [3.0, 8.0]}
    assert [f["properties"]["role"] for f in doc["features"]] == ["path", "start", "goal"]
    assert line["properties"]["length_m"] == pytest.approx(9.0)
    assert all(f["properties"]["instruction"] == "aim for wider paths" for f in doc["features"])
    assert all(f["properties"]["units"] == "m" and f["properties"]["frame_id"] == "map" for f in doc["features"])
    single = exports.path_to_geojson([[1.0, 2.0]])["features"][0]["geometry"]["coordinates"]
    assert single == [[1.0, 2.0], [1.0, 2.0]]


@pytest.mark.parametrize("bad", [[], np.zeros((0, 2)), [[1.0, 2.0, 3.0]], [[0.0, float("nan")]], "path", [[0, float("inf")]]])
def test_bad_paths_raise_point_error(bad):
    for fn in (exports.path_to_nav_msgs, exports.path_to_geojson):
        with pytest.raises(PointError):
            fn(bad)


def test_bad_path_options(tmp_path):
    with pytest.raises(ParameterError, match="suffix"):
        exports.write_path([[0, 0]], tmp_path / "p.txt")
    with pytest.raises(ParameterError, match="unknown path format"):
        exports.write_path([[0, 0]], tmp_path / "p.yaml", format="xml")
    with pytest.raises(ParameterError, match="frame_id"):
        exports.path_to_nav_msgs([[0, 0]], frame_id="")
    with pytest.raises(ParameterError, match="stamp"):
        exports.path_to_nav_msgs([[0, 0]], stamp=-1.0)
    with pytest.raises(ParameterError, match="JSON"):
        exports.path_to_geojson([[0, 0]], properties={"x": object()})


# ------------------------------------------------------------------- Nav2 mask
def _map_and_cost(seed: int = 0, shape: tuple[int, int] = (17, 23)) -> tuple[Grid, np.ndarray]:
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < 0.2
    cost = rng.random(shape).astype(np.float32)
    cost[0, :4] = [0.0, 1.0, 0.995, 0.005]
    return Grid(occ, resolution=0.05, origin=(-1.5, 2.25, 0.3)), cost


def test_mask_pixels_follow_the_formula():
    grid, cost = _map_and_cost()
    pixels = exports.cost_to_nav2_mask(cost, grid.occupancy)
    assert pixels.dtype == np.uint8 and pixels.shape == cost.shape
    assert pixels.min() >= 0 and pixels.max() <= 255
    v = np.minimum(np.floor(cost.astype(np.float64) * 100 + 0.5), 99)
    v[grid.occupancy] = 100
    assert np.array_equal(exports.cost_to_mask_values(cost, grid.occupancy), v.astype(np.uint8))
    assert np.array_equal(pixels, np.floor(2.55 * (100 - v) + 0.5).astype(np.uint8))
    assert np.all(pixels[grid.occupancy] == 0)
    free = ~grid.occupancy
    assert np.all(pixels[free & (cost == 0)] == 255)
    assert np.all(pixels[free] >= 3)  # free cells never reach value 100 (grey 0)


def test_every_mask_value_survives_map_server_scale_mode():
    values = np.arange(101, dtype=np.uint8)[None]
    back = map_server_values(exports.mask_values_to_pixels(values), mode="scale", negate=False,
                             occupied_thresh=exports.MASK_OCCUPIED_THRESH, free_thresh=exports.MASK_FREE_THRESH)
    assert np.array_equal(back, values.astype(np.int8))


def test_nav2_cost_conversions():
    v = np.array([-1, 0, 1, 50, 99, 100])
    assert exports.nav2_costs(v).tolist() == [255, 0, 3, 127, 251, 254]
    assert exports.nav2_costs(v, "static_layer").tolist() == [255, 0, 2, 127, 251, 254]
    assert exports.nav2_costs(v, "static_layer", lethal_cost_threshold=50).tolist() == [255, 0, 5, 254, 254, 254]
    with pytest.raises(ParameterError):
        exports.nav2_costs(v, "voxel_layer")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mask_round_trip_through_load_map(tmp_path, seed):
    grid, cost = _map_and_cost(seed)
    yaml_path = exports.write_nav2_mask(cost, grid, tmp_path / "mask" / "keepout.yaml")
    meta = read_map_yaml(yaml_path)
    assert meta.mode == "scale" and meta.negate is False
    assert meta.image == yaml_path.with_suffix(".pgm") and meta.image.read_bytes()[:2] == b"P5"
    assert (meta.free_thresh, meta.occupied_thresh) == (exports.MASK_FREE_THRESH, exports.MASK_OCCUPIED_THRESH)
    back = load_map(yaml_path)
    assert np.array_equal(back.occupancy, grid.occupancy)
    assert back.resolution == grid.resolution and back.origin == pytest.approx(grid.origin)
    loaded = exports.load_nav2_mask(yaml_path)
    assert loaded.dtype == np.float32 and loaded.shape == cost.shape
    free = ~grid.occupancy
    assert np.max(np.abs(loaded[free] - cost[free])) <= 0.01 + 1e-6
    assert np.all(loaded[grid.occupancy] == 1.0)


def test_mask_bad_inputs(tmp_path):
    grid, cost = _map_and_cost()
    nan = cost.copy()
    nan[3, 3] = np.nan
    with pytest.raises(CostMapError, match="NaN"):
        exports.cost_to_nav2_mask(nan)
    with pytest.raises(CostMapError, match="NaN"):
        exports.write_nav2_mask(nan, grid, tmp_path / "m.yaml")
    with pytest.raises(CostMapError, match="shape"):
        exports.write_nav2_mask(cost[:-1], grid, tmp_path / "m.yaml")
    with pytest.raises(CostMapError, match=r"\[0, 1\]"):
        exports.cost_to_nav2_mask(cost * 2)
    with pytest.raises(MapError, match="shape"):
        exports.cost_to_nav2_mask(cost, grid.occupancy[:, :-1])
    with pytest.raises(ParameterError, match=".yaml"):
        exports.write_nav2_mask(cost, grid, tmp_path / "m.pgm")
    with pytest.raises(MapError, match="Grid"):
        exports.write_nav2_mask(cost, grid.occupancy, tmp_path / "m.yaml")
    with pytest.raises(MapError, match="not found"):
        exports.load_nav2_mask(tmp_path / "missing.yaml")
    assert issubclass(CostMapError, IgprmError) and issubclass(PointError, IgprmError)


_COORD = st.one_of(st.floats(-1e6, 1e6, allow_nan=False), st.sampled_from([0.0, -0.0, 1e-7, -3e-9, 1e17, 2.5e-5]))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(_COORD, _COORD), min_size=1, max_size=12),
       st.sampled_from(["map", "odom", "base_link", "map_2", "world/frame", "a" * 45, "yes", "null", "1.5",
                        "x: y", " map", "map#1", "kart", "é"]),
       st.one_of(st.none(), st.floats(0, 2e9, allow_nan=False)),
       st.one_of(st.just(0.0), st.floats(-5, 5, allow_nan=False)))
def test_nav_msgs_yaml_is_what_pyyaml_writes(points, frame, stamp, z):
    """The template emitter writes byte for byte what yaml.safe_dump writes (or falls back)."""
    doc = exports.path_to_nav_msgs(np.array(points, dtype=float), frame_id=frame, stamp=stamp, z=z)
    assert exports.nav_msgs_yaml(doc) == yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)
