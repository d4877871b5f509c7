"""Issue 23's honouring and output part: a said clearance, place margins and zones on the
map in metres (igprm.dropin.constraints), the summary keys, and the Nav2 speed mask."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import igprm
from igprm import Grid
from igprm.costs import make_request
from igprm.costs.request import Request
from igprm.dropin import plan_on_map
from igprm.dropin.constraints import (
    CAREFUL_MARGIN_M,
    Constraints,
    dilate_m,
    kept_clearance,
    obstacle_distance_m,
    path_samples,
    speed_limits,
)
from igprm.exports import load_nav2_mask, speed_limits_of, write_speed_mask
from igprm.reading.fields import CAREFUL_ZONE_SPEED, Zone
from igprm.reading.reader import Reading
from igprm.regions import regions_from_masks

RES = 0.1


def rooms(door_px: int = 30) -> tuple[Grid, dict[str, np.ndarray]]:
    """100 x 60 px at 0.1 m/px: a west and an east room joined by a wall at x = 48..52 with
    a door ``door_px`` cells wide; a "kitchen" patch in the west room's middle, a "lobby"
    covering the east room."""
    occ = np.zeros((60, 100), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[:, 48:52] = True
    top = 30 - door_px // 2
    occ[top:top + door_px, 48:52] = False
    kitchen = np.zeros_like(occ)
    kitchen[25:35, 20:30] = True
    lobby = np.zeros_like(occ)
    lobby[1:59, 52:99] = True
    return Grid(occ, RES, (0.0, 0.0, 0.0)), {"kitchen": kitchen, "lobby": lobby}


START, GOAL = (3.5, 30.5), (95.5, 30.5)   # pixels; both 0.3 m from the side walls


def _request(text: str = "go to the goal", regions=None, **fields) -> Request:
    return Request(text, Reading(text, **fields), regions)


def _plan(grid, request, regions=None, **kw):
    kw.setdefault("cost_source", "expert")
    return plan_on_map(grid, START, GOAL, request, regions=regions, pixels=True, **kw)


def _interior_clearance(result, clearance):
    d = obstacle_distance_m(result.grid.occupancy, result.grid.resolution)
    rows, cols = path_samples(result.path_pixels, d.shape)
    return kept_clearance(d[rows, cols], clearance)[0]


def test_careful_margin_is_the_building_rules():
    from igprm.envs.building import CAREFUL_MARGIN_M as RULE

    assert CAREFUL_MARGIN_M == RULE


def test_distance_is_the_building_rules_clearance():
    from igprm.envs.building import clearance_m

    grid, _ = rooms()
    assert np.array_equal(obstacle_distance_m(grid.occupancy, RES), clearance_m(grid.occupancy, RES))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(clearance=st.floats(0.15, 1.2), planner=st.sampled_from(["igprm", "astar"]))
def test_path_keeps_the_clearance(clearance, planner):
    grid, _ = rooms()
    r = _plan(grid, _request(clearance_m=clearance), planner=planner, nodes=400)
    assert r.success, r.message
    kept = _interior_clearance(r, clearance)
    assert kept >= clearance - 1e-6
    assert r.clearance_kept_m == pytest.approx(kept, abs=1e-4)
    (entry,) = r.constraints["constraints"]
    assert entry["kind"] == "clearance" and entry["how"] == "hard" and entry["honoured"] is True
    assert entry["exempt_ends"] is (clearance > 0.3)   # the ends lie 0.3 m from the walls
    assert not any("narrower" in n for n in r.notes)


def test_clearance_lengthens_the_path_only_as_needed():
    grid, _ = rooms()
    free = _plan(grid, _request(), planner="astar")
    kept = _plan(grid, _request(clearance_m=0.5), planner="astar")
    assert free.success and kept.success
    assert free.length_m - 1e-9 <= kept.length_m <= free.length_m * 1.15


def test_too_narrow_for_the_clearance_falls_back_with_a_note():
    grid, _ = rooms(door_px=8)   # a 0.8 m door: 1 m clearance cannot pass it
    r = _plan(grid, _request(clearance_m=1.0), nodes=400)
    assert r.success
    (entry,) = r.constraints["constraints"]
    assert entry["how"] == "penalised" and entry["honoured"] is False
    assert r.clearance_kept_m < 1.0
    assert any("narrower than the clearance of 1 m" in n for n in r.notes)
    # a clearance the door allows is kept
    ok = _plan(grid, _request(clearance_m=0.3), nodes=400)
    assert ok.constraints["constraints"][0]["honoured"] is True


def test_a_clearance_no_cell_keeps_is_penalised_not_refused():
    grid, _ = rooms()
    r = _plan(grid, _request(clearance_m=10.0))
    assert r.success and r.constraints["constraints"][0]["how"] == "penalised"
    assert any("narrower" in n for n in r.notes)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.05, 0.6), st.sampled_from([0.05, 0.1]))
def test_dilation_is_every_cell_nearer_than_the_margin(seed, margin, res):
    rng = np.random.default_rng(seed)
    mask = rng.random((14, 17)) < 0.05
    out = dilate_m(mask, margin, res)
    cells = np.argwhere(mask)
    for r, c in np.ndindex(mask.shape):
        near = len(cells) and np.hypot(*(cells - (r, c)).T).min() * res < margin
        assert out[r, c] == bool(mask[r, c] or near)


def test_margin_keeps_the_path_that_far_from_the_place():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid)
    plain = _plan(grid, _request(avoid=("kitchen",)), regions)
    assert plain.success
    margin = 1.0
    r = _plan(grid, _request(avoid=("kitchen",), margins={"kitchen": margin}), regions)
    assert r.success and r.places["mode"] == "impassable"
    assert r.closest_m["kitchen"] >= margin - 1e-6
    entry = next(e for e in r.constraints["constraints"] if e["kind"] == "margin")
    assert entry == {"kind": "margin", "place": "kitchen", "asked_m": margin,
                     "closest_m": r.closest_m["kitchen"], "honoured": True}
    # the place's own mask is the region as drawn (the margin is not in the keepout file)
    assert r.roadmap.places.masks["kitchen"].sum() > masks["kitchen"].sum()


def test_margin_name_is_canonical_and_implies_avoid():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid, aliases={"kitchen": ["galley"]})
    r = _plan(grid, _request(margins={"galley": 0.5}), regions)
    assert r.success and r.places["avoid"] == ["kitchen"]
    assert r.closest_m == {"kitchen": pytest.approx(r.closest_m["kitchen"])} and r.closest_m["kitchen"] >= 0.5


def test_careful_zone_raises_the_cost_inside_the_place_only():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid)
    base = _plan(grid, _request(), regions, planner="astar")
    zoned = _plan(grid, _request(zones=(Zone("lobby", "careful"),)), regions, planner="astar")
    cost0, cost1 = base.cost_map, zoned.cost_map
    d = obstacle_distance_m(grid.occupancy, RES)
    near = ~grid.occupancy & (d < CAREFUL_MARGIN_M)
    lobby = masks["lobby"]
    assert (cost1[near & lobby] == 1).all()
    assert np.array_equal(cost1[~lobby], cost0[~lobby])
    entry = zoned.constraints["constraints"][0]
    assert entry["kind"] == "zone" and entry["place"] == "lobby" and entry["honoured"] is True


def test_constraints_compose_with_the_learned_cost():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid)
    request = replace(make_request("keep to the wide corridors", regions=regions), regions=regions)
    request = replace(request, reading=replace(request.reading, clearance_m=0.5, avoid=("kitchen",),
                                               margins={"kitchen": 0.5}))
    r = plan_on_map(grid, START, GOAL, request, regions=regions, pixels=True, nodes=400)
    assert r.success and r.roadmap.cost_source == "model"
    assert _interior_clearance(r, 0.5) >= 0.5 - 1e-6
    assert r.closest_m["kitchen"] >= 0.5 - 1e-6
    assert r.interpretation["reading"]["clearance_m"] == 0.5


def test_summary_keys_are_json_and_always_present():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid)
    plain = _plan(grid, _request(), regions).summary()
    assert plain["clearance_kept_m"] is None and plain["closest_m"] == {} and plain["constraints"] == []
    r = _plan(grid, _request(clearance_m=0.4, avoid=("kitchen",), margins={"kitchen": 0.6},
                             zones=(Zone("lobby", None, 30.0),)), regions)
    s = json.loads(json.dumps(r.summary()))
    assert s["clearance_kept_m"] >= 0.4 - 1e-6 and s["closest_m"]["kitchen"] >= 0.6 - 1e-6
    assert [e["kind"] for e in s["constraints"]] == ["clearance", "margin", "zone"]
    assert all(e["honoured"] for e in s["constraints"])


# ---------------------------------------------------------------- speed mask
@settings(max_examples=20, deadline=None)
@given(st.lists(st.integers(0, 100), min_size=6, max_size=6))
def test_every_percent_comes_back_exactly(tmp_path_factory, values):
    grid = Grid(np.zeros((2, 3), dtype=bool), 0.05, (1.0, -2.0, 0.0))
    percent = np.array(values, dtype=np.uint8).reshape(2, 3)
    out = write_speed_mask(tmp_path_factory.mktemp("m") / "speed.yaml", grid, percent)
    assert np.array_equal(load_nav2_mask(out, kind="speed"), percent.astype(np.float32))
    # map_server's own values are the percents (the cost reading is v / 100)
    assert np.allclose(load_nav2_mask(out), percent / 100.0)


def test_speed_decoding_follows_nav2():
    v = np.array([-1, 0, 1, 50, 100])
    out = speed_limits_of(v)
    assert np.isnan(out[0]) and list(out[1:]) == [0.0, 1.0, 50.0, 100.0]
    # base/multiplier as the filter info server gives them; out of [0, 100] % -> no limit (0)
    assert list(speed_limits_of(v, base=10.0, multiplier=1.0)[1:]) == [0.0, 11.0, 60.0, 0.0]
    assert list(speed_limits_of(v, base=0.0, multiplier=0.01, percentage=False)[1:]) == \
        pytest.approx([0.0, 0.01, 0.5, 1.0])


def test_load_nav2_mask_is_public():
    assert igprm.load_nav2_mask is igprm.exports.load_nav2_mask
    with pytest.raises(igprm.ParameterError):
        load_nav2_mask("x.yaml", kind="keepout")


def test_speed_mask_round_trip_zones_and_careful(tmp_path):
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid)
    zones = (Zone("kitchen", None, 30.0), Zone("lobby", "careful"))
    d = obstacle_distance_m(grid.occupancy, RES)
    near = ~grid.occupancy & (d < CAREFUL_MARGIN_M)
    for careful in (False, True):
        out = write_speed_mask(tmp_path / f"s{careful}.yaml", grid, speed_limits(grid, regions, zones, careful))
        got = load_nav2_mask(out, kind="speed")
        assert (got[masks["kitchen"]] == 30).all()
        assert (got[masks["lobby"]] == CAREFUL_ZONE_SPEED).all()
        rest = ~masks["kitchen"] & ~masks["lobby"]
        if careful:
            assert (got[rest & near] == CAREFUL_ZONE_SPEED).all() and (got[rest & ~near] == 0).all()
        else:
            assert (got[rest] == 0).all()   # no limit, near obstacles too
    # a route-wide zone: every free cell, obstacles no limit; the lower of two limits holds
    both = speed_limits(grid, regions, (Zone(None, None, 80.0), Zone("kitchen", None, 30.0)))
    assert (both[~grid.occupancy & ~masks["kitchen"]] == 80).all() and (both[masks["kitchen"]] == 30).all()
    assert (both[grid.occupancy] == 0).all()


def test_constraints_of_a_reading_resolve_names():
    grid, masks = rooms()
    regions = regions_from_masks(masks, grid, aliases={"lobby": ["entrance hall"]})
    said = Constraints.of(Reading("x", margins={"Entrance Hall": 1.0}, zones=(Zone("entrance hall", "careful"),),
                                  pace="careful"), regions)
    assert said.margins == {"lobby": 1.0} and said.zones[0].place == "lobby" and said.careful
    assert Constraints.of(Reading("x")).empty


def _cli_map(tmp_path):
    from igprm.mapio import save_map

    grid, masks = rooms()
    path = save_map(grid, tmp_path / "rooms.yaml")
    import yaml

    regions = {"regions": [{"name": n, "polygon": _box(grid, m)} for n, m in masks.items()]}
    (tmp_path / "rooms.regions.yaml").write_text(yaml.safe_dump(regions))
    return grid, masks, path, tmp_path / "rooms.regions.yaml"


def _box(grid, mask):
    rows, cols = np.nonzero(mask)
    x0, x1 = cols.min(), cols.max() + 1
    y0, y1 = rows.min(), rows.max() + 1
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    return grid.pixel_to_world(corners).tolist()


def test_cli_speed_mask(tmp_path, monkeypatch, capsys):
    from igprm.cli import main

    grid, masks, map_path, regions_path = _cli_map(tmp_path)
    start = grid.pixel_to_world(np.array(START))
    goal = grid.pixel_to_world(np.array(GOAL))
    common = ["plan", "--map", str(map_path), "--regions", str(regions_path), "--cost-source", "expert",
              "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}", "--json"]
    d = obstacle_distance_m(grid.occupancy, RES)
    near = ~grid.occupancy & (d < CAREFUL_MARGIN_M)

    assert main([*common, "--instruction", "go carefully", "--speed-mask", str(tmp_path / "careful.yaml")]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["files"]["speed_mask"] == str(tmp_path / "careful.yaml")
    got = load_nav2_mask(tmp_path / "careful.yaml", kind="speed")
    assert (got[near] == CAREFUL_ZONE_SPEED).all() and (got[~near] == 0).all()

    # zones come from the reading (the reader is another part of issue 23: a Reading given here)
    import igprm.costs

    real = igprm.costs.make_request

    def with_zones(text, **kw):
        req = real(text, **kw)
        return replace(req, reading=replace(req.reading, pace=None, zones=(Zone("kitchen", None, 25.0),)))

    monkeypatch.setattr(igprm.costs, "make_request", with_zones)
    assert main([*common, "--instruction", "go to the goal", "--speed-mask", str(tmp_path / "zones.yaml")]) == 0
    json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    got = load_nav2_mask(tmp_path / "zones.yaml", kind="speed")
    inside = regions_from_masks(masks, grid).masks(grid)["kitchen"]
    assert (got[inside] == 25).all() and (got[~inside] == 0).all()

    assert main([*common, "--instruction", "go", "--speed-mask", str(tmp_path / "x.pgm")]) == 1
    assert "--speed-mask must name a .yaml file" in capsys.readouterr().err


def test_a_kept_passage_narrower_than_a_working_pixel_stays_open():
    """A corridor whose kept part is one original cell wide (0.05 m, under the 0.1 m
    working pixel of the expert rule) is the only way: the clearance is still kept, exactly."""
    occ = np.zeros((40, 120), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[1:11, 40:81] = True
    occ[20:39, 40:81] = True          # corridor rows 11..19: only row 15 is 0.25 m clear
    grid = Grid(occ, 0.05, (0.0, 0.0, 0.0))
    r = plan_on_map(grid, (10.5, 15.5), (110.5, 15.5), _request(clearance_m=0.25), pixels=True,
                    cost_source="expert")
    assert r.success and r.roadmap.resampling.down == 2
    (entry,) = r.constraints["constraints"]
    assert entry["how"] == "hard" and entry["honoured"] is True
    assert r.length_m == pytest.approx(5.0, abs=0.05)


def test_snap_moves_vertices_onto_kept_cells_of_their_block():
    from igprm.dropin.constraints import snap_free

    blocked = np.ones((4, 4), dtype=bool)
    blocked[1, 0] = False
    out = snap_free(np.array([[0.2, 0.3], [3.5, 3.5]]), blocked, 2)
    assert out[0].tolist() == [0.5, 1.5]          # moved to the block's one kept cell
    assert out[1].tolist() == [3.5, 3.5]          # a block without one: unchanged


def test_plain_plans_are_unchanged_by_the_constraint_hooks():
    """Without a clearance or margin the planning map is the places rule's (any-cell)."""
    from igprm.dropin.constraints import planning_block
    from igprm.resample import choose_resampling, resample_grid

    grid, masks = rooms()
    rs = choose_resampling(grid.resolution, 0.2)
    working = resample_grid(grid, rs)
    block, occ = planning_block(None, masks["kitchen"], grid, working.occupancy, rs)
    blocked = Grid(grid.occupancy | masks["kitchen"], RES, grid.origin)
    assert block is masks["kitchen"] and np.array_equal(occ, resample_grid(blocked, rs).occupancy)


