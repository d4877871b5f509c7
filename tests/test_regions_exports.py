"""Region outputs: the Nav2 keepout mask (readable by igprm.load_map and back into named
regions), the costmap-filter mask of a cost composed with regions, and GeoJSON of the
regions with a path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from igprm import exports
from igprm.errors import ParameterError, RegionError
from igprm.grid import Grid
from igprm.mapio import load_map, read_map_values
from igprm.regions import load_regions
from igprm.regions.vector import regions_from_mapping

GRID = Grid(np.zeros((20, 30), dtype=bool), 0.5, (1.0, 2.0, 0.0))
REGIONS = regions_from_mapping({"regions": [
    {"name": "kitchen", "aliases": ["galley"], "polygon": [[2, 3], [6, 3], [6, 7], [2, 7]]},
    {"name": "lobby", "polygon": [[8, 3], [14, 3], [14, 10], [8, 10]]},
    {"name": "pantry", "polygon": [[6, 3], [7.5, 3], [7.5, 5], [6, 5]]},  # touches the kitchen
]}, "fixture")


def test_keepout_mask_reads_back_as_obstacles_and_regions(tmp_path: Path) -> None:
    out = exports.write_keepout_mask(tmp_path / "keepout.yaml", GRID, REGIONS, ["galley", "lobby"])
    masks = REGIONS.masks(GRID)
    zones = masks["kitchen"] | masks["lobby"]
    grid = load_map(out)
    assert grid.shape == GRID.shape and grid.resolution == GRID.resolution and grid.origin == GRID.origin
    np.testing.assert_array_equal(grid.occupancy, zones)
    values, meta = read_map_values(out)
    assert set(np.unique(values).tolist()) == {0, 100} and meta.mode == "scale"
    back = load_regions(out, GRID)
    assert back.names == ("lobby", "kitchen")  # zones numbered by their top-left cell: the lobby reaches higher
    for name in back.names:
        np.testing.assert_array_equal(back.masks(GRID)[name], masks[name])
    # Nav2's KeepoutFilter sees 254 (lethal) inside the zones and 0 elsewhere
    costs = exports.nav2_costs(values.astype(np.int16), "filter")
    np.testing.assert_array_equal(costs == exports.NAV2_LETHAL, zones)


def test_touching_regions_form_one_named_zone(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    out = exports.write_keepout_mask(tmp_path / "k.yaml", GRID, REGIONS, ["kitchen", "pantry"])
    assert "touch" in caplog.text
    back = load_regions(out)
    assert back.names == ("kitchen+pantry",)
    assert yaml.safe_load((tmp_path / "k.names.yaml").read_text()) == {"names": {1: "kitchen+pantry"}}


def test_keepout_mask_of_every_region_by_default(tmp_path: Path) -> None:
    out = exports.write_keepout_mask(tmp_path / "all.yaml", GRID, REGIONS)
    assert load_map(out).occupancy.sum() == sum(m.sum() for m in REGIONS.masks(GRID).values())


def test_keepout_mask_refuses_bad_input(tmp_path: Path) -> None:
    with pytest.raises(RegionError, match="unknown place 'garage'"):
        exports.write_keepout_mask(tmp_path / "k.yaml", GRID, REGIONS, ["garage"])
    with pytest.raises(ParameterError, match="names is empty"):
        exports.write_keepout_mask(tmp_path / "k.yaml", GRID, REGIONS, [])
    with pytest.raises(ParameterError, match=r"must end in \.yaml"):
        exports.write_keepout_mask(tmp_path / "k.pgm", GRID, REGIONS)
    off_map = regions_from_mapping({"regions": [{"name": "yard", "polygon": [[50, 50], [60, 50], [60, 60]]}]}, "x")
    with pytest.raises(RegionError, match="region 'yard' covers no cell of the map"):
        exports.write_keepout_mask(tmp_path / "k.yaml", GRID, off_map)
    with pytest.raises(ParameterError, match="regions must be igprm Regions"):
        exports.write_keepout_mask(tmp_path / "k.yaml", GRID, {"kitchen": []})


def test_cost_filter_mask_of_a_composed_cost(tmp_path: Path) -> None:
    """A learned cost raised to 1 inside an avoided region, written with the existing Nav2
    mask writer, reads back with the region at the top non-lethal value and the rest as
    the learned cost."""
    rng = np.random.default_rng(0)
    learned = rng.uniform(0.0, 0.6, GRID.shape).astype(np.float32)
    avoid = REGIONS.masks(GRID, ["kitchen"])["kitchen"]
    composed = np.where(avoid, 1.0, learned).astype(np.float32)
    out = exports.write_nav2_mask(composed, GRID, tmp_path / "filter.yaml")
    back = exports.load_nav2_mask(out)
    assert np.all(back[avoid] == pytest.approx(0.99))
    np.testing.assert_allclose(back[~avoid], learned[~avoid], atol=0.005 + 1e-6)


def test_regions_geojson_with_a_path(tmp_path: Path) -> None:
    path = np.array([[1.5, 5.0], [15.0, 5.0]])  # along y = 5 m: through the kitchen, pantry and lobby
    doc = exports.regions_geojson(REGIONS, GRID, path)
    kinds = [(f["geometry"]["type"], f["properties"]["role"]) for f in doc["features"]]
    assert kinds == [("Polygon", "region")] * 3 + [("LineString", "path"), ("Point", "start"), ("Point", "goal")]
    line = doc["features"][3]
    assert line["properties"]["regions_entered"] == ["kitchen", "lobby", "pantry"]
    assert line["properties"]["length_m"] == pytest.approx(13.5)
    file = tmp_path / "plan.geojson"
    file.write_text(json.dumps(doc), encoding="utf-8")
    assert load_regions(file, GRID) == REGIONS  # the path features are skipped


def test_regions_entered_misses_regions_off_the_path() -> None:
    path = np.array([[1.5, 11.0], [15.0, 11.0]])  # y = 11 m: above every region
    assert exports.regions_entered(path, GRID, REGIONS) == []
    doc = exports.regions_geojson(REGIONS, None, path)
    assert "regions_entered" not in doc["features"][3]["properties"]
