"""The web API of ``igprm serve`` (FastAPI TestClient; tiny maps, the synthetic model, and
the small bundled corridor map with the indoor model)."""

from __future__ import annotations

import json

import io
import threading
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings as hsettings, strategies as st
from PIL import Image
from scipy import ndimage

from igprm.envs.synthetic import generate_scene
from igprm.exports import load_nav2_mask
from igprm.grid import Grid
from igprm.instructions.corpus import load_corpus
from igprm.mapio import bundled_map_path, load_map, save_map
from igprm.serve import Settings, create_app
from igprm.serve.engine import PlanEngine
from igprm.serve.lru import BuildCache, LRUStore

from fakes import TEST_TIMEOUT_S

SCENE = generate_scene(7)  # the map "synthetic-7"
GOOD = {"map": "synthetic-7", "start": SCENE.start.tolist(), "goal": SCENE.goal.tolist(),
        "instruction": "aim for wider paths", "model": "synthetic", "nodes": 200, "seed": 0}
CORRIDOR = "avz5floor_closed_corridor_only"


@pytest.fixture(scope="module")
def client() -> TestClient:
    with TestClient(create_app(Settings(timeout_s=TEST_TIMEOUT_S))) as c:
        yield c


def error_of(res: Any, status: int, code: str | None = None) -> dict[str, Any]:
    """The JSON error body of ``res``, checked for status, shape and code."""
    assert res.status_code == status, res.text
    body = res.json()
    assert set(body) >= {"error", "detail"}, body
    assert isinstance(body["detail"], str) and body["detail"].strip()
    if code is not None:
        assert body["error"] == code, body
    return body


def assert_collision_free(path: list[list[float]], occupancy: np.ndarray, step: float = 0.02) -> None:
    """Every point sampled densely along the polyline lies on the map in a free cell."""
    pts = np.asarray(path, dtype=float)
    assert pts.ndim == 2 and pts.shape[1] == 2 and len(pts) >= 2
    h, w = occupancy.shape
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(2, int(np.ceil(np.hypot(*(b - a)) / step)) + 1)
        s = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        rows, cols = np.floor(s[:, 1]).astype(int), np.floor(s[:, 0]).astype(int)
        assert ((rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)).all(), "path leaves the map"
        assert not occupancy[rows, cols].any(), f"segment {a} -> {b} crosses an obstacle"


def png_array(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im)


def map_files(tmp_path: Path, occupancy: np.ndarray, name: str = "room", resolution: float = 0.1,
              origin: tuple[float, float, float] = (-1.0, 2.0, 0.0)) -> tuple[Path, Path]:
    yaml_path = save_map(Grid(occupancy, resolution, origin), tmp_path / f"{name}.yaml")
    return yaml_path, yaml_path.with_suffix(".pgm")


def room(h: int = 30, w: int = 40, *, closed: bool = False) -> np.ndarray:
    """A room with a wall across the middle, open at the bottom unless ``closed``."""
    occ = np.zeros((h, w), dtype=bool)
    occ[:, w // 2] = True
    if not closed:
        occ[h - 6:, w // 2] = False
    return occ


def png_claiming(width: int, height: int) -> bytes:
    """A tiny PNG whose header claims ``width`` x ``height`` pixels (its data is 1 pixel)."""
    import struct
    import zlib

    data = bytearray(png_bytes(np.zeros((1, 1), dtype=bool)))
    ihdr = bytearray(data[12:29])  # b"IHDR" + 13 bytes
    ihdr[4:12] = struct.pack(">II", width, height)
    data[12:29] = ihdr
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(ihdr)) & 0xFFFFFFFF)
    return bytes(data)


