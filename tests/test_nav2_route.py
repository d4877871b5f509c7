"""The roadmap as a Nav2 Route Server graph: the cost spanner (property tests on small
graphs), the export (directed features, ids, costs, classes, avoided and via places), the
loader's refusals one by one, the round trip, and the commands that write and check it."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from igprm import Grid, ParameterError, RouteGraphError, load_map, load_route_graph
from igprm.cli import main
from igprm.dropin import build_map_roadmap
from igprm.integrations import nav2_route
from igprm.integrations.nav2_route import MAX_ID, check_route_graph, export_route_graph, route_graph
from igprm.planning.spanner import cost_spanner, dominated_edges, symmetric_graph

from fakes import two_rooms_with_places


# ------------------------------------------------------------------ the spanner
@st.composite
def graphs(draw):
    n = draw(st.integers(2, 14))
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=len(pairs), unique=True))
    weights = draw(st.lists(st.floats(0.01, 10.0), min_size=len(chosen), max_size=len(chosen)))
    return n, np.array(chosen, dtype=np.intp), np.array(weights)


@settings(max_examples=150, deadline=None)
@given(graphs(), st.sampled_from([1.0, 1.05, 1.5, 3.0]), st.integers(1, 5))
def test_spanner_keeps_every_pair_within_the_stretch(graph, stretch, batches):
    n, edges, weights = graph
    keep = cost_spanner(n, edges, weights, stretch, batches=batches)
    full = dijkstra(symmetric_graph(n, edges, weights), directed=True)
    thin = dijkstra(symmetric_graph(n, edges[keep], weights[keep]), directed=True)
    assert np.array_equal(np.isfinite(full), np.isfinite(thin))  # the same pairs stay joined
    joined = np.isfinite(full) & (full > 0)
    assert (thin[joined] <= stretch * full[joined] * (1 + 1e-12)).all()


@settings(max_examples=100, deadline=None)
@given(graphs())
def test_removing_dominated_edges_keeps_every_cheapest_cost(graph):
    n, edges, weights = graph
    dom = dominated_edges(n, edges, weights)
    full = dijkstra(symmetric_graph(n, edges, weights), directed=True)
    thin = dijkstra(symmetric_graph(n, edges[~dom], weights[~dom]), directed=True)
    assert np.allclose(full, thin, rtol=1e-12)


def test_spanner_thins_a_dense_grid_graph_and_refuses_bad_input():
    rng = np.random.default_rng(0)
    pts = rng.random((200, 2)) * 10
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    i, j = np.nonzero(np.triu(d < 2.5, 1))
    edges, weights = np.stack([i, j], 1), d[i, j]
    keep = cost_spanner(200, edges, weights, 1.05)
    assert keep.sum() < 0.5 * len(edges)
    with pytest.raises(ParameterError):
        cost_spanner(200, edges, weights, 0.9)
    with pytest.raises(ParameterError):
        cost_spanner(200, edges, np.zeros(len(edges)), 1.05)


# ------------------------------------------------------------------ a small prepared map
@pytest.fixture(scope="module")
def places_file(tmp_path_factory) -> tuple[Path, Path]:
    _, m, rooms = two_rooms_with_places(tmp_path_factory.mktemp("route"))
    return m, rooms


def _map(places_file) -> Grid:
    return load_map(places_file[0])


@pytest.fixture(scope="module")
def prepared(places_file):
    m, rooms = places_file
    return build_map_roadmap(m, "stay out of the kitchen and go through the lab", regions=rooms,
                             cost_source="expert", nodes=400, seed=0)


@pytest.fixture(scope="module")
def exported(prepared, tmp_path_factory):
    out = tmp_path_factory.mktemp("graph") / "graph.geojson"
    report = export_route_graph(prepared, out)
    return out, report, json.loads(out.read_text())


def test_every_roadmap_edge_becomes_two_directed_features_with_one_cost(exported):
    _, report, doc = exported
    nodes = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
    edges = [f for f in doc["features"] if f["geometry"]["type"] == "LineString"]
    assert len(nodes) == report.nodes and len(edges) == report.edges
    by_pair = {(e["properties"]["startid"], e["properties"]["endid"]): e["properties"] for e in edges}
    assert len(by_pair) == len(edges)
    for (a, b), props in by_pair.items():
        back = by_pair[(b, a)]
        assert back["cost"] == props["cost"] > 0 and props["overridable"] is False and back["id"] != props["id"]
    ids = [f["properties"]["id"] for f in doc["features"]]
    assert len(set(ids)) == len(ids) and max(ids) == report.max_id <= MAX_ID
    assert all(isinstance(i, int) and i >= 0 for i in ids)
    xy = {f["properties"]["id"]: f["geometry"]["coordinates"] for f in nodes}
    for e in edges[:50]:  # the geometry joins the two nodes it names
        p = e["properties"]
        assert e["geometry"]["coordinates"] == [xy[p["startid"]], xy[p["endid"]]]
    assert all(f["properties"]["frame"] == "map" for f in nodes)


def test_costs_are_the_roadmap_edge_costs_in_metres(prepared, exported):
    _, _, doc = exported
    rm = prepared.roadmap
    res = prepared.working.resolution
    costs = {round(c * res, 12) for c in rm.weights}
    edges = [f["properties"] for f in doc["features"] if f["geometry"]["type"] == "LineString"]
    assert all(round(e["cost"], 12) in costs for e in edges)


def test_avoided_places_stay_out_and_the_via_place_keeps_a_node(prepared, exported):
    _, report, doc = exported
    classes = [f["properties"].get("metadata", {}).get("class") for f in doc["features"]]
    assert "kitchen" not in classes and "lab" in classes
    assert "lab" in report.via_nodes
    node = next(f for f in doc["features"] if f["properties"]["id"] == report.via_nodes["lab"])
    assert node["properties"]["metadata"]["class"] == "lab"
    grid = prepared.loaded_grid
    kitchen = prepared.places.masks["kitchen"]
    px = grid.world_to_pixel(np.array([f["geometry"]["coordinates"] for f in doc["features"]
                                       if f["geometry"]["type"] == "Point"]))
    assert not kitchen[px[:, 1].astype(int), px[:, 0].astype(int)].any()


def test_loaded_graph_dijkstra_equals_the_exporters_and_stays_within_the_stretch(exported):
    path, report, _ = exported
    graph = load_route_graph(path)
    sample = report.sample
    assert len(sample) == nav2_route.DEFAULT_PAIRS
    got = graph.costs_between([p["from"] for p in sample], [p["to"] for p in sample])
    assert np.allclose(got, [p["cost"] for p in sample], rtol=1e-12, atol=0)
    ratio = got / np.array([p["roadmap_cost"] for p in sample])
    assert (ratio >= 1 - 1e-9).all() and (ratio <= report.stretch + 1e-9).all()
    assert report.stretch_max == pytest.approx(ratio.max())
    assert report.export_ms > 0 and report.nodes < report.roadmap_nodes + 1
    assert check_route_graph(path).pairs == len(sample)


def test_every_pair_of_the_exported_graph_stays_within_the_stretch(prepared, exported):
    """All pairs, not only the sampled ones: graph nodes are roadmap nodes (matched by
    position), and each pair's graph cost is within 1.05 of its roadmap cost."""
    path, report, _ = exported
    graph = load_route_graph(path)
    rm = prepared.roadmap
    world = prepared.loaded_grid.pixel_to_world(prepared.resampling.to_original(rm.points))
    index = {tuple(np.round(p, 4)): i for i, p in enumerate(world)}
    old = np.array([index[tuple(np.round(p, 4))] for p in graph.xy])
    on_graph = dijkstra(graph.matrix(), directed=True)
    res = prepared.working.resolution
    on_roadmap = dijkstra(symmetric_graph(rm.n_nodes, rm.edges, rm.weights * res), directed=True)[np.ix_(old, old)]
    joined = np.isfinite(on_graph) & (on_roadmap > 0)
    assert np.isfinite(on_graph).sum() > 0.9 * on_graph.size
    ratio = on_graph[joined] / on_roadmap[joined]
    assert ratio.min() >= 1 - 1e-9 and ratio.max() <= report.stretch + 1e-9