def test_a_margin_that_closes_the_door_is_penalised_and_the_clearance_kept():
    grid, masks = rooms()
    door = np.zeros_like(grid.occupancy)
    door[10:50, 44:56] = True          # the door region; with a 0.5 m margin nothing gets past
    masks = {**masks, "door": door}
    regions = regions_from_masks(masks, grid)
    r = _plan(grid, _request(avoid=("door",), margins={"door": 0.5}, clearance_m=0.5), regions, nodes=400)
    assert r.success and r.places["mode"] == "penalised"
    clearance, margin = r.constraints["constraints"]
    assert clearance["how"] == "hard" and clearance["honoured"] is True
    assert margin["honoured"] is False and r.closest_m["door"] == 0.0
    assert any("could not be made impassable" in n for n in r.notes)
    assert not any("narrower than the clearance" in n for n in r.notes)


def test_both_relaxed_when_neither_can_be_kept():
    grid, masks = rooms(door_px=8)    # 0.8 m door: 1 m clearance cannot pass, nor a door margin
    door = np.zeros_like(grid.occupancy)
    door[20:40, 44:56] = True
    regions = regions_from_masks({**masks, "door": door}, grid)
    r = _plan(grid, _request(avoid=("door",), margins={"door": 0.3}, clearance_m=1.0), regions, nodes=400)
    assert r.success and r.places["mode"] == "penalised"
    assert r.constraints["constraints"][0]["how"] == "penalised"
    assert any("narrower than the clearance" in n for n in r.notes)
    assert any("could not be made impassable" in n for n in r.notes)