def png_bytes(occupancy: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.where(occupancy, 0, 254).astype(np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


# --------------------------------------------------------------------------- listing
def test_health_reports_limits(client: TestClient) -> None:
    body = client.get("/api/health").json()
    assert body["status"] == "ok"
    assert body["limits"]["max_upload_bytes"] == Settings().max_upload_bytes
    assert {"synthetic", "indoor"} <= set(body["models"])


def test_models_offer_seen_training_sentences_per_intent(client: TestClient) -> None:
    models = {m["name"]: m for m in client.get("/api/models").json()["models"]}
    for name in ("synthetic", "indoor"):
        seen = {t for texts in load_corpus(name, "paper").by_intent("seen").values() for t in texts}
        seen |= {t for texts in load_corpus(name, "extended").by_intent("seen").values() for t in texts}
        examples = models[name]["examples"]
        assert list(examples) == models[name]["intents"]
        for intent, texts in examples.items():
            assert 1 <= len(texts) <= 3
            assert set(texts) <= seen, intent


def test_list_maps_gives_bundled_and_synthetic_maps_with_sizes(client: TestClient) -> None:
    maps = {m["id"]: m for m in client.get("/api/maps").json()["maps"]}
    grid = load_map(bundled_map_path("willow-full"))
    willow = maps["willow-full"]
    assert (willow["width"], willow["height"]) == (grid.width, grid.height)
    assert willow["resolution"] == pytest.approx(grid.resolution)
    assert willow["source"] == "bundled" and willow["model"] == "building"  # the map-file default
    assert maps["synthetic-7"]["width"] == 64 and maps["synthetic-7"]["model"] == "synthetic"


def test_map_image_shows_the_occupancy(client: TestClient) -> None:
    res = client.get("/api/maps/synthetic-7/image")
    assert res.status_code == 200 and res.headers["content-type"] == "image/png"
    grey = png_array(res.content)
    assert grey.shape == SCENE.occupancy.shape
    np.testing.assert_array_equal(grey == 0, SCENE.occupancy)


# --------------------------------------------------------------------------- uploads
def test_upload_yaml_and_pgm_reads_like_map_server(client: TestClient, tmp_path: Path) -> None:
    occ = room()
    yaml_path, pgm_path = map_files(tmp_path, occ)
    files = {"image": ("room.pgm", pgm_path.read_bytes(), "image/x-portable-graymap"),
             "yaml": ("room.yaml", yaml_path.read_bytes(), "application/yaml")}
    res = client.post("/api/maps", files=files)
    assert res.status_code == 201, res.text
    entry = res.json()
    assert entry["id"].startswith("upload-") and entry["source"] == "upload"
    assert (entry["width"], entry["height"], entry["resolution"]) == (40, 30, pytest.approx(0.1))
    assert entry["origin"] == pytest.approx([-1.0, 2.0, 0.0])
    assert entry["id"] in {m["id"] for m in client.get("/api/maps").json()["maps"]}
    np.testing.assert_array_equal(png_array(client.get(entry["image"]).content) == 0, occ)
    assert client.post("/api/maps", files=files).json()["id"] == entry["id"]  # same files, same id


def test_upload_yaml_naming_another_image_file_uses_the_uploaded_image(client: TestClient, tmp_path: Path) -> None:
    yaml_path, pgm_path = map_files(tmp_path, room())
    meta = yaml.safe_load(yaml_path.read_text())
    meta["image"] = "../../elsewhere/map.pgm"
    res = client.post("/api/maps", files={"image": ("x.pgm", pgm_path.read_bytes()),
                                          "yaml": ("x.yaml", yaml.safe_dump(meta).encode())})
    assert res.status_code == 201, res.text
    assert res.json()["width"] == 40


def test_upload_single_png_with_and_without_resolution(client: TestClient) -> None:
    occ = room(24, 32)
    plain = client.post("/api/maps", files={"image": ("plain.png", png_bytes(occ), "image/png")})
    assert plain.status_code == 201, plain.text
    assert plain.json()["resolution"] == 1.0 and plain.json()["model"] == "synthetic"
    metric = client.post("/api/maps", files={"image": ("plain.png", png_bytes(occ), "image/png")},
                         data={"resolution": "0.05"})
    assert metric.status_code == 201
    assert metric.json()["resolution"] == pytest.approx(0.05) and metric.json()["id"] != plain.json()["id"]
    np.testing.assert_array_equal(png_array(client.get(plain.json()["image"]).content) == 0, occ)


def test_plan_on_an_uploaded_map(client: TestClient, tmp_path: Path) -> None:
    occ = room()
    yaml_path, pgm_path = map_files(tmp_path, occ, "plan_room")
    entry = client.post("/api/maps", files={"image": ("r.pgm", pgm_path.read_bytes()),
                                            "yaml": ("r.yaml", yaml_path.read_bytes())}).json()
    res = client.post("/api/plan", json={**GOOD, "map": entry["id"], "start": [3.5, 3.5], "goal": [36.5, 3.5]})
    assert res.status_code == 200, res.text
    result = res.json()["results"][0]
    assert result["success"]
    assert_collision_free(result["path"]["pixels"], occ)
    assert result["path"]["pixels"][0] == [3.5, 3.5] and result["path"]["pixels"][-1] == [36.5, 3.5]
    world = Grid(occ, 0.1, (-1.0, 2.0, 0.0)).pixel_to_world(np.asarray(result["path"]["pixels"]))
    np.testing.assert_allclose(result["path"]["world"], world, atol=1e-9)


# --------------------------------------------------------------------------- planning
def test_plan_on_synthetic_map_returns_a_collision_free_path_and_interpretation(client: TestClient) -> None:
    res = client.post("/api/plan", json=GOOD)
    assert res.status_code == 200, res.text
    body = res.json()
    assert body["map"]["id"] == "synthetic-7" and len(body["results"]) == 1
    r = body["results"][0]
    assert r["success"] and r["metrics"]["success"]
    path = np.asarray(r["path"]["pixels"])
    np.testing.assert_allclose(path[0], SCENE.start)
    np.testing.assert_allclose(path[-1], SCENE.goal)
    assert_collision_free(r["path"]["pixels"], SCENE.occupancy)
    seg = np.diff(path, axis=0)
    assert r["metrics"]["length_px"] == pytest.approx(float(np.hypot(seg[:, 0], seg[:, 1]).sum()))
    interp = r["interpretation"]
    assert interp["text"] == GOOD["instruction"] and interp["env"] == "synthetic"
    assert set(interp["probabilities"]) == {"narrow", "wide", "shortest"}
    assert sum(interp["probabilities"].values()) == pytest.approx(1.0, abs=1e-3)
    assert interp["intent"] == max(interp["probabilities"], key=interp["probabilities"].get)
    assert isinstance(interp["nearest"], str) and interp["nearest"]
    ref = r["roadmap"]
    assert set(ref) == {"id", "url", "total_nodes", "total_edges", "thinned"}
    assert ref["total_nodes"] == r["metrics"]["nodes"] and ref["total_edges"] == r["metrics"]["edges"]
    drawn = client.get(ref["url"])
    assert drawn.status_code == 200 and drawn.headers["content-type"] == "application/json"
    drawing = drawn.json()
    assert drawing["id"] == ref["id"] and {k: drawing[k] for k in ("total_nodes", "total_edges", "thinned")} == \
        {k: ref[k] for k in ("total_nodes", "total_edges", "thinned")}
    assert len(drawing["nodes"]) == drawing["total_nodes"] and len(drawing["segments"]) == drawing["total_edges"]
    assert all(len(s) == 4 for s in drawing["segments"])
    assert_collision_free([s[:2] for s in drawing["segments"][:1]] + [drawing["segments"][0][2:]], SCENE.occupancy)
    assert r["cost_map"] == {"url": f"/api/results/{r['id']}/cost.png", "width": 64, "height": 64}


@pytest.mark.parametrize("text", ["Don't squeeze through tight gaps, and hurry.", "pick tight gaps, not broad ones"])
def test_the_reading_is_the_same_through_python_and_the_web_api(client: TestClient, text: str) -> None:
    from igprm.reading import read

    res = client.post("/api/plan", json={**GOOD, "instruction": text, "force": True})
    assert res.status_code == 200, res.text
    r = res.json()["results"][0]
    assert r["interpretation"]["reading"] == r["reading"] == json.loads(json.dumps(read(text).to_dict()))


def _west_east(clear: np.ndarray) -> tuple[list[float], list[float]]:
    """Pixel centres of the westmost and eastmost True cells of ``clear`` (bool (H, W)): a
    start and goal far apart in open space."""
    rows, cols = np.nonzero(clear)
    return ([float(cols.min()) + 0.5, float(rows[cols.argmin()]) + 0.5],
            [float(cols.max()) + 0.5, float(rows[cols.argmax()]) + 0.5])


def test_plan_on_a_bundled_building_map_with_the_indoor_model(client: TestClient) -> None:
    grid = load_map(bundled_map_path(CORRIDOR))
    clear = ndimage.distance_transform_edt(grid.free) > 4
    start, goal = _west_east(clear)
    res = client.post("/api/plan", json={"map": CORRIDOR, "start": start, "goal": goal, "model": "indoor",
                                         "instruction": "Drive the AGV slowly and avoid every step on the floor."})
    assert res.status_code == 200, res.text
    r = res.json()["results"][0]
    assert r["success"], r["message"]
    assert_collision_free(r["path"]["pixels"], grid.occupancy)
    assert r["interpretation"]["env"] == "indoor"
    assert r["working"]["down"] > 1  # resampled to the indoor model's scale


def test_a_building_map_plans_with_the_building_model_by_default_and_its_regions(client: TestClient) -> None:
    models = {m["name"]: m for m in client.get("/api/models").json()["models"]}
    assert models["building"]["reads"] == "fields" and models["building"]["intents"] == []
    assert "places" in models["building"]["examples"]
    grid = load_map(bundled_map_path("willow-full"))
    bundled = client.get("/api/maps/willow-full/regions").json()["region_sets"][0]
    rid, name = bundled["id"], bundled["names"][0]
    clear = ndimage.distance_transform_edt(grid.free) > 3
    start, goal = _west_east(clear)
    res = client.post("/api/plan", json={"map": "willow-full", "start": start, "goal": goal, "regions": rid,
                                         "instruction": f"keep to the wide corridors and stay out of the {name}"})
    assert res.status_code == 200, res.text
    body = res.json()
    r = body["results"][0]
    assert body["model"] == "building"
    assert r["reading"]["passage"] == "wide" and r["reading"]["avoid"] == [name]
    assert r["places"]["avoid"] == [name] and r["places"]["mode"] in ("impassable", "penalised")
    if r["success"] and r["places"]["mode"] == "impassable":
        assert r["places"]["entered"][name] is False
    again = client.post("/api/plan", json={"map": "willow-full", "start": start, "goal": goal, "regions": rid,
                                           "instruction": f"keep to the wide corridors and stay out of the {name}"})
    assert again.json()["results"][0]["cached"]  # the roadmap cache keys on the region-set id
    bare = client.post("/api/plan", json={"map": "willow-full", "start": start, "goal": goal,
                                          "instruction": "keep to the wide corridors"})
    assert not bare.json()["results"][0]["cached"] and bare.json()["results"][0]["places"] is None
    unknown = client.post("/api/plan", json={"map": "willow-full", "start": start, "goal": goal, "regions": rid,
                                             "instruction": "stay out of the ballroom"})
    assert unknown.status_code == 422 and unknown.json()["error"] == "invalid_regions"
    assert "ballroom" in unknown.json()["detail"]


def test_world_coordinates_give_the_same_path(client: TestClient) -> None:
    grid = Grid(SCENE.occupancy)
    body = {**GOOD, "coordinates": "world", "start": grid.pixel_to_world(SCENE.start).tolist(),
            "goal": grid.pixel_to_world(SCENE.goal).tolist()}
    world = client.post("/api/plan", json=body).json()["results"][0]
    pixels = client.post("/api/plan", json=GOOD).json()["results"][0]
    np.testing.assert_allclose(world["path"]["pixels"], pixels["path"]["pixels"], atol=1e-9)


def test_repeated_plan_reuses_the_cached_roadmap(client: TestClient) -> None:
    body = {**GOOD, "seed": 5}
    first = client.post("/api/plan", json=body).json()["results"][0]
    second = client.post("/api/plan", json=body).json()["results"][0]
    assert not first["cached"] and second["cached"]
    assert second["path"] == first["path"] and second["id"] != first["id"]
    other_seed = client.post("/api/plan", json={**body, "seed": 6}).json()["results"][0]
    assert not other_seed["cached"]


def test_compare_mode_returns_one_result_per_instruction(client: TestClient) -> None:
    texts = ["aim for wider paths", "squeeze through the narrowest gaps", "take the shortest route"]
    body = {k: v for k, v in GOOD.items() if k != "instruction"}
    res = client.post("/api/plan", json={**body, "instructions": texts})
    assert res.status_code == 200, res.text
    results = res.json()["results"]
    assert [r["instruction"] for r in results] == texts
    assert len({r["id"] for r in results}) == 3
    for r in results:
        assert r["interpretation"]["text"] == r["instruction"]
        if r["success"]:
            assert_collision_free(r["path"]["pixels"], SCENE.occupancy)
    costs = [png_array(client.get(r["cost_map"]["url"]).content) for r in results]
    assert not np.array_equal(costs[0], costs[1])  # different sentences, different cost maps


def test_no_path_is_a_result_not_an_error(client: TestClient) -> None:
    occ = room(closed=True)
    entry = client.post("/api/maps", files={"image": ("closed.png", png_bytes(occ))}).json()
    res = client.post("/api/plan", json={**GOOD, "map": entry["id"], "start": [3.5, 3.5], "goal": [36.5, 3.5]})
    assert res.status_code == 200, res.text
    r = res.json()["results"][0]
    assert not r["success"] and r["path"]["pixels"] == [] and "no path" in r["message"]
    assert r["downloads"]["path_yaml"] is None
    error_of(client.get(f"/api/results/{r['id']}/path.yaml"), 409, "no_path")
    assert client.get(f"/api/results/{r['id']}/nav2_mask.zip").status_code == 200


# --------------------------------------------------------------------------- downloads
def test_downloads_parse_back(client: TestClient, tmp_path: Path) -> None:
    r = client.post("/api/plan", json=GOOD).json()["results"][0]
    doc = yaml.safe_load(client.get(r["downloads"]["path_yaml"]).text)
    assert doc["header"]["frame_id"] == "map"
    xy = [[p["pose"]["position"]["x"], p["pose"]["position"]["y"]] for p in doc["poses"]]
    np.testing.assert_allclose(xy, r["path"]["world"], atol=1e-9)
    for pose in doc["poses"]:
        q = pose["pose"]["orientation"]
        assert q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0)
    as_json = client.get(r["downloads"]["path_json"]).json()
    assert as_json == doc

    res = client.get(r["downloads"]["nav2_mask_zip"])
    assert res.status_code == 200 and res.headers["content-type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(res.content)) as zf:
        assert sorted(zf.namelist()) == ["nav2_mask.pgm", "nav2_mask.yaml"]
        zf.extractall(tmp_path)
    mask_grid = load_map(tmp_path / "nav2_mask.yaml")
    np.testing.assert_array_equal(mask_grid.occupancy, SCENE.occupancy)
    cost = load_nav2_mask(tmp_path / "nav2_mask.yaml")
    overlay = png_array(client.get(r["downloads"]["cost_png"]).content)
    assert overlay.shape == (64, 64, 4)
    assert (overlay[SCENE.occupancy, 3] == 0).all() and (overlay[~SCENE.occupancy, 3] > 0).all()
    # darker (costlier) overlay where the mask says costlier
    free = ~SCENE.occupancy
    assert np.corrcoef(overlay[free, 3].astype(float), cost[free])[0, 1] > 0.95


def test_unknown_result_id_is_404(client: TestClient) -> None:
    for suffix in ("cost.png", "path.yaml", "path.json", "nav2_mask.zip"):
        error_of(client.get(f"/api/results/deadbeef/{suffix}"), 404, "unknown_result")


# --------------------------------------------------------------------------- bad input
NOT_PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 40
WALL_POINT = [float(np.argwhere(SCENE.occupancy)[0][1]) + 0.5, float(np.argwhere(SCENE.occupancy)[0][0]) + 0.5]


def _upload(files: dict[str, Any], data: dict[str, str] | None = None) -> tuple[str, str, dict[str, Any]]:
    return ("post", "/api/maps", {"files": files, **({"data": data} if data else {})})


BAD_REQUESTS: list[tuple[str, tuple[str, str, dict[str, Any]], int, str]] = [
    ("unknown map id", ("post", "/api/plan", {"json": {**GOOD, "map": "no-such-map"}}), 404, "unknown_map"),
    ("start off the map", ("post", "/api/plan", {"json": {**GOOD, "start": [-3.0, 5.0]}}), 422, "invalid_point"),
    ("goal off the map", ("post", "/api/plan", {"json": {**GOOD, "goal": [64.5, 10.0]}}), 422, "invalid_point"),
    ("start in a wall", ("post", "/api/plan", {"json": {**GOOD, "start": WALL_POINT}}), 422, "invalid_point"),
    ("empty instruction", ("post", "/api/plan", {"json": {**GOOD, "instruction": ""}}), 422, "invalid_instruction"),
    ("blank instruction", ("post", "/api/plan", {"json": {**GOOD, "instruction": " \n\t"}}), 422,
     "invalid_instruction"),
    ("empty compare list", ("post", "/api/plan", {"json": {**{k: v for k, v in GOOD.items() if k != "instruction"},
                                                          "instructions": []}}), 422, "invalid_instruction"),
    ("blank sentence in compare", ("post", "/api/plan", {"json": {**{k: v for k, v in GOOD.items()
                                                                     if k != "instruction"},
                                                                  "instructions": ["go wide", " "]}}), 422,
     "invalid_instruction"),
    ("instruction and instructions", ("post", "/api/plan", {"json": {**GOOD, "instructions": ["a b"]}}), 422,
     "invalid_instruction"),
    ("too many instructions", ("post", "/api/plan", {"json": {**{k: v for k, v in GOOD.items() if k != "instruction"},
                                                             "instructions": ["go wide"] * 7}}), 422,
     "invalid_instruction"),
    ("unknown model", ("post", "/api/plan", {"json": {**GOOD, "model": "gpt"}}), 422, "invalid_model"),
    ("zero nodes", ("post", "/api/plan", {"json": {**GOOD, "nodes": 0}}), 422, "invalid_parameter"),
    ("too many nodes", ("post", "/api/plan", {"json": {**GOOD, "nodes": 10**7}}), 422, "invalid_parameter"),
    ("negative seed", ("post", "/api/plan", {"json": {**GOOD, "seed": -1}}), 422, "invalid_request"),
    ("point not numbers", ("post", "/api/plan", {"json": {**GOOD, "start": ["a", 1]}}), 422, "invalid_request"),
    ("point with three numbers", ("post", "/api/plan", {"json": {**GOOD, "goal": [1, 2, 3]}}), 422,
     "invalid_request"),
    ("unknown field", ("post", "/api/plan", {"json": {**GOOD, "speed": 3}}), 422, "invalid_request"),
    ("unknown coordinates", ("post", "/api/plan", {"json": {**GOOD, "coordinates": "inches"}}), 422,
     "invalid_request"),
    ("malformed JSON", ("post", "/api/plan", {"content": b"{\"map\": ", "headers": {"content-type":
                                                                                    "application/json"}}), 422,
     "invalid_request"),
    ("not an image", _upload({"image": ("notes.png", b"hello, this is text", "image/png")}), 400, "invalid_map"),
    ("truncated PNG", _upload({"image": ("cut.png", NOT_PNG, "image/png")}), 400, "invalid_map"),
    ("empty image", _upload({"image": ("empty.png", b"", "image/png")}), 400, "invalid_map"),
    ("no image field", _upload({"picture": ("a.png", b"x", "image/png")}), 400, "invalid_map"),
    ("malformed YAML", _upload({"image": ("r.png", png_bytes(room()), "image/png"),
                                "yaml": ("r.yaml", b"image: [unclosed", "application/yaml")}), 400, "invalid_map"),
    ("YAML without resolution", _upload({"image": ("r.png", png_bytes(room()), "image/png"),
                                         "yaml": ("r.yaml", b"image: r.png\norigin: [0, 0, 0]\n")}), 400,
     "invalid_map"),
    ("YAML that is a list", _upload({"image": ("r.png", png_bytes(room()), "image/png"),
                                     "yaml": ("r.yaml", b"- 1\n- 2\n")}), 400, "invalid_map"),
    ("bad resolution", _upload({"image": ("r.png", png_bytes(room()), "image/png")}, {"resolution": "fast"}), 400,
     "invalid_map"),
    ("negative resolution", _upload({"image": ("r.png", png_bytes(room()), "image/png")}, {"resolution": "-1"}), 400,
     "invalid_map"),
    ("upload as JSON", ("post", "/api/maps", {"json": {"image": "abc"}}), 400, "invalid_map"),
    ("unknown map image", ("get", "/api/maps/nope/image", {}), 404, "unknown_map"),
    ("unknown route", ("get", "/api/nothing-here", {}), 404, "not_found"),
]


@pytest.mark.parametrize("case", BAD_REQUESTS, ids=[c[0] for c in BAD_REQUESTS])
def test_bad_input_gets_a_4xx_json_error_and_the_server_keeps_serving(client: TestClient, case: Any) -> None:
    _, (method, url, kwargs), status, code = case
    error_of(getattr(client, method)(url, **kwargs), status, code)
    good = client.post("/api/plan", json=GOOD)
    assert good.status_code == 200 and good.json()["results"][0]["success"]


def test_point_errors_name_the_nearest_free_point(client: TestClient) -> None:
    body = error_of(client.post("/api/plan", json={**GOOD, "start": WALL_POINT}), 422, "invalid_point")
    assert "obstacle" in body["detail"] and "nearest free point" in body["detail"]


@hsettings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.floats(-1e6, 1e6, allow_nan=False), y=st.floats(-1e6, 1e6, allow_nan=False))
def test_any_start_point_is_either_planned_or_refused_with_422(client: TestClient, x: float, y: float) -> None:
    res = client.post("/api/plan", json={**GOOD, "start": [x, y]})
    free = Grid(SCENE.occupancy).is_free(np.array([[x, y]]))[0]
    if res.status_code == 200:
        assert free
        assert res.json()["results"][0]["path"]["pixels"][0] == [x, y]
    else:
        error_of(res, 422, "invalid_point")


# --------------------------------------------------------------------------- limits
def test_upload_cap_refuses_big_bodies_with_413(tmp_path: Path) -> None:
    small = png_bytes(room(8, 8))
    big = png_bytes(np.random.default_rng(0).random((150, 150)) > 0.5)
    assert len(small) < 1500 < 2 * 1500 < len(big)
    with TestClient(create_app(Settings(max_upload_bytes=1500))) as c:
        body = error_of(c.post("/api/maps", files={"image": ("big.png", big, "image/png")}), 413, "too_large")
        assert "1,500 bytes" in body["detail"]

        def chunks() -> Any:  # no Content-Length: counted while streaming
            boundary = b"--b0undary\r\n"
            yield boundary + b'Content-Disposition: form-data; name="image"; filename="big.png"\r\n\r\n'
            for i in range(0, len(big), 256):
                yield big[i:i + 256]
            yield b"\r\n--b0undary--\r\n"

        res = c.post("/api/maps", content=chunks(), headers={"content-type": "multipart/form-data; boundary=b0undary"})
        error_of(res, 413, "too_large")
        assert c.post("/api/maps", files={"image": ("small.png", small, "image/png")}).status_code == 201
        error_of(c.post("/api/plan", content=b"{" + b" " * 2_000_000 + b"}",
                        headers={"content-type": "application/json"}), 413, "too_large")


def test_map_cap_refuses_big_maps_with_413() -> None:
    with TestClient(create_app(Settings(max_map_pixels=1000))) as c:
        body = error_of(c.post("/api/maps", files={"image": ("r.png", png_bytes(room(40, 40)), "image/png")}),
                        413, "too_large")
        assert "1,600 px" in body["detail"] and "1,000 px" in body["detail"]
        for w, h in ((200, 200), (40_000, 40_000)):  # refused from the header, never decoded
            error_of(c.post("/api/maps", files={"image": ("bomb.png", png_claiming(w, h), "image/png")}), 413,
                     "too_large")
        error_of(c.post("/api/plan", json=GOOD), 413, "too_large")  # synthetic-7 is 4,096 px
        error_of(c.get("/api/maps/synthetic-7/image"), 413, "too_large")
        ok = c.post("/api/maps", files={"image": ("r.png", png_bytes(room(30, 30)), "image/png")})
        assert ok.status_code == 201


@dataclass
class Gate:
    """Lets a test hold the fake planner until it says go."""

    entered: threading.Event
    release: threading.Event


def slow_engine(delay_s: float, gate: Gate | None = None) -> Any:
    class SlowEngine(PlanEngine):
        def prepare(self, *args: Any, **kwargs: Any) -> Any:
            if gate is not None:
                gate.entered.set()
                gate.release.wait(10)
            time.sleep(delay_s)
            return super().prepare(*args, **kwargs)

    return SlowEngine


def test_slow_plan_times_out_with_504_and_the_server_keeps_serving() -> None:
    app = create_app(Settings(timeout_s=0.3), engine_factory=slow_engine(1.5))
    with TestClient(app) as c:
        t = time.perf_counter()
        body = error_of(c.post("/api/plan", json=GOOD), 504, "timeout")
        assert time.perf_counter() - t < 1.2
        assert "0.3 s" in body["detail"]
        assert c.get("/api/health").status_code == 200
        assert c.get("/api/maps").status_code == 200


def test_planning_runs_off_the_event_loop() -> None:
    gate = Gate(threading.Event(), threading.Event())
    app = create_app(Settings(timeout_s=30), engine_factory=slow_engine(0.0, gate))
    with TestClient(app) as c:
        answers: list[int] = []
        worker = threading.Thread(target=lambda: answers.append(c.post("/api/plan", json=GOOD).status_code))
        worker.start()
        assert gate.entered.wait(10), "the plan request never reached the planner"
        t = time.perf_counter()
        assert c.get("/api/health").status_code == 200  # answered while the plan is held
        assert c.get("/api/maps/synthetic-7/image").status_code == 200
        assert time.perf_counter() - t < 2.0 and worker.is_alive()
        gate.release.set()
        worker.join(30)
        assert answers == [200]


def test_settings_refuse_nonsense() -> None:
    from igprm.errors import ParameterError

    for bad in ({"timeout_s": 0}, {"timeout_s": float("nan")}, {"max_upload_bytes": 0}, {"worker_threads": 1.5},
                {"max_map_pixels": True}):
        with pytest.raises(ParameterError):
            Settings(**bad)


# --------------------------------------------------------------------------- refusals
def test_refused_instruction_is_422_naming_the_clause_once_and_force_plans_anyway(client: TestClient) -> None:
    body = error_of(client.post("/api/plan", json={**GOOD, "instruction": "what is the weather in Paris"}), 422,
                    "instruction_refused")
    assert "nothing about the route" in body["detail"] and body["refusal"] == body["detail"]
    assert body["clauses"] == ["what is the weather in Paris"] and body["detail"].count("weather") == 1
    compare = {k: v for k, v in GOOD.items() if k != "instruction"}
    refused = error_of(client.post("/api/plan", json={**compare, "instructions": ["go wide", "weather today?"]}),
                       422, "instruction_refused")
    assert refused["index"] == 1
    unsupported = error_of(client.post("/api/plan", json={**GOOD, "instruction": "keep to the left side of the "
                                                                                 "corridor"}), 422,
                           "instruction_refused")
    assert "could not understand 'keep to the left side of the corridor'" in unsupported["detail"]
    forced = client.post("/api/plan", json={**GOOD, "instruction": "what is the weather in Paris", "force": True})
    assert forced.status_code == 200, forced.text
    r = forced.json()["results"][0]
    assert r["refusal"] is None and any("nothing about the route" in n and "forced" in n for n in r["notes"])
    assert r["reading"]["not_understood"] == ["what is the weather in Paris"]
    ok = client.post("/api/plan", json=GOOD).json()["results"][0]
    assert ok["refusal"] is None and ok["reading"]["passage"] == "wide" and ok["reading"]["not_understood"] == []


def test_the_verdict_is_the_same_for_every_model(client: TestClient) -> None:
    for model in ("synthetic", "building"):
        body = error_of(client.post("/api/plan", json={**GOOD, "model": model,
                                                      "instruction": "what a lovely day, shall we have tea?"}),
                        422, "instruction_refused")
        assert "nothing about the route" in body["detail"]


# --------------------------------------------------------------------------- building blocks
def test_lru_store_drops_the_least_recently_used() -> None:
    store: LRUStore[str, int] = LRUStore(2)
    store.put("a", 1)
    store.put("b", 2)
    assert store.get("a") == 1  # a is now the most recent
    store.put("c", 3)
    assert store.keys() == ["a", "c"] and store.get("b") is None


def test_build_cache_builds_once_for_concurrent_callers() -> None:
    cache: BuildCache[str, int] = BuildCache(4)
    calls: list[int] = []

    def build() -> int:
        calls.append(1)
        time.sleep(0.2)
        return 42

    out: list[tuple[int, bool]] = []
    threads = [threading.Thread(target=lambda: out.append(cache.get_or_build("k", build))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1 and sorted(out) == [(42, False), (42, True), (42, True), (42, True)]


def test_tiny_load_test_has_no_errors() -> None:
    from igprm.bench.serve import run_serve_benchmark

    result = run_serve_benchmark(requests=10, concurrency=2, nodes=150, in_process=True,
                                 instructions=("aim for wider paths", "take the shortest route"))
    assert result["errors"] == 0 and result["requests"] == 10, result["error_samples"]
    assert 0 < result["p50_ms"] <= result["p99_ms"] <= result["max_ms"]
    assert result["throughput_rps"] > 0
    assert result["drawings_fetched"] == 2 and 0 < result["answer_bytes"] < 20_000  # the drawings by reference


def test_max_speed_turns_a_speed_in_metres_per_second_into_a_zone(client: TestClient) -> None:
    text = "no faster than 0.3 m/s"
    body = error_of(client.post("/api/plan", json={**GOOD, "instruction": text}), 422, "instruction_refused")
    assert "--max-speed" in body["detail"]
    ok = client.post("/api/plan", json={**GOOD, "instruction": text, "max_speed": 0.6})
    assert ok.status_code == 200, ok.text
    assert ok.json()["results"][0]["reading"]["zones"] == [{"place": None, "pace": "careful", "speed": 50.0}]


# ------------------------------------------------------------------ speed mask (issue 23)
def test_speed_mask_download_for_a_careful_sentence(client: TestClient, tmp_path: Path) -> None:
    from igprm.dropin.constraints import CAREFUL_MARGIN_M, obstacle_distance_m
    from igprm.reading.fields import CAREFUL_ZONE_SPEED

    plain = client.post("/api/plan", json={**GOOD, "instruction": "take the shortest route"}).json()["results"][0]
    assert plain["downloads"]["speed_mask_zip"] is None
    assert plain["clearance_kept_m"] is None and plain["closest_m"] == {} and plain["constraints"] == []
    grid = load_map(bundled_map_path(CORRIDOR))   # 0.05 m/px: cells near walls exist
    d = obstacle_distance_m(grid.occupancy, grid.resolution)
    start, goal = _west_east(d > 0.5)
    res = client.post("/api/plan", json={"map": CORRIDOR, "start": start, "goal": goal, "model": "building",
                                         "instruction": "go carefully"})
    assert res.status_code == 200, res.text
    r = res.json()["results"][0]
    res = client.get(r["downloads"]["speed_mask_zip"])
    assert res.status_code == 200 and res.headers["content-type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(res.content)) as zf:
        assert sorted(zf.namelist()) == ["speed_mask.pgm", "speed_mask.yaml"]
        zf.extractall(tmp_path)
    limits = load_nav2_mask(tmp_path / "speed_mask.yaml", kind="speed")
    near = ~grid.occupancy & (d < CAREFUL_MARGIN_M)
    assert near.any() and (limits[near] == CAREFUL_ZONE_SPEED).all() and (limits[~near] == 0).all()