def test_report_line_and_id_limit(prepared, monkeypatch):
    _, report = route_graph(prepared)
    assert "stretch <= 1.05" in report.line() and f"{report.nodes:,} nodes" in report.line()
    monkeypatch.setattr(nav2_route, "MAX_ID", 100)
    with pytest.raises(ParameterError, match="Nav2 takes ids up to 100"):
        route_graph(prepared)


def test_a_plain_prm_roadmap_exports_lengths_and_keeps_its_dead_ends(places_file):
    prm = build_map_roadmap(places_file[0], planner="prm", nodes=200, seed=1)
    graph, report = route_graph(prm)
    assert report.dead_ends == 0 and report.stretch_max <= 1.05
    d = graph.xy[graph.end] - graph.xy[graph.start]
    assert np.allclose(graph.cost, np.hypot(d[:, 0], d[:, 1]), atol=1e-3)  # metres of length


def test_export_refuses_a_planner_without_roadmap_and_a_bad_file_name(places_file, prepared, tmp_path):
    astar = build_map_roadmap(places_file[0], cost=np.zeros(_map(places_file).shape), planner="astar")
    with pytest.raises(ParameterError, match="no roadmap"):
        route_graph(astar)
    with pytest.raises(ParameterError, match=".geojson"):
        export_route_graph(prepared, tmp_path / "g.yaml")


