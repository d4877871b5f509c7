"""Named regions: every file format read and round-tripped, Grid-aligned masks, name lookup,
and one test per validation rule (each names the bad entry)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import igprm
from igprm.errors import IgprmError, RegionError
from igprm.grid import Grid
from igprm.regions import Region, Regions, load_regions, regions_from_masks, save_regions
from igprm.regions.geometry import mask_outline, parts_mask

# A 30 x 20 px map at 0.5 m/px whose lower-left corner sits at (1, 2) m: it spans
# x 1..16 m and y 2..12 m.
GRID = Grid(np.zeros((20, 30), dtype=bool), 0.5, (1.0, 2.0, 0.0))
KITCHEN = [[2.0, 3.0], [6.0, 3.0], [6.0, 7.0], [2.0, 7.0]]          # 4 x 4 m: 8 x 8 cells
LOBBY = [[8.0, 3.0], [14.0, 3.0], [14.0, 10.0], [8.0, 10.0]]        # 6 x 7 m with a 2 x 2 m hole
LOBBY_HOLE = [[10.0, 5.0], [12.0, 5.0], [12.0, 7.0], [10.0, 7.0]]
DOC = {"regions": [
    {"name": "Kitchen", "aliases": ["galley", "break room"], "polygon": KITCHEN},
    {"name": "lobby", "polygon": LOBBY, "holes": [LOBBY_HOLE]},
    {"name": "east wing", "polygons": [{"polygon": [[1.5, 8.0], [3.0, 8.0], [3.0, 11.0]]},
                                       {"polygon": [[4.0, 8.0], [7.0, 8.0], [7.0, 11.5], [4.0, 11.5]]}]},
]}


def write_yaml(tmp_path: Path, doc: object, name: str = "rooms.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def reference_mask(polygon: list[list[float]], grid: Grid) -> np.ndarray:
    """Cell-centre-in-polygon by a plain loop (the rectangle case), for comparison."""
    xs, ys = np.array(polygon)[:, 0], np.array(polygon)[:, 1]
    out = np.zeros(grid.shape, dtype=bool)
    for r in range(grid.height):
        for c in range(grid.width):
            x, y = grid.pixel_to_world(np.array([c + 0.5, r + 0.5]))
            out[r, c] = xs.min() < x < xs.max() and ys.min() < y < ys.max()
    return out


@pytest.fixture()
def rooms(tmp_path: Path) -> Regions:
    return load_regions(write_yaml(tmp_path, DOC), GRID)


# ------------------------------------------------------------------ reading YAML
def test_yaml_regions_read_in_order_with_aliases(rooms: Regions) -> None:
    assert rooms.names == ("Kitchen", "lobby", "east wing")
    assert rooms.place_names() == {"Kitchen": ("galley", "break room"), "lobby": (), "east wing": ()}
    assert rooms.get("Kitchen").polygon.tolist() == KITCHEN
    assert rooms.get("lobby").polygon is None  # it has a hole
    assert len(rooms.get("east wing").parts) == 2


def test_public_name_is_exported_lazily() -> None:
    assert igprm.load_regions is load_regions
    assert issubclass(igprm.RegionError, igprm.IgprmError)


@pytest.mark.parametrize("query", ["kitchen", "KITCHEN", "  Kitchen ", "Galley", "break_room", "Break-Room",
                                   "break   room"])
def test_lookup_ignores_case_spacing_and_uses_aliases(rooms: Regions, query: str) -> None:
    assert rooms.get(query).name == "Kitchen"
    assert query in rooms


def test_unknown_name_lists_the_known_ones(rooms: Regions) -> None:
    with pytest.raises(RegionError, match="unknown place 'server room'.*Kitchen, lobby, east wing"):
        rooms.get("server room")
    assert "server room" not in rooms


# ------------------------------------------------------------------ masks
def test_masks_follow_cell_centres(rooms: Regions) -> None:
    masks = rooms.masks(GRID)
    assert set(masks) == {"Kitchen", "lobby", "east wing"}
    assert all(m.shape == GRID.shape and m.dtype == bool for m in masks.values())
    np.testing.assert_array_equal(masks["Kitchen"], reference_mask(KITCHEN, GRID))
    assert masks["Kitchen"].sum() == 64
    lobby = reference_mask(LOBBY, GRID) & ~reference_mask(LOBBY_HOLE, GRID)
    np.testing.assert_array_equal(masks["lobby"], lobby)
    assert masks["lobby"].sum() == 12 * 14 - 16
    # the kitchen spans x 2..6 m = columns 2..9 and y 3..7 m = rows 10..17 (row 0 at the top)
    rows, cols = np.nonzero(masks["Kitchen"])
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (10, 17, 2, 9)


def test_masks_of_selected_names(rooms: Regions) -> None:
    assert list(rooms.masks(GRID, ["galley"])) == ["Kitchen"]


def test_rotated_map_frame_masks_the_same_cells() -> None:
    """A map whose origin is rotated by 90 degrees: a region given in that map's world frame
    covers the cells it should (checked through pixel_to_world of the cell centres)."""
    grid = Grid(np.zeros((10, 12), dtype=bool), 1.0, (5.0, -3.0, np.pi / 2))
    corners_px = np.array([[2.0, 1.0], [7.0, 1.0], [7.0, 6.0], [2.0, 6.0]])
    region = Region("room", (), ((grid.pixel_to_world(corners_px), ()),))
    mask = region.mask(grid)
    expected = np.zeros(grid.shape, dtype=bool)
    expected[1:6, 2:7] = True
    np.testing.assert_array_equal(mask, expected)


def test_raster_footprint_resamples_to_a_finer_grid() -> None:
    coarse = np.zeros((4, 6), dtype=bool)
    coarse[1:3, 2:5] = True
    regions = regions_from_masks({"lab": coarse}, Grid(np.zeros((4, 6), bool), 1.0, (0.0, 0.0, 0.0)))
    fine = Grid(np.zeros((8, 12), dtype=bool), 0.5, (0.0, 0.0, 0.0))
    np.testing.assert_array_equal(regions.masks(fine)["lab"], np.kron(coarse, np.ones((2, 2), dtype=bool)))


# ------------------------------------------------------------------ round trips
def test_yaml_geojson_yaml_round_trip_is_exact(rooms: Regions, tmp_path: Path) -> None:
    back = load_regions(save_regions(rooms, tmp_path / "rooms.geojson"), GRID)
    assert back == rooms
    again = load_regions(save_regions(back, tmp_path / "again.yaml"), GRID)
    assert again == rooms
    assert Regions(tuple(r for r in rooms if r.name != "lobby")) != rooms


def test_geojson_document_shape(rooms: Regions) -> None:
    doc = rooms.to_geojson(GRID)
    assert doc["type"] == "FeatureCollection" and len(doc["features"]) == 3
    kitchen, lobby, wing = doc["features"]
    assert kitchen["geometry"]["type"] == "Polygon"
    ring = kitchen["geometry"]["coordinates"][0]
    assert ring[0] == ring[-1] and len(ring) == 5  # closed as RFC 7946 asks
    assert kitchen["properties"]["name"] == "Kitchen"
    assert kitchen["properties"]["aliases"] == ["galley", "break room"]
    assert kitchen["properties"]["area_m2"] == pytest.approx(16.0)
    assert kitchen["properties"]["cells"] == 64
    assert len(lobby["geometry"]["coordinates"]) == 2  # outline and hole
    assert lobby["properties"]["area_m2"] == pytest.approx(42.0 - 4.0)
    assert wing["geometry"]["type"] == "MultiPolygon"
    json.dumps(doc)


def write_labels(tmp_path: Path, labels: np.ndarray, table: dict, *, bits: int = 8) -> Path:
    image = tmp_path / "rooms.png"
    arr = labels.astype(np.uint8 if bits == 8 else np.uint16)
    Image.fromarray(arr).save(image)
    table_path = tmp_path / "rooms.labels.yaml"
    table_path.write_text(yaml.safe_dump(table), encoding="utf-8")
    return table_path


def label_fixture() -> np.ndarray:
    labels = np.zeros(GRID.shape, dtype=np.int64)
    labels[2:8, 3:12] = 1
    labels[10:18, 15:28] = 2
    labels[12:15, 18:22] = 0   # a hole in region 2
    labels[0, 0] = 9           # unnamed label: ignored
    return labels


@pytest.mark.parametrize("bits", [8, 16])
def test_label_image_reads_named_labels(tmp_path: Path, bits: int) -> None:
    labels = label_fixture()
    table = write_labels(tmp_path, labels, {"labels": {1: "kitchen", 2: {"name": "lobby", "aliases": ["hall"]}}},
                         bits=bits)
    for path in (table, tmp_path / "rooms.png"):  # either file names the pair
        regions = load_regions(path, GRID)
        assert regions.place_names() == {"kitchen": (), "lobby": ("hall",)}
        masks = regions.masks(GRID)
        np.testing.assert_array_equal(masks["kitchen"], labels == 1)
        np.testing.assert_array_equal(masks["lobby"], labels == 2)


def test_label_image_with_its_own_placement_needs_no_grid(tmp_path: Path) -> None:
    labels = label_fixture()
    table = write_labels(tmp_path, labels, {"labels": {1: "kitchen"}, "resolution": 0.5, "origin": [1.0, 2.0, 0.0]})
    regions = load_regions(table)
    np.testing.assert_array_equal(regions.masks(GRID)["kitchen"], labels == 1)


def test_label_image_round_trips_through_geojson_and_yaml(tmp_path: Path) -> None:
    labels = label_fixture()
    table = write_labels(tmp_path, labels, {"labels": {1: "kitchen", 2: "lobby"}})
    regions = load_regions(table, GRID)
    for name in ("back.geojson", "back.yaml"):
        back = load_regions(save_regions(regions, tmp_path / name), GRID)
        assert back.names == regions.names
        for key, mask in back.masks(GRID).items():
            np.testing.assert_array_equal(mask, regions.masks(GRID)[key], err_msg=f"{name}: {key}")
    lobby = regions.to_geojson()["features"][1]
    assert len(lobby["geometry"]["coordinates"]) == 2 and lobby["properties"]["source"] == "labels"


masks_2d = st.integers(3, 12).flatmap(
    lambda h: st.integers(3, 12).flatmap(
        lambda w: st.lists(st.booleans(), min_size=h * w, max_size=h * w).map(
            lambda v: np.array(v, dtype=bool).reshape(h, w))))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(masks_2d)
def test_outline_of_any_mask_gives_the_mask_back(mask: np.ndarray) -> None:
    """The outline between cell centres reproduces every mask exactly, holes and diagonal
    contacts included, and every outline passes the polygon checks when read back."""
    grid = Grid(np.zeros(mask.shape, dtype=bool), 0.25, (-1.0, 3.0, 0.0))
    if not mask.any():
        assert mask_outline(mask) == []
        return
    region = regions_from_masks({"zone": mask}, grid)
    doc = region.to_geojson()
    from igprm.regions.vector import regions_from_geojson

    back = regions_from_geojson(json.loads(json.dumps(doc)), "outline")
    np.testing.assert_array_equal(back.masks(grid)["zone"], mask)
    np.testing.assert_array_equal(parts_mask(region.get("zone").world_parts(), grid), mask)


def write_keepout(tmp_path: Path, lethal: np.ndarray, names: dict | None = None) -> Path:
    pixels = np.where(lethal, 0, 254).astype(np.uint8)
    Image.fromarray(pixels).save(tmp_path / "keepout.pgm")
    meta = {"image": "keepout.pgm", "mode": "trinary", "resolution": 0.5, "origin": [1.0, 2.0, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    path = tmp_path / "keepout.yaml"
    path.write_text(yaml.safe_dump(meta), encoding="utf-8")
    if names is not None:
        (tmp_path / "keepout.names.yaml").write_text(yaml.safe_dump({"names": names}), encoding="utf-8")
    return path


def keepout_fixture() -> np.ndarray:
    lethal = np.zeros(GRID.shape, dtype=bool)
    lethal[1:4, 20:25] = True     # component 1 (first cell in row 1)
    lethal[5:9, 2:6] = True       # component 2
    lethal[9, 6] = True           # touches component 2 diagonally: same zone
    lethal[15:18, 10:20] = True   # component 3
    return lethal


def test_keepout_mask_components_become_numbered_regions(tmp_path: Path) -> None:
    lethal = keepout_fixture()
    regions = load_regions(write_keepout(tmp_path, lethal), GRID)
    assert regions.names == ("keepout_1", "keepout_2", "keepout_3")
    masks = regions.masks(GRID)
    assert masks["keepout_1"][1:4, 20:25].all() and masks["keepout_1"].sum() == 15
    assert masks["keepout_2"][9, 6] and masks["keepout_2"].sum() == 17
    np.testing.assert_array_equal(masks["keepout_1"] | masks["keepout_2"] | masks["keepout_3"], lethal)


def test_keepout_mask_names_table(tmp_path: Path) -> None:
    path = write_keepout(tmp_path, keepout_fixture(), {1: "server room", 3: {"name": "lab", "aliases": ["robot lab"]}})
    regions = load_regions(path, GRID)
    assert regions.place_names() == {"server room": (), "keepout_2": (), "lab": ("robot lab",)}
    back = load_regions(save_regions(regions, tmp_path / "zones.geojson"), GRID)
    for key, mask in back.masks(GRID).items():
        np.testing.assert_array_equal(mask, regions.masks(GRID)[key])


# ------------------------------------------------------------------ validation
def bad(tmp_path: Path, regions: list, match: str, grid: Grid | None = GRID) -> None:
    with pytest.raises(RegionError, match=match) as info:
        load_regions(write_yaml(tmp_path, {"regions": regions}), grid)
    assert isinstance(info.value, IgprmError)
    assert "\n" not in str(info.value).strip()


def test_malformed_yaml(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("regions: [ {name: kitchen, polygon: [[0, 0], [1, 0]\n", encoding="utf-8")
    with pytest.raises(RegionError, match="bad.yaml: malformed YAML"):
        load_regions(path)


def test_malformed_geojson(tmp_path: Path) -> None:
    path = tmp_path / "bad.geojson"
    path.write_text('{"type": "FeatureCollection", "features": [', encoding="utf-8")
    with pytest.raises(RegionError, match="malformed GeoJSON"):
        load_regions(path)
    path.write_text(json.dumps({"type": "Feature"}), encoding="utf-8")
    with pytest.raises(RegionError, match="must be a FeatureCollection"):
        load_regions(path)
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [KITCHEN]}}]}))
    with pytest.raises(RegionError, match="feature 0: a region feature needs properties.name"):
        load_regions(path)


@pytest.mark.parametrize("text", ["", "# nothing\n", "regions: []\n", "regions:\n"])
def test_empty_regions_file(tmp_path: Path, text: str) -> None:
    path = tmp_path / "empty.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(RegionError, match="empty.yaml: .*(defines no regions|is empty)"):
        load_regions(path)


def test_geojson_without_polygons_defines_no_regions(tmp_path: Path) -> None:
    path = tmp_path / "points.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [1, 2]}}]}))
    with pytest.raises(RegionError, match="defines no regions"):
        load_regions(path)


def test_fewer_than_three_points(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "kitchen", "polygon": [[2, 3], [4, 3], [2, 3]]}],
        r"region 0 \('kitchen'\): a polygon needs at least 3 distinct points, got 2")


def test_degenerate_polygon(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "ok", "polygon": KITCHEN},
                   {"name": "line", "polygon": [[2, 3], [4, 4], [6, 5], [3, 3.5]]}],
        r"region 1 \('line'\): polygon is degenerate")


def test_self_intersecting_polygon(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "bowtie", "polygon": [[2, 3], [6, 7], [6, 3], [2, 7]]}],
        r"'bowtie'\): polygon intersects itself \(edge 0 meets edge 2\)")


def test_polygon_touching_itself(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "pinch", "polygon": [[2, 3], [6, 3], [4, 5], [6, 7], [2, 7], [4, 5]]}],
        r"'pinch'\): polygon intersects itself")


def test_hole_outside_its_polygon(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "lobby", "polygon": LOBBY, "holes": [KITCHEN]}], r"'lobby'\): hole 0 lies outside")
    crossing = [[7.0, 4.0], [9.0, 4.0], [9.0, 5.0], [7.0, 5.0]]
    bad(tmp_path, [{"name": "lobby", "polygon": LOBBY, "holes": [crossing]}],
        r"'lobby'\): the outline crosses or touches hole 0")


@pytest.mark.parametrize("point", [[float("nan"), 3.0], [2.0, float("inf")], ["x", 3], [True, 3], [1, 2, 3]])
def test_non_finite_or_non_numeric_coordinates(tmp_path: Path, point: list) -> None:
    polygon = [[2, 3], [6, 3], point, [2, 7]]
    with pytest.raises(RegionError, match=r"region 0 \('kitchen'\): point 2"):
        from igprm.regions.vector import regions_from_mapping

        regions_from_mapping({"regions": [{"name": "kitchen", "polygon": polygon}]}, "rooms.yaml")


def test_polygon_outside_the_map(tmp_path: Path) -> None:
    bad(tmp_path, [{"name": "kitchen", "polygon": KITCHEN},
                   {"name": "yard", "polygon": [[10, 8], [20, 8], [20, 11], [10, 11]]}],
        r"region 'yard': point 1 \(20, 8\) lies outside the map \(x 1..16 m, y 2..12 m\)")
    # without the map the same file reads
    assert load_regions(tmp_path / "rooms.yaml").names == ("kitchen", "yard")


def test_region_covering_no_cell(tmp_path: Path) -> None:
    tiny = [[2.0, 3.0], [2.1, 3.0], [2.1, 3.1]]
    bad(tmp_path, [{"name": "closet", "polygon": tiny}], r"region 'closet' covers no cell of the map")


@pytest.mark.parametrize("regions, match", [
    ([{"name": "kitchen", "polygon": KITCHEN}, {"name": "Kitchen", "polygon": LOBBY}],
     r"region 'Kitchen': name 'Kitchen' is already used by region 'kitchen'"),
    ([{"name": "kitchen", "polygon": KITCHEN}, {"name": "lobby", "aliases": ["KITCHEN"], "polygon": LOBBY}],
     r"region 'lobby': alias 'KITCHEN' is already used by region 'kitchen'"),
    ([{"name": "kitchen", "aliases": ["galley", "Galley"], "polygon": KITCHEN}],
     r"alias 'Galley' repeats one of its own names"),
])
def test_duplicate_names_and_aliases(tmp_path: Path, regions: list, match: str) -> None:
    bad(tmp_path, regions, match)


@pytest.mark.parametrize("entry, match", [
    ({"polygon": KITCHEN}, r"region 0: no 'name'"),
    ({"name": "  ", "polygon": KITCHEN}, "name must not be empty"),
    ({"name": 3, "polygon": KITCHEN}, "name must be a string"),
    ({"name": "kitchen"}, "exactly one of 'polygon' or 'polygons'"),
    ({"name": "kitchen", "polgon": KITCHEN}, "unknown key.*polgon"),
    ({"name": "kitchen", "polygon": "square"}, "polygon must be a list"),
    ({"name": "kitchen", "polygon": KITCHEN, "aliases": [""]}, "alias 0: a region name must not be empty"),
])
def test_malformed_entries_are_named(tmp_path: Path, entry: dict, match: str) -> None:
    bad(tmp_path, [entry], match, grid=None)


def test_label_image_of_another_size(tmp_path: Path) -> None:
    labels = np.zeros((10, 30), dtype=np.int64)
    labels[2:5, 2:5] = 1
    table = write_labels(tmp_path, labels, {"labels": {1: "kitchen"}})
    with pytest.raises(RegionError, match=r"label image rooms.png is 30x10 px, the map is 30x20 px"):
        load_regions(table, GRID)


def test_label_table_problems(tmp_path: Path) -> None:
    labels = label_fixture()
    with pytest.raises(RegionError, match=r"label 3 \('lab'\) has no pixels"):
        load_regions(write_labels(tmp_path, labels, {"labels": {1: "kitchen", 3: "lab"}}), GRID)
    with pytest.raises(RegionError, match=r"labels key 'one' is not a whole number"):
        load_regions(write_labels(tmp_path, labels, {"labels": {"one": "kitchen"}}), GRID)
    with pytest.raises(RegionError, match="pass the map"):
        load_regions(write_labels(tmp_path, labels, {"labels": {1: "kitchen"}}))
    (tmp_path / "rooms.labels.yaml").unlink()
    with pytest.raises(RegionError, match="needs its names table rooms.labels.yaml"):
        load_regions(tmp_path / "rooms.png", GRID)


def test_keepout_problems(tmp_path: Path) -> None:
    with pytest.raises(RegionError, match="has no lethal cells"):
        load_regions(write_keepout(tmp_path, np.zeros(GRID.shape, dtype=bool)))
    with pytest.raises(RegionError, match=r"names component\(s\) 7, but the mask has 3"):
        load_regions(write_keepout(tmp_path, keepout_fixture(), {7: "lab"}))


def test_unknown_files(tmp_path: Path) -> None:
    with pytest.raises(RegionError, match="regions file not found"):
        load_regions(tmp_path / "missing.yaml")
    other = tmp_path / "rooms.txt"
    other.write_text("kitchen", encoding="utf-8")
    with pytest.raises(RegionError, match="unknown regions file type .txt"):
        load_regions(other)
    with pytest.raises(RegionError, match="not a regions file"):
        load_regions(write_yaml(tmp_path, {"rooms": []}))


coords = st.floats(-50, 50, allow_nan=False, allow_infinity=False)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=3, max_size=9))
def test_any_accepted_polygon_is_simple(points: list[tuple[float, float]]) -> None:
    """Whatever the check accepts has positive area and a mask equal to matplotlib's
    containment of the cell centres; whatever it refuses raises RegionError."""
    from matplotlib.path import Path as MplPath

    from igprm.regions.geometry import parse_ring, signed_area

    try:
        ring = parse_ring([list(p) for p in points], "hyp")
    except RegionError:
        return
    assert abs(signed_area(ring)) > 0
    grid = Grid(np.zeros((26, 26), dtype=bool), 4.0, (-52.0 + 0.137, -52.0 + 0.291, 0.0))  # no centre on a vertex
    mask = Region("r", (), ((ring, ()),)).mask(grid)
    rows, cols = np.indices(grid.shape)
    centres = grid.pixel_to_world(np.column_stack([cols.ravel() + 0.5, rows.ravel() + 0.5]))
    np.testing.assert_array_equal(mask.ravel(), MplPath(ring).contains_points(centres))


# ------------------------------------------------------------------ bundled regions files
BUNDLED = ("willow-full", "willow-full-0.05", "avz5floor_plan", "avz")


@pytest.mark.parametrize("map_name", BUNDLED)
def test_bundled_regions_lie_on_free_space_of_their_maps(map_name: str) -> None:
    from igprm.mapio import bundled_map_path, load_map
    from igprm.regions import bundled_regions_path

    grid = load_map(bundled_map_path(map_name))
    path = bundled_regions_path(map_name)
    assert path is not None and path.parent.name == "regions"
    regions = load_regions(path, grid)  # checked: on the map, covering cells
    assert len(regions) >= 5
    for name, mask in regions.masks(grid).items():
        free = (mask & ~grid.occupancy).sum() / mask.sum()
        assert free >= 0.75, f"{map_name}: region {name!r} is only {free:.0%} free space"


def test_bundled_regions_are_not_listed_as_maps() -> None:
    from igprm.mapio import bundled_maps
    from igprm.regions import bundled_regions_path

    assert not any("regions" in name for name in bundled_maps())
    assert bundled_regions_path("rilo") is None


@pytest.mark.parametrize("corridor", ["south corridor", "west corridor", "north corridor"])
def test_willow_courtyard_corridors_each_have_a_detour(corridor: str) -> None:
    """With one of the corridors round the courtyard blocked, the free cells just beyond its
    two ends are still connected: "avoid the <corridor>" can go round another way. (The
    east corridor is a spur, open at its north end only.)"""
    from scipy import ndimage

    from igprm.mapio import bundled_map_path, load_map
    from igprm.regions import bundled_regions_path

    grid = load_map(bundled_map_path("willow-full"))
    regions = load_regions(bundled_regions_path("willow-full"), grid)
    mask = regions.masks(grid)[corridor]
    free = ~grid.occupancy & ~mask
    labels, _ = ndimage.label(free)
    rows, cols = np.nonzero(mask)
    r_mid, c_mid = int(np.median(rows)), int(np.median(cols))
    if np.ptp(rows) > np.ptp(cols):  # vertical: the ends are above and below
        windows = [labels[rows.min() - 6:rows.min(), c_mid - 4:c_mid + 5],
                   labels[rows.max() + 1:rows.max() + 7, c_mid - 4:c_mid + 5]]
    else:
        windows = [labels[r_mid - 4:r_mid + 5, cols.min() - 6:cols.min()],
                   labels[r_mid - 4:r_mid + 5, cols.max() + 1:cols.max() + 7]]
    beyond = [set(w[w > 0].tolist()) for w in windows]
    assert beyond[0] and beyond[1], f"{corridor}: no free cells just beyond an end"
    assert beyond[0] & beyond[1], f"{corridor}: its two ends are not connected around it"


@settings(max_examples=60)
@given(st.integers(3, 10), st.integers(0, 2**31))
def test_polygon_masks_equal_matplotlibs_point_test(n: int, seed: int) -> None:
    """Off the outline the scanline rasteriser gives the cells matplotlib's
    Path.contains_points gives."""
    from matplotlib.path import Path as MplPath

    from igprm.regions.geometry import _ring_mask

    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    ring = np.c_[22.1 + rng.uniform(2, 20, n) * np.cos(ang), 22.3 + rng.uniform(2, 20, n) * np.sin(ang)]
    gx, gy = np.meshgrid(np.arange(45) + 0.5, np.arange(45) + 0.5)
    want = MplPath(ring).contains_points(np.c_[gx.ravel(), gy.ravel()]).reshape(45, 45)
    assert np.array_equal(_ring_mask(ring, slice(0, 45), slice(0, 45)), want)


@pytest.mark.parametrize("clockwise", [False, True])
def test_centres_on_the_outline_fall_inside_on_the_right_and_bottom_edges(clockwise: bool) -> None:
    """A rectangle whose sides run through cell centres takes the half-open box
    (x0, x1] x (y0, y1] in pixels, whatever the vertex order."""
    from igprm.regions.geometry import _ring_mask

    ring = np.array([[2.5, 2.5], [5.5, 2.5], [5.5, 5.5], [2.5, 5.5]])
    got = _ring_mask(ring[::-1] if clockwise else ring, slice(0, 8), slice(0, 8))
    want = np.zeros((8, 8), dtype=bool)
    want[3:6, 3:6] = True  # centres 3.5, 4.5, 5.5 on both axes
    assert np.array_equal(got, want)
