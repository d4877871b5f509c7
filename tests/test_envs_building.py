"""Building environment: expert-cost rules on hand-made maps, scenes, instances and the
held-out building."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from igprm.envs import INTENTS, building
from igprm.envs.base import generate_instance
from igprm.envs.building import (
    CAREFUL_MARGIN_M,
    R_WIDE_M,
    STEP_MARGIN_M,
    WALL_MARGIN_M,
    building_cost,
    key_weights,
    sample_keys,
)
from igprm.errors import InstructionError, MapError
from igprm.grid import Grid
from igprm.reading.fields import all_reading_keys, parse_reading_key

_FOUR = ndimage.generate_binary_structure(2, 1)
KEYS = all_reading_keys()


def px(metres: float, res: float) -> int:
    return max(1, int(round(metres / res)))


def two_corridors(res: float) -> tuple[np.ndarray, dict[str, int]]:
    """Walls 0.2 m, a 2.0 m wide corridor above a 0.8 m narrow one, 8 m long.
    Returns occupancy and the row indices of a few probes."""
    t, wide, narrow, length = px(0.2, res), px(2.0, res), px(0.8, res), px(8.0, res)
    h = 3 * t + wide + narrow
    occ = np.ones((h, length + 2 * t), dtype=bool)
    occ[t:t + wide, t:t + length] = False
    occ[2 * t + wide:2 * t + wide + narrow, t:t + length] = False
    rows = {"wide_centre": t + wide // 2, "wide_edge": t, "narrow_centre": 2 * t + wide + narrow // 2}
    return occ, rows


@settings(max_examples=20, deadline=None)
@given(res=st.floats(0.04, 0.15))
def test_wide_and_narrow_corridors_at_any_resolution(res):
    occ, rows = two_corridors(res)
    col = occ.shape[1] // 2
    wide = building_cost(occ, res, {"passage": "wide"})
    narrow = building_cost(occ, res, {"passage": "narrow"})
    careful = building_cost(occ, res, {"pace": "careful"})
    # wide: the 0.8 m corridor is avoided everywhere, the 2 m corridor's centre is free,
    # its band next to the wall (closer than WALL_MARGIN_M) is avoided
    assert wide[rows["narrow_centre"], px(0.2, res):-px(0.2, res)].min() == 1
    assert wide[rows["wide_centre"], col] == 0 and wide[rows["wide_edge"], col] == 1
    # narrow: the reverse; the narrow corridor is free, the wide corridor's core avoided
    assert narrow[rows["narrow_centre"], col] == 0 and narrow[rows["wide_centre"], col] == 1
    assert narrow[rows["wide_edge"], col] == 0
    # careful: a margin along every wall, free in both corridor centres
    assert careful[rows["wide_edge"], col] == 1
    assert careful[rows["wide_centre"], col] == 0 and careful[rows["narrow_centre"], col] == 0
    # the distance rules in metres, cell by cell in the wide corridor's column
    d = building.clearance_m(occ, res)
    band = ~occ[:, col] & (np.arange(occ.shape[0]) < rows["narrow_centre"] - px(0.6, res))
    assert np.array_equal(careful[band, col] == 1, d[band, col] < CAREFUL_MARGIN_M)
    assert np.array_equal(narrow[band, col] == 1, d[band, col] >= R_WIDE_M)
    assert np.array_equal(wide[band, col] == 1, d[band, col] < WALL_MARGIN_M)
    # walls cost 1 under every reading; rapid and the empty reading are walls only
    for key in ("rapid", "none", "wheeled", "legged", "rapid+legged"):
        assert np.array_equal(building_cost(occ, res, key), occ.astype(np.float32))
    assert wide.dtype == np.float32 and set(np.unique(wide)) <= {0.0, 1.0}


def room_with_steps(res: float = 0.1) -> tuple[np.ndarray, np.ndarray, dict[str, tuple[int, int]]]:
    occ = np.ones((px(6.2, res), px(8.2, res)), dtype=bool)
    occ[px(0.1, res):-px(0.1, res), px(0.1, res):-px(0.1, res)] = False
    steps = np.zeros(occ.shape, dtype=np.float32)
    s = px(0.6, res)
    low, high = (px(3.0, res), px(2.0, res)), (px(3.0, res), px(5.5, res))
    steps[low[0]:low[0] + s, low[1]:low[1] + s] = 0.5
    steps[high[0]:high[0] + s, high[1]:high[1] + s] = 1.0
    return occ, steps, {"low": low, "high": high}


def test_careful_steps_by_robot_and_margin():
    res = 0.1
    occ, steps, at = room_with_steps(res)
    layers = {"step_height": steps}
    wheeled = building_cost(occ, res, "careful+wheeled", layers)
    legged = building_cost(occ, res, "careful+legged", layers)
    unsaid = building_cost(occ, res, "careful", layers)
    rapid = building_cost(occ, res, "rapid+wheeled", layers)
    (lr, lc), (hr, hc) = at["low"], at["high"]
    assert wheeled[lr + 2, lc + 2] == 1 and wheeled[hr + 2, hc + 2] == 1   # every step
    assert legged[lr + 2, lc + 2] == 0 and legged[hr + 2, hc + 2] == 1     # high steps only
    assert np.array_equal(unsaid, wheeled)                                  # unsaid robot: every step
    assert rapid[lr + 2, lc + 2] == 0 and rapid[hr + 2, hc + 2] == 0
    # the margin around a step: inside STEP_MARGIN_M avoided, beyond it free
    inside, beyond = px(STEP_MARGIN_M, res) - 1, px(STEP_MARGIN_M, res) + 2
    assert wheeled[lr + 2, lc - inside] == 1 and wheeled[lr + 2, lc - beyond] == 0
    # without a step layer the robot changes nothing
    assert np.array_equal(building_cost(occ, res, "careful+legged"), building_cost(occ, res, "careful+wheeled"))


@settings(max_examples=27, deadline=None)
@given(key=st.sampled_from(KEYS))
def test_fields_combine_by_union(key):
    res = 0.1
    occ, steps, _ = room_with_steps(res)
    occ[px(2.0, res):px(2.2, res), :px(5.0, res)] = True  # an inner wall makes a narrow-ish passage
    layers = {"step_height": steps}
    f = parse_reading_key(key)
    passage = building_cost(occ, res, {"passage": f["passage"]}, layers)
    rest = building_cost(occ, res, {"pace": f["pace"], "robot": f["robot"]}, layers)
    assert np.array_equal(building_cost(occ, res, f, layers), np.maximum(passage, rest))
    # the three spellings of a reading agree: mapping, key, object with attributes
    reading = type("R", (), dict(f))()
    assert np.array_equal(building_cost(occ, res, reading, layers), building_cost(occ, res, key, layers))


def test_expert_cost_source_uses_resolution_and_layers():
    from igprm.costs import ExpertCost, make_request
    from igprm.resample import Resampling

    occ, steps, _ = room_with_steps(0.05)
    grid = Grid(occ, 0.05, layers={"step_height": steps, "unknown": np.zeros(occ.shape, np.float32)})
    request = make_request("wheeled robot, carefully")
    assert request.reading.fields() == {"passage": None, "pace": "careful", "robot": "wheeled"}
    got = ExpertCost().cost(grid, request, Resampling())
    assert np.array_equal(got, building_cost(occ, 0.05, "careful+wheeled", {"step_height": steps}))
    assert got.shape == occ.shape


def test_bad_input_raises_named_errors():
    occ, steps, _ = room_with_steps()
    with pytest.raises(MapError, match="shape"):
        building_cost(occ, 0.1, "careful", {"step_height": steps[:-1]})
    with pytest.raises(MapError, match=r"\[0, 1\]"):
        building_cost(occ, 0.1, "careful", {"step_height": steps * 3})
    with pytest.raises(MapError, match="resolution"):
        building_cost(occ, 0.0, "wide")
    with pytest.raises(MapError, match="2-D"):
        building_cost(np.zeros(5, bool), 0.1, "wide")
    with pytest.raises(InstructionError):
        building_cost(occ, 0.1, {"passage": "huge"})
    with pytest.raises(InstructionError):
        building_cost(occ, 0.1, "wide+narrow")


def test_key_sampling_covers_every_reading():
    weights = key_weights()
    assert set(weights) == set(KEYS) == set(INTENTS["building"])
    assert weights["wide"] == weights["rapid"] == 3 and weights["wide+careful"] == 2 and weights["none"] == 1
    keys = sample_keys(300, np.random.default_rng(0))
    assert set(keys) == set(KEYS) and len(keys) == 300
    counts = {k: keys.count(k) for k in KEYS}
    assert counts["narrow"] > counts["narrow+rapid+legged"]
    assert sample_keys(300, np.random.default_rng(0)) == keys


@pytest.fixture(scope="module")
def maps():
    return building.load_building_maps()


@pytest.mark.parametrize("key", ["wide", "narrow", "careful+wheeled", "none", "wide+careful+legged"])
def test_instances_start_and_goal_in_one_zero_cost_region(maps, key):
    from igprm.planning.collision import path_free

    inst = generate_instance("building", key, 11, maps=maps)
    again = generate_instance("building", key, 11, maps=maps)
    assert np.array_equal(inst.occupancy, again.occupancy) and np.array_equal(inst.gt_path, again.gt_path)
    assert inst.shape == (building.CROP, building.CROP) and "step_height" in inst.layers
    walk = ~inst.occupancy & (inst.expert_cost == 0)
    labels, _ = ndimage.label(walk, structure=_FOUR)
    (sx, sy), (gx, gy) = inst.start, inst.goal
    assert labels[int(sy), int(sx)] != 0 and labels[int(sy), int(sx)] == labels[int(gy), int(gx)]
    assert np.hypot(sx - gx, sy - gy) >= building.MIN_SEPARATION_M / building.SCALE_M
    assert path_free(inst.occupancy | (inst.expert_cost >= 0.5), inst.gt_path)
    # the crop's cost comes from the whole source; more than 2 R_WIDE_M (+ a pixel) inside
    # the window every rule sees the same obstacles, so it equals the rule on the crop alone
    m = int(np.ceil(2 * R_WIDE_M / building.SCALE_M)) + 1
    alone = building_cost(inst.occupancy, building.SCALE_M, key, inst.layers)
    assert np.array_equal(inst.expert_cost[m:-m, m:-m], alone[m:-m, m:-m])


def test_real_maps_are_at_the_working_scale(maps):
    assert {m.building for m in maps} >= {"avz", "cic", "rilo", "willow"}
    assert all(m.resolution == building.SCALE_M for m in maps)
    willow = next(m for m in maps if m.name == "willow-full")
    assert willow.occupancy.shape[0] in range(520, 533)  # 0.1 m/px source kept as it is


def test_held_out_building_never_in_training(tmp_path):
    from igprm.dataset import build_dataset, load_dataset

    manifest = build_dataset("building", tmp_path, seed=3, counts={"train": 24, "val": 6, "test": 12},
                             progress=False)
    assert manifest["holdout_buildings"] == ["cic"] and "cic" not in manifest["seen_buildings"]
    for split in ("train", "val"):
        ds = load_dataset(tmp_path, split)
        assert all(t["building"] != "cic" and not t["unseen_building"] for t in ds.tags)
        assert ds.layer_names == ("step_height",)
    test = load_dataset(tmp_path, "test")
    held = [t for t in test.tags if t["unseen_building"]]
    assert len(held) == 6 and all(t["building"] == "cic" for t in held)
    assert all(t["building"] != "cic" for t in test.tags if not t["unseen_building"])
    assert all(i in KEYS for i in test.intent)
    assert manifest["params"]["pixel_scale_m"] == building.SCALE_M
    # deterministic by seed: a parallel rebuild gives byte-identical split files
    again = build_dataset("building", tmp_path / "again", seed=3, counts={"train": 24, "val": 6, "test": 12},
                          progress=False, jobs=2)
    assert {k: v["sha256"] for k, v in again["files"].items()} == {k: v["sha256"] for k, v in manifest["files"].items()}


def test_evaluation_sets_of_a_building_row():
    from igprm.experiments.summary import ALL_SETS, instruction_sets, sets_of

    row = {"instruction_set": "unseen", "env": "building", "intent": "wide+careful", "unseen_building": True}
    got = sets_of(row)
    assert got[:3] == ["unseen", "all", "unseen_building"]
    assert {"passage=wide", "pace=careful", "composite", "unseen_building/passage=wide",
            "unseen_building/composite"} <= set(got)
    assert "robot=wheeled" not in got and "single" not in got
    plain = sets_of({**row, "intent": "none", "unseen_building": False})
    assert "nothing_said" in plain and not any(s.startswith("unseen_building/") for s in plain)
    sets = instruction_sets(False, True, readings=True)
    assert set(got) <= set(sets) <= set(ALL_SETS)