# ------------------------------------------------------------------ the loader's refusals
def _doc() -> dict:
    node = lambda i, x: {"type": "Feature", "properties": {"id": i, "frame": "map"},  # noqa: E731
                         "geometry": {"type": "Point", "coordinates": [x, 0.0]}}
    edge = lambda i, a, b: {"type": "Feature", "properties": {"id": i, "startid": a, "endid": b, "cost": 1.5,  # noqa: E731
                                                              "overridable": False},
                            "geometry": {"type": "MultiLineString", "coordinates": [[[a, 0.0], [b, 0.0]]]}}
    return {"type": "FeatureCollection", "features": [node(0, 0.0), node(1, 1.0), edge(2, 0, 1), edge(3, 1, 0)]}


def _write(tmp_path: Path, doc, name: str = "g.geojson") -> Path:
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def _edit(change):
    doc = _doc()
    change(doc)
    return doc


REFUSALS = {
    "no nodes": (lambda d: d.update(features=d["features"][2:]), "0 nodes"),
    "no edges": (lambda d: d.update(features=d["features"][:2]), "0 edges"),
    "missing id": (lambda d: d["features"][1]["properties"].pop("id"), "has no 'id'"),
    "missing startid": (lambda d: d["features"][2]["properties"].pop("startid"), "has no 'startid'"),
    "edge to a missing node": (lambda d: d["features"][2]["properties"].update(endid=7), "endid 7 is not a node"),
    "edge to an edge": (lambda d: d["features"][2]["properties"].update(endid=3), "it is an edge"),
    "duplicate id": (lambda d: d["features"][3]["properties"].update(id=0), "used twice"),
    "id over uint16": (lambda d: d["features"][3]["properties"].update(id=65536), "over 65,535"),
    "negative id": (lambda d: d["features"][3]["properties"].update(id=-2), "negative"),
    "float id": (lambda d: d["features"][3]["properties"].update(id=3.5), "unsigned integer"),
    "NaN coordinate": (lambda d: d["features"][0]["geometry"].update(coordinates=[float("nan"), 0.0]), "finite"),
    "short coordinate": (lambda d: d["features"][0]["geometry"].update(coordinates=[1.0]), "finite"),
    "string cost": (lambda d: d["features"][2]["properties"].update(cost="1"), "finite number"),
    "negative cost": (lambda d: d["features"][3]["properties"].update(cost=-1.0, overridable=True), "negative"),
    "zero fixed cost": (lambda d: d["features"][2]["properties"].update(cost=0.0), "no positive cost"),
    "bad overridable": (lambda d: d["features"][2]["properties"].update(overridable="no"), "true or false"),
    "metadata not an object": (lambda d: d["features"][2]["properties"].update(metadata=[1]), "object"),
    "class not a string": (lambda d: d["features"][2]["properties"].update(metadata={"class": 3}), "string"),
    "no geometry": (lambda d: d["features"][0].pop("geometry"), "no geometry"),
    "no features": (lambda d: d.pop("features"), "'features'"),
}


