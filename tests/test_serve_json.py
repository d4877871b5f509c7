"""The plan answer's bytes (PlanEngine.plan_json, the roadmap drawing's text spliced in) are
the JSON of PlanEngine.plan's dict, and the app sends them as JSON."""

from __future__ import annotations

import json
from typing import Any

import pytest

pytest.importorskip("fastapi")

from fastapi.testclient import TestClient  # noqa: E402

from igprm.serve import Settings, create_app  # noqa: E402
from igprm.serve.engine import PlanEngine, PlanQuery, Prepared, dumps  # noqa: E402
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
        from igprm.serve.engine import roadmap_json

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
    assert parsed["results"][0]["roadmap"] == as_dict["results"][0]["roadmap"]
    assert parsed["results"][0]["roadmap"]["total_edges"] > 0


def test_prepared_renders_its_drawing_once_as_compact_json() -> None:
    drawing = {"nodes": [[1.25, 2.5]], "segments": [[1.25, 2.5, 3.0, 4.0]], "total_nodes": 1, "total_edges": 1,
               "thinned": False}
    prepared = Prepared(object(), drawing)
    assert prepared.drawing_text == '{"nodes":[[1.25,2.5]],"segments":[[1.25,2.5,3.0,4.0]],"total_nodes":1,' \
                                    '"total_edges":1,"thinned":false}'
    assert json.loads(prepared.drawing_text) == drawing


def test_the_app_sends_the_plan_as_json() -> None:
    app = create_app(Settings(), engine_factory=PlainEngine)
    with TestClient(app) as client:
        res = client.post("/api/plan", json={"map": "synthetic-7", "start": [4.5, 59.5], "goal": [60.5, 3.5],
                                             "instruction": "aim for wider paths", "model": "synthetic",
                                             "nodes": 150})
        assert res.status_code == 200, res.text[:300]
        assert res.headers["content-type"] == "application/json"
        body = res.json()
        assert body["results"][0]["success"] and body["results"][0]["roadmap"]["total_nodes"] == 150
        assert isinstance(body["server_ms"], float)
