"""Regions on the web API: the bundled regions of a bundled map, uploads in every format
(checked against the map, errors naming the entry), drawing data, and the plan request's
``regions`` field."""

from __future__ import annotations

import dataclasses
import io
from typing import Any

import numpy as np
import pytest
import yaml
from fastapi.testclient import TestClient
from PIL import Image

from igprm.mapio import bundled_map_path, load_map
from igprm.regions import bundled_regions_path, load_regions
from igprm.serve import Settings, create_app
from igprm.serve.engine import PlanQuery

from fakes import TEST_TIMEOUT_S

MAP = "willow-full"
ROOM = [[2.0, 3.0], [6.0, 3.0], [6.0, 7.0], [2.0, 7.0]]


@pytest.fixture(scope="module")
def client() -> TestClient:
    with TestClient(create_app(Settings(timeout_s=TEST_TIMEOUT_S))) as c:
        yield c


def error_of(res: Any, status: int, code: str) -> dict[str, Any]:
    assert res.status_code == status, res.text
    body = res.json()
    assert body["error"] == code, body
    assert isinstance(body["detail"], str) and body["detail"].strip()
    return body


def upload(client: TestClient, map_id: str, files: list[tuple[str, bytes]]) -> Any:
    return client.post(f"/api/maps/{map_id}/regions", files=[("file", (n, data)) for n, data in files])


def yaml_bytes(doc: object) -> bytes:
    return yaml.safe_dump(doc).encode()


def test_bundled_regions_listed_and_drawn(client: TestClient) -> None:
    res = client.get(f"/api/maps/{MAP}/regions")
    assert res.status_code == 200, res.text
    sets = res.json()["region_sets"]
    assert [s["id"] for s in sets] == [f"bundled-{MAP}"]
    found = sets[0]
    grid = load_map(bundled_map_path(MAP))
    regions = load_regions(bundled_regions_path(MAP), grid)
    assert found["names"] == list(regions.names) and found["source"] == "bundled"
    masks = regions.masks(grid)
    for drawn in found["regions"]:
        mask = masks[drawn["name"]]
        assert drawn["cells"] == int(mask.sum())
        x, y = drawn["label"]
        assert mask[int(y), int(x)], f"label of {drawn['name']} lies outside it"
        ring = np.array(drawn["parts"][0][0])
        assert ring.shape[1] == 2 and np.all(ring >= -0.5) and np.all(ring <= [grid.width + 0.5, grid.height + 0.5])
    assert client.get(f"/api/regions/bundled-{MAP}").json() == found


def test_maps_without_regions_and_unknown_ids(client: TestClient) -> None:
    assert client.get("/api/maps/synthetic-7/regions").json()["region_sets"] == []
    error_of(client.get("/api/maps/nowhere/regions"), 404, "unknown_map")
    error_of(client.get("/api/regions/upload-0000"), 404, "unknown_regions")
    error_of(client.get("/api/regions/bundled-synthetic-7"), 404, "unknown_regions")


def test_upload_yaml_and_geojson(client: TestClient) -> None:
    doc = {"regions": [{"name": "dock", "aliases": ["bay"], "polygon": ROOM}]}
    res = upload(client, MAP, [("rooms.yaml", yaml_bytes(doc))])
    assert res.status_code == 201, res.text
    body = res.json()
    assert body["id"].startswith("upload-") and body["names"] == ["dock"] and body["map"] == MAP
    assert body["regions"][0]["cells"] == 40 * 40  # 4 x 4 m at 0.1 m/px
    again = upload(client, MAP, [("rooms.yaml", yaml_bytes(doc))]).json()
    assert again["id"] == body["id"]
    listed = client.get(f"/api/maps/{MAP}/regions").json()["region_sets"]
    assert body["id"] in [s["id"] for s in listed]
    geo = client.get(f"/api/regions/{body['id']}/regions.geojson")
    assert geo.status_code == 200
    res2 = upload(client, MAP, [("rooms.geojson", geo.content)])
    assert res2.status_code == 201, res2.text
    assert res2.json()["names"] == ["dock"] and res2.json()["regions"][0]["cells"] == 1600