@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_loader_refuses_with_one_line(tmp_path, case):
    change, words = REFUSALS[case]
    path = _write(tmp_path, _edit(change))
    with pytest.raises(RouteGraphError) as info:
        load_route_graph(path)
    message = str(info.value)
    assert words in message and "\n" not in message and str(path) in message


def test_loader_refuses_unreadable_files(tmp_path):
    for text, words in (("{", "not valid JSON"), ("[1, 2]", "not a GeoJSON object"), ("[" * 100_000, "JSON")):
        with pytest.raises(RouteGraphError, match=words):
            load_route_graph(_write(tmp_path, text))
    with pytest.raises(RouteGraphError, match="not found"):
        load_route_graph(tmp_path / "missing.geojson")


def test_loader_reads_a_nav2_style_graph(tmp_path):
    doc = _doc()
    doc["features"][3]["properties"] = {"id": 3, "startid": 1, "endid": 0, "metadata": {"class": "aisle"}}
    doc["features"].append({"type": "Feature", "properties": {"name": "outline"},
                            "geometry": {"type": "Polygon", "coordinates": []}})  # skipped, as Nav2 does
    graph = load_route_graph(_write(tmp_path, doc))
    assert graph.n_nodes == 2 and graph.n_edges == 2 and graph.edge_class == (None, "aisle")
    assert graph.overridable.tolist() == [False, True]
    assert graph.traversal_costs().tolist() == [1.5, 1.0]  # no cost: the DistanceScorer's length
    assert graph.costs_between([0, 1], [1, 0]).tolist() == [1.5, 1.0]


def test_check_refuses_a_file_whose_recorded_pairs_no_longer_hold(exported, tmp_path):
    path, report, doc = exported
    bad = copy.deepcopy(doc)
    bad["igprm"]["pairs"][0]["cost"] *= 1.5
    with pytest.raises(RouteGraphError, match="recorded pair"):
        check_route_graph(_write(tmp_path, bad))


# ------------------------------------------------------------------ the commands
def test_roadmap_export_and_route_check_commands(places_file, prepared, tmp_path, capsys):
    from igprm.dropin.storage import save_map_roadmap

    m, rooms = places_file
    npz = save_map_roadmap(prepared, tmp_path / "r.npz")
    out = tmp_path / "g.geojson"
    code = main(["roadmap", "export", str(npz), "--format", "nav2-route", "--out", str(out), "--regions", str(rooms),
                 "--map", str(m)])
    line = capsys.readouterr().out.strip()
    assert code == 0 and line.startswith(f"wrote {out}") and len(line.splitlines()) == 1
    assert main(["route", "check", str(out)]) == 0
    line = capsys.readouterr().out.strip()
    assert "a valid Nav2 route graph" in line and "recorded pair costs re-checked" in line
    assert main(["route", "check", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["valid"] is True
    bad = _write(tmp_path, _edit(REFUSALS["duplicate id"][0]), "bad.geojson")
    assert main(["route", "check", str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "used twice" in err


def test_plan_writes_a_route_graph(places_file, tmp_path, capsys):
    m, rooms = places_file
    grid = _map(places_file)
    s, g = grid.pixel_to_world(np.array([[10.5, 30.5], [80.5, 30.5]]))
    out = tmp_path / "g.geojson"
    code = main(["plan", "--map", str(m), "--regions", str(rooms), "--instruction", "stay out of the kitchen",
                 "--cost-source", "expert", "--nodes", "300", "--start", f"{s[0]},{s[1]}", "--goal", f"{g[0]},{g[1]}",
                 "--route-graph", str(out)])
    line = capsys.readouterr().out.strip()
    assert code == 0 and str(out) in line and "route graph" in line
    assert load_route_graph(out).n_nodes > 10


def test_the_commands_defaults_match_the_module():
    from igprm.commands import roadmap

    assert roadmap.DEFAULT_STRETCH == nav2_route.DEFAULT_STRETCH
    assert roadmap.DEFAULT_DEAD_END_COST == nav2_route.DEFAULT_DEAD_END_COST
