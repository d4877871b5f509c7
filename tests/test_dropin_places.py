"""Named places in the drop-in planner: avoid and via on a fixture with two corridors."""

from __future__ import annotations

import numpy as np
import pytest

from igprm import Grid
from igprm.dropin import build_map_roadmap, plan_on_map
from igprm.costs.places import PlaceRequest, place_request
from igprm.dropin.places import order_via, via_point, visits
from igprm.errors import RegionError
from igprm.reading.reader import read
from igprm.regions import regions_from_masks

RES = 0.1


def two_corridors() -> tuple[Grid, dict[str, np.ndarray]]:
    """60 x 40 px: a wall block in the middle leaves a north and a south corridor between
    a west and an east hall; the north corridor is the "kitchen", the south one the "lobby"."""
    occ = np.zeros((40, 60), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[8:32, 20:40] = True        # the block between the corridors
    grid = Grid(occ, RES, (0.0, 0.0, 0.0))
    kitchen = np.zeros_like(occ)
    kitchen[1:8, 22:38] = True
    lobby = np.zeros_like(occ)
    lobby[32:39, 22:38] = True
    return grid, {"kitchen": kitchen, "lobby": lobby}


@pytest.fixture(scope="module")
def fixture():
    grid, masks = two_corridors()
    return grid, masks, regions_from_masks(masks, grid, aliases={"lobby": ["entrance hall"]})


# west hall -> east hall, slightly north of the middle: the north corridor is shorter
START, GOAL = (5.0, 17.0), (55.0, 17.0)


def _plan(fixture, text, **kw):
    grid, _, regions = fixture
    return plan_on_map(grid, START, GOAL, text, regions=regions, pixels=True, planner="astar",
                       cost_source="expert", **kw)


def test_shortest_route_takes_the_north_corridor(fixture):
    grid, masks, _ = fixture
    r = plan_on_map(grid, START, GOAL, "take the shortest route", pixels=True, planner="astar",
                    cost_source="expert")
    assert r.success and visits(r.path_pixels, masks)["kitchen"]


def test_avoid_keeps_the_path_out_of_the_region(fixture):
    r = _plan(fixture, "stay out of the kitchen")
    assert r.success
    assert r.places["mode"] == "impassable" and r.places["entered"]["kitchen"] is False
    assert r.places["avoided"] == ["kitchen"]


def test_via_enters_the_region_and_alias_matches(fixture):
    r = _plan(fixture, "go through the entrance hall")
    assert r.success and r.places["via"] == ["lobby"] and r.places["entered"]["lobby"]


def test_avoid_with_a_roadmap_and_via_in_the_cheapest_order(fixture):
    grid, masks, regions = fixture
    r = plan_on_map(grid, START, GOAL, "avoid the kitchen", regions=regions, pixels=True, nodes=400, seed=1,
                    cost_source="expert")
    assert r.success and not visits(r.path_pixels, masks)["kitchen"]


def test_avoid_falls_back_to_a_penalty_when_the_goal_lies_inside(fixture):
    grid, masks, regions = fixture
    r = plan_on_map(grid, START, (30.0, 4.0), "keep out of the kitchen", regions=regions, pixels=True,
                    planner="astar", cost_source="expert")
    assert r.success and r.places["mode"] == "penalised"
    assert any("penalised" in n for n in r.notes)


def test_composed_cost_equals_the_plain_cost_outside_avoided_regions(fixture):
    grid, masks, regions = fixture
    plain = build_map_roadmap(grid, "go quickly", planner="astar", cost_source="expert")
    placed = build_map_roadmap(grid, "go quickly and avoid the kitchen", regions=regions, planner="astar",
                               cost_source="expert")
    a, b = plain.cost_map(), placed.cost_map()
    outside = ~masks["kitchen"]
    assert np.array_equal(a[outside], b[outside])
    assert np.all(b[masks["kitchen"]] == 1.0)


def test_unknown_place_is_refused_with_the_known_names(fixture):
    with pytest.raises(RegionError, match=r"unknown place.*'server room'.*kitchen, lobby"):
        _plan(fixture, "avoid the server room")


def test_places_without_a_regions_file_ask_for_one(fixture):
    grid, _, _ = fixture
    with pytest.raises(RegionError, match="regions file"):
        plan_on_map(grid, START, GOAL, "stay out of the kitchen", pixels=True, planner="astar",
                    cost_source="expert")


def test_unreachable_via_region_is_a_failed_plan_naming_it():
    grid, masks = two_corridors()
    occ = grid.occupancy.copy()
    occ[1:39, 45] = True  # a wall cuts the east hall off
    walled = Grid(occ, RES, (0.0, 0.0, 0.0))
    east = np.zeros_like(occ)
    east[10:30, 50:58] = True
    regions = regions_from_masks({"lab": east}, walled)
    r = plan_on_map(walled, START, (10.0, 35.0), "go via the lab", regions=regions, pixels=True,
                    planner="astar", cost_source="expert")
    assert not r.success and "'lab'" in r.message


def test_place_request_order_words_and_conflicts(fixture):
    _, _, regions = fixture
    text = "first go through the kitchen, then pass through the lobby"
    req = place_request(read(text, regions.place_names()), regions, text)
    assert req.via == ("kitchen", "lobby") and req.ordered
    with pytest.raises(RegionError, match="both"):
        place_request(type("R", (), {"avoid": ("kitchen",), "via": ("kitchen",)})(), regions)
    assert place_request(read("go fast"), None) == PlaceRequest()


def test_order_via_picks_the_cheapest_permutation():
    pos = {"start": 0.0, "a": 5.0, "b": 1.0, "goal": 6.0}
    order = order_via(("a", "b"), False, lambda x, y: abs(pos[x] - pos[y]))
    assert order == ("b", "a")
    assert order_via(("a", "b"), True, lambda x, y: abs(pos[x] - pos[y])) == ("a", "b")


def test_via_point_lies_inside_and_free():
    mask = np.zeros((10, 10), dtype=bool)
    mask[2:8, 3:9] = True
    free = np.ones((10, 10), dtype=bool)
    free[4, 5] = False
    x, y = via_point(mask, free, "r")
    assert mask[int(y), int(x)] and free[int(y), int(x)]
    with pytest.raises(RegionError, match="no free cell"):
        via_point(mask, np.zeros_like(free), "r")


def test_a_saved_roadmap_keeps_its_places(tmp_path, fixture):
    from igprm.dropin import load_map_roadmap, save_map_roadmap

    grid, masks, regions = fixture
    built = build_map_roadmap(grid, "avoid the kitchen", regions=regions, nodes=400, seed=2, cost_source="expert")
    loaded = load_map_roadmap(save_map_roadmap(built, tmp_path / "rm.npz"))
    a, b = built.query(START, GOAL, pixels=True), loaded.query(START, GOAL, pixels=True)
    assert a.success and b.success and np.allclose(a.path_pixels, b.path_pixels)
    assert b.places == a.places and not b.places["entered"]["kitchen"]


def test_cli_plan_with_regions_writes_keepout_and_geojson(tmp_path, fixture, capsys):
    import json

    from igprm.cli import main
    from igprm.mapio import load_map, save_map
    from igprm.regions import save_regions

    grid, masks, regions = fixture
    save_map(grid, tmp_path / "m.yaml")
    mp = load_map(tmp_path / "m.yaml")
    assert np.array_equal(mp.occupancy, grid.occupancy)
    save_regions(regions, tmp_path / "rooms.yaml")
    s, g = grid.pixel_to_world(np.array([START, GOAL]))
    code = main(["plan", "--map", str(tmp_path / "m.yaml"), "--regions", str(tmp_path / "rooms.yaml"),
                 "--instruction", "please stay out of the kitchen", "--start", f"{s[0]},{s[1]}",
                 "--goal", f"{g[0]},{g[1]}", "--planner", "astar", "--cost-source", "expert",
                 "--keepout", str(tmp_path / "keepout.yaml"), "--regions-geojson", str(tmp_path / "r.geojson"), "--json"])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == 0 and out["places"]["avoided"] == ["kitchen"]
    keep = load_map(tmp_path / "keepout.yaml")
    assert keep.occupancy[masks["kitchen"]].all() and not keep.occupancy[masks["lobby"]].any()
    doc = json.loads((tmp_path / "r.geojson").read_text())
    assert {f["properties"].get("name") for f in doc["features"]} >= {"kitchen", "lobby"}


def test_cli_unknown_place_exits_1_naming_the_known_ones(tmp_path, fixture, capsys):
    from igprm.cli import main
    from igprm.mapio import save_map
    from igprm.regions import save_regions

    grid, _, regions = fixture
    save_map(grid, tmp_path / "m.yaml")
    save_regions(regions, tmp_path / "rooms.yaml")
    s, g = grid.pixel_to_world(np.array([START, GOAL]))
    code = main(["plan", "--map", str(tmp_path / "m.yaml"), "--regions", str(tmp_path / "rooms.yaml"),
                 "--instruction", "avoid the server room", "--start", f"{s[0]},{s[1]}", "--goal", f"{g[0]},{g[1]}",
                 "--cost-source", "expert"])
    err = capsys.readouterr().err
    assert code == 1 and "server room" in err and "kitchen" in err


def test_the_blocked_working_map_is_the_resampled_blocked_map():
    from igprm.dropin.places import blocked_grid
    from igprm.resample import choose_resampling, resample_grid

    grid, masks = two_corridors()
    fine = Grid(np.kron(grid.occupancy, np.ones((3, 3), dtype=bool)), RES / 3, grid.origin)
    kitchen = np.kron(masks["kitchen"], np.ones((3, 3), dtype=bool))
    regions = regions_from_masks({"kitchen": kitchen}, fine)
    built = build_map_roadmap(fine, "avoid the kitchen", regions=regions, planner="astar", cost_source="expert",
                              scale=RES)
    rs = choose_resampling(fine.resolution, RES)
    assert rs.down == 3
    assert np.array_equal(built.working.occupancy, resample_grid(blocked_grid(fine, kitchen), rs).occupancy)