def test_upload_label_image_with_its_table(client: TestClient) -> None:
    grid = load_map(bundled_map_path(MAP))
    labels = np.zeros(grid.shape, dtype=np.uint8)
    labels[100:140, 50:90] = 1
    labels[300:320, 200:260] = 2
    png = io.BytesIO()
    Image.fromarray(labels).save(png, format="PNG")
    table = yaml_bytes({"image": "whatever.png", "labels": {1: "north room", 2: {"name": "bay", "aliases": ["dock"]}}})
    res = upload(client, MAP, [("rooms.png", png.getvalue()), ("rooms.labels.yaml", table)])
    assert res.status_code == 201, res.text
    drawn = {r["name"]: r for r in res.json()["regions"]}
    assert drawn["north room"]["cells"] == 1600 and drawn["bay"]["cells"] == 1200
    small = io.BytesIO()
    Image.fromarray(labels[:100]).save(small, format="PNG")
    body = error_of(upload(client, MAP, [("rooms.png", small.getvalue()), ("rooms.labels.yaml", table)]),
                    400, "invalid_regions")
    assert "must be the map's size" in body["detail"] and "/tmp" not in body["detail"]


def test_upload_keepout_mask_with_names(client: TestClient) -> None:
    grid = load_map(bundled_map_path(MAP))
    pixels = np.full(grid.shape, 254, dtype=np.uint8)
    pixels[200:230, 100:140] = 0
    pgm = io.BytesIO()
    Image.fromarray(pixels).save(pgm, format="PPM")
    meta = {"image": "keepout.pgm", "mode": "trinary", "resolution": 0.1, "origin": [0.0, 0.0, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    res = upload(client, MAP, [("keepout.pgm", pgm.getvalue()), ("keepout.yaml", yaml_bytes(meta)),
                               ("keepout.names.yaml", yaml_bytes({"names": {1: "wet floor"}}))])
    assert res.status_code == 201, res.text
    assert res.json()["names"] == ["wet floor"] and res.json()["regions"][0]["cells"] == 1200


@pytest.mark.parametrize("files, match", [
    ([("rooms.yaml", b"regions: [ {name: a\n")], "malformed YAML"),
    ([("rooms.yaml", b"regions: []\n")], "defines no regions"),
    ([("rooms.yaml", yaml_bytes({"regions": [{"name": "a", "polygon": ROOM}, {"name": "A", "polygon": ROOM}]}))],
     "already used by region 'a'"),
    ([("rooms.yaml", yaml_bytes({"regions": [{"name": "far", "polygon": [[100, 100], [110, 100], [110, 110]]}]}))],
     "region 'far': point 0 .* lies outside the map"),
    ([("rooms.yaml", yaml_bytes({"regions": [{"name": "x", "polygon": [[2, 3], [6, 7], [6, 3], [2, 7]]}]}))],
     "intersects itself"),
    ([("rooms.geojson", b"{")], "malformed GeoJSON"),
    ([("rooms.txt", b"kitchen")], "unknown regions file type"),
    ([], "file field"),
])
def test_bad_uploads_are_refused_naming_the_problem(client: TestClient, files: list, match: str) -> None:
    body = error_of(upload(client, MAP, files) if files else client.post(f"/api/maps/{MAP}/regions",
                                                                         data={"x": "1"}), 400, "invalid_regions")
    import re

    assert re.search(match, body["detail"]), body["detail"]
    assert "igprm-regions-" not in body["detail"]


def test_plan_request_checks_its_regions(client: TestClient) -> None:
    base = {"map": MAP, "start": [100.5, 300.5], "goal": [400.5, 300.5], "instruction": "stay out of the lobby",
            "model": "synthetic"}
    error_of(client.post("/api/plan", json={**base, "regions": "upload-ffff"}), 404, "unknown_regions")
    error_of(client.post("/api/plan", json={**base, "map": "synthetic-7", "regions": f"bundled-{MAP}"}),
             422, "invalid_regions")
    # a start in the unknown corner: once the engine takes regions it refuses the point, fast
    res = client.post("/api/plan", json={**base, "start": [0.5, 0.5], "regions": f"bundled-{MAP}"})
    if "regions" not in {f.name for f in dataclasses.fields(PlanQuery)}:
        error_of(res, 501, "regions_unsupported")
    else:
        error_of(res, 422, "invalid_point")


def test_page_has_the_regions_controls(client: TestClient) -> None:
    page = client.get("/").text
    for element in ('id="regions-select"', 'id="regions-upload"', 'id="show-regions"', 'id="regions-list"'):
        assert element in page
    script = client.get("/static/app.js").text
    assert "body.regions" in script and "insertPlace" in script
