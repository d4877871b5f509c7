"""The plan answer's bytes (PlanEngine.plan_json) are the JSON of PlanEngine.plan's dict, and
the app sends them as JSON; each result names its roadmap's drawing, which
``GET /api/roadmaps/{id}/drawing`` serves with caching headers (the same drawing as
:func:`roadmap_json` of the roadmap; 304 on a matching ``If-None-Match``; 404 naming an
unknown id)."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import pytest

pytest.importorskip("fastapi")

from fastapi.testclient import TestClient  # noqa: E402

from igprm.serve import Settings, create_app  # noqa: E402
from igprm.serve.engine import PlanEngine, PlanQuery, Prepared, dumps, roadmap_json  # noqa: E402
from igprm.serve.maps import MapStore  # noqa: E402
from igprm.serve.results import ResultStore  # noqa: E402

#: Keys that differ between two answers to the same request (result ids, their download
#: URLs, timings, the cache flag).
VARYING = {"id", "server_ms", "timings", "downloads", "cost_map", "cached"}


def _strip(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in VARYING}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


class PlainEngine(PlanEngine):
    """The real engine on plain PRM roadmaps (no model files needed)."""

    def prepare(self, entry: Any, text: str, model_name: str, nodes: int | None, seed: int,
                force: bool, *args: Any, **kwargs: Any) -> tuple[Prepared, bool, float]:
        from igprm.dropin import build_map_roadmap

        def build() -> Prepared:
            roadmap = build_map_roadmap(entry.grid(), planner="prm", nodes=nodes or 200, seed=seed)
            return Prepared(roadmap, roadmap_json(roadmap, self.settings.max_draw_edges))

        prepared, hit = self.roadmaps.get_or_build((entry.id, nodes, seed), build)
        return prepared, hit, 0.0


@pytest.fixture(scope="module")
def engine() -> PlainEngine:
    s = Settings()
    return PlainEngine(s, MapStore(s.max_map_pixels, 4), ResultStore(s.result_cache))


@pytest.mark.parametrize("texts", [("aim for wider paths",), ("aim for wider paths", "take the shortest route")])
def test_plan_json_is_the_json_of_plan(engine: PlainEngine, texts: tuple[str, ...]) -> None:
    query = PlanQuery("synthetic-7", (4.5, 59.5), (60.5, 3.5), texts, nodes=150, model="synthetic")
    as_dict = engine.plan(query)
    as_bytes = engine.plan_json(query)
    parsed = json.loads(as_bytes.decode("utf-8"))
    assert list(parsed) == list(as_dict)                      # the same keys in the same order
    assert [list(r) for r in parsed["results"]] == [list(r) for r in as_dict["results"]]
    assert _strip(parsed) == _strip(json.loads(dumps(as_dict)))
    ref = parsed["results"][0]["roadmap"]
    assert ref == as_dict["results"][0]["roadmap"] and ref["total_edges"] > 0
    assert ref["url"] == f"/api/roadmaps/{ref['id']}/drawing"


def test_a_drawing_id_names_the_drawing_of_its_roadmap(engine: PlainEngine) -> None:
    query = PlanQuery("synthetic-7", (4.5, 59.5), (60.5, 3.5), ("aim for wider paths",), nodes=150,
                      model="synthetic")
    ref = engine.plan(query)["results"][0]["roadmap"]
    prepared = engine.roadmaps.store.get(("synthetic-7", 150, 0))
    assert prepared is not None and ref == prepared.reference
    assert json.loads(engine.drawing(ref["id"])) == {"id": ref["id"], **roadmap_json(prepared.roadmap, 6000)}
    other = dataclasses.replace(query, seed=1)                # another roadmap, another drawing
    assert engine.plan(other)["results"][0]["roadmap"]["id"] != ref["id"]


def test_prepared_renders_its_drawing_once_as_compact_json() -> None:
    drawing = {"nodes": [[1.25, 2.5]], "segments": [[1.25, 2.5, 3.0, 4.0]], "total_nodes": 1, "total_edges": 1,
               "thinned": False}
    prepared = Prepared(object(), drawing)
    ident = prepared.drawing_id
    assert ident.startswith("rm-") and ident == Prepared(object(), dict(drawing)).drawing_id   # by content
    assert prepared.drawing_text.decode() == '{"id":"' + ident + '","nodes":[[1.25,2.5]],' \
        '"segments":[[1.25,2.5,3.0,4.0]],"total_nodes":1,"total_edges":1,"thinned":false}'
    assert json.loads(prepared.drawing_text) == {"id": ident, **drawing}
    assert prepared.reference == {"id": ident, "url": f"/api/roadmaps/{ident}/drawing", "total_nodes": 1,
                                  "total_edges": 1, "thinned": False}
    assert Prepared(object(), {**drawing, "nodes": [[1.25, 2.75]]}).drawing_id != ident


def test_the_app_sends_the_plan_as_json_and_the_drawing_once_cacheable() -> None:
    app = create_app(Settings(), engine_factory=PlainEngine)
    with TestClient(app) as client:
        res = client.post("/api/plan", json={"map": "synthetic-7", "start": [4.5, 59.5], "goal": [60.5, 3.5],
                                             "instruction": "aim for wider paths", "model": "synthetic",
                                             "nodes": 150})
        assert res.status_code == 200, res.text[:300]
        assert res.headers["content-type"] == "application/json"
        body = res.json()
        ref = body["results"][0]["roadmap"]
        assert body["results"][0]["success"] and ref["total_nodes"] == 150
        assert isinstance(body["server_ms"], float)
        assert len(res.content) < 20_000                      # the drawing is not in the answer

        drawn = client.get(ref["url"])
        assert drawn.status_code == 200 and drawn.headers["content-type"] == "application/json"
        assert drawn.content == app.state.engine.drawing(ref["id"])
        assert drawn.headers["etag"] == f'"{ref["id"]}"'
        assert drawn.headers["cache-control"] == "public, max-age=31536000, immutable"
        drawing = drawn.json()
        assert len(drawing["nodes"]) == 150 and len(drawing["segments"]) == ref["total_edges"]

        for tag in (f'"{ref["id"]}"', f'W/"{ref["id"]}"', f'"rm-other", "{ref["id"]}"', "*"):
            again = client.get(ref["url"], headers={"If-None-Match": tag})
            assert again.status_code == 304 and again.content == b"", tag
            assert again.headers["etag"] == f'"{ref["id"]}"'
        assert client.get(ref["url"], headers={"If-None-Match": '"rm-other"'}).status_code == 200

        missing = client.get("/api/roadmaps/rm-0123456789abcdef0123/drawing")
        assert missing.status_code == 404
        err = missing.json()
        assert err["error"] == "unknown_roadmap" and "rm-0123456789abcdef0123" in err["detail"]
