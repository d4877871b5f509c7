"""Wall-map generator and the planning benchmark (tiny runs)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
from scipy import ndimage

from igprm.bench import planning as bench
from igprm.bench.wallmaps import wall_map, wall_maps
from igprm.planning.astar import astar


def _walls_ok(m) -> None:
    occ = m.occupancy if m.horizontal else m.occupancy.T
    narrow = (m.cost > 0) & ~m.occupancy
    narrow = narrow if m.horizontal else narrow.T
    assert 2 <= len(m.walls) <= 4
    assert all(b - a >= 8 for a, b in zip(m.walls, m.walls[1:]))
    rows = set()
    for first, (n0, nw), (w0, ww) in zip(m.walls, m.narrow, m.wide):
        assert 2 <= nw <= 3 and 8 <= ww <= 10
        band = occ[first:first + 2]
        gap = np.zeros(64, bool)
        gap[n0:n0 + nw] = True
        gap[w0:w0 + ww] = True
        np.testing.assert_array_equal(band, np.tile(~gap, (2, 1)))
        assert narrow[first:first + 2, n0:n0 + nw].all() and not narrow[first:first + 2, w0:w0 + ww].any()
        rows |= {first, first + 1}
    assert occ.sum(axis=1)[[r for r in range(64) if r not in rows]].sum() == 0
    assert narrow.sum() == sum(2 * nw for _, nw in m.narrow)


@pytest.mark.parametrize("seed", range(12))
def test_wall_maps_follow_the_spec(seed):
    m = wall_map(seed)
    assert m.occupancy.shape == (64, 64) and m.occupancy.dtype == bool and m.cost.dtype == np.float32
    _walls_ok(m)
    assert set(np.unique(m.cost)) <= {0.0, 1.0} and np.all(m.cost[m.occupancy] == 1)
    for x, y in (m.start, m.goal):
        assert not m.occupancy[int(y), int(x)]
    (sx, sy), (gx, gy) = m.start, m.goal
    assert abs(sx - gx) > 50 and abs(sy - gy) > 50     # opposite corners
    labels, _ = ndimage.label(~m.occupancy)
    assert labels[int(sy), int(sx)] == labels[int(gy), int(gx)]
    result = astar(m.occupancy, m.cost, m.start, m.goal)
    assert result.success and bench.honours(m.cost, result.path)  # the wide gaps suffice


def test_wall_maps_are_deterministic():
    a, b = wall_maps(3, seed=5), wall_maps(3, seed=5)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.occupancy, y.occupancy)
        assert x.start == y.start and x.goal == y.goal
    assert not np.array_equal(a[0].occupancy, wall_maps(1, seed=6)[0].occupancy)


def test_honours_and_blur():
    cost = np.zeros((4, 4), np.float32)
    cost[1, 1] = 1
    assert bench.honours(cost, np.array([[0.5, 0.5], [3.5, 0.5]]))
    assert not bench.honours(cost, np.array([[0.5, 0.5], [3.5, 3.5]]))
    soft = bench.blurred_cost(cost, 1.0)
    assert soft.dtype == np.float32 and 0 < soft.max() < 1 and soft[0, 3] > 0
    assert bench.blurred_cost(cost, 0) is cost


def test_planning_benchmark_without_ompl():
    res = bench.run_planning_benchmark(maps=2, repeats=2, nodes=120, use_ompl=False, progress=False)
    for key in ("igprm_ms", "prm_ms", "igprm_solved", "prm_solved", "igprm_build_ms", "igprm_query_ms"):
        assert res[key] is not None and res[key] >= 0
    assert res["ompl_ms"] is None and res["ratio_ompl_over_igprm"] is None
    assert res["nodes"] == 120 and res["maps"] == 2
    assert res["igprm_valid"] in (None, 1.0) and res["prm_valid"] in (None, 1.0)


def test_planning_benchmark_with_ompl():
    pytest.importorskip("ompl")
    res = bench.run_planning_benchmark(maps=1, repeats=1, nodes=60, use_ompl=True, progress=False)
    assert res["ompl_ms"] > 0 and res["ratio_ompl_over_igprm"] == pytest.approx(res["ompl_ms"] / res["igprm_ms"])
    assert 0 <= res["ompl_solved"] <= 1


def test_variants_scaling_and_figure(tmp_path):
    var = bench.run_variant_benchmark(maps=1, repeats=1, nodes=60, progress=False)
    assert len(var["variants"]) == len(bench.variants()) * len(bench.BLURS)
    assert [r["floor"] for r in var["floors"]] == list(bench.FLOORS)
    rows = bench.run_scaling_benchmark([30, 60], maps=1, repeats=1, progress=False)
    assert [r["nodes"] for r in rows] == [30, 60] and all(r["igprm_build_ms"] > 0 for r in rows)
    out = tmp_path / "scaling.png"
    bench.plot_scaling(rows, str(out))
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_cli_prints_tables_and_json_last(capsys):
    parser = argparse.ArgumentParser()
    bench.add_parser(parser.add_subparsers())
    args = parser.parse_args(["planning", "--maps", "1", "--repeats", "1", "--nodes", "50", "--no-ompl", "--json"])
    assert args.func(args) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    data = json.loads(lines[-1])
    assert data["ompl_ms"] is None and data["nodes"] == 50
    assert any(line.startswith("| igprm |") for line in lines)