def test_a_saved_roadmap_says_it_does_not_keep_the_constraints(tmp_path):
    from igprm.dropin import build_map_roadmap, load_map_roadmap, save_map_roadmap
    from igprm.dropin.storage import UNSAVED_CONSTRAINTS

    grid, _ = rooms()
    save_map_roadmap(build_map_roadmap(grid, _request(clearance_m=0.5), cost_source="expert"), tmp_path / "r.npz")
    r = load_map_roadmap(tmp_path / "r.npz").query(START, GOAL, pixels=True)
    assert r.success and UNSAVED_CONSTRAINTS in r.notes


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), clearance=st.floats(0.1, 0.6), margin=st.floats(0.1, 0.8))
def test_random_maps_keep_what_they_can_and_say_what_they_cannot(seed, clearance, margin):
    """On random boxes-in-a-room maps: a hard clearance is kept on every sample between the
    exempt ends, a hard margin's closest approach is at least the margin, and anything
    penalised says so in the notes."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((50, 70), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    for _ in range(6):
        r, c = rng.integers(3, 45), rng.integers(8, 62)
        occ[r:r + rng.integers(2, 10), c:c + rng.integers(2, 10)] = True
    occ[1:49, 1:5] = False
    occ[1:49, 65:69] = False            # free strips at both ends for start and goal
    grid = Grid(occ, RES, (0.0, 0.0, 0.0))
    place = np.zeros_like(occ)
    r, c = rng.integers(5, 40), rng.integers(15, 50)
    place[r:r + 6, c:c + 6] = True
    regions = regions_from_masks({"pit": place}, grid)
    start, goal = (2.5, float(rng.integers(2, 48)) + 0.5), (66.5, float(rng.integers(2, 48)) + 0.5)
    reading = dict(clearance_m=clearance, avoid=("pit",), margins={"pit": margin})
    res = plan_on_map(grid, start, goal, _request(**reading), regions=regions, pixels=True, cost_source="expert",
                      nodes=300)
    if not res.success:
        return
    kept, closest = res.constraints["constraints"]
    if kept["how"] == "hard":
        assert _interior_clearance(res, clearance) >= clearance - 1e-6
    else:
        assert any("narrower than the clearance" in n for n in res.notes)
    if res.places["mode"] == "impassable":
        assert closest["honoured"] and res.closest_m["pit"] >= margin - 1e-6
    else:
        assert any("could not be made impassable" in n for n in res.notes)
