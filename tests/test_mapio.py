"""Tests for igprm.mapio and igprm.costmap: map_server reading, saving, cost maps, hashing,
bundled maps."""

from __future__ import annotations

import logging
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from igprm import mapio
from igprm.costmap import check_cost_map
from igprm.errors import CostMapError, IgprmError, MapError, ParameterError
from igprm.grid import Grid


# ------------------------------------------------------------------------------ helpers
def write_yaml(path: Path, **fields) -> Path:
    path.write_text(yaml.safe_dump(fields, sort_keys=False), encoding="utf-8")
    return path


def map_yaml(folder: Path, image_name: str, **over) -> Path:
    fields = {"image": image_name, "resolution": 0.05, "origin": [1.0, -2.0, 0.0], "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196}
    fields.update(over)
    return write_yaml(folder / "map.yaml", **fields)


def write_p5(path: Path, arr: np.ndarray, maxval: int = 255) -> Path:
    h, w = arr.shape
    data = arr.astype(">u2").tobytes() if maxval > 255 else arr.astype(np.uint8).tobytes()
    path.write_bytes(b"P5\n# a comment\n%d %d\n%d\n" % (w, h, maxval) + data)
    return path


def write_p2(path: Path, arr: np.ndarray, maxval: int = 255) -> Path:
    h, w = arr.shape
    body = "\n".join(" ".join(str(int(v)) for v in row) for row in arr)
    path.write_text(f"P2\n# comment line\n{w} {h}\n# another\n{maxval}\n{body}\n")
    return path


def reference_cell(channels: list[int], has_alpha: bool, maxval: int, mode: str, negate: bool,
                   occ_th: float, free_th: float) -> int:
    """One pixel, written the way the C++ loops read (ROS 1 image_loader.cpp / Nav2 map_io.cpp
    up to Jazzy): channels are R, G, B[, A] (a grey pixel is R = G = B)."""
    rgb = channels[:3]
    alpha = channels[3] if has_alpha else maxval
    avg_over = rgb + [alpha] if (mode == "trinary" and has_alpha) else rgb
    avg = sum(avg_over) / len(avg_over)
    if mode == "raw":
        v = math.floor(avg / maxval * 255 + 0.5)
        return v if 0 <= v <= 100 else -1
    p = avg / maxval if negate else (maxval - avg) / maxval
    if mode == "scale" and has_alpha and alpha != maxval:
        return -1
    if p > occ_th:
        return 100
    if p < free_th:
        return 0
    if mode == "trinary":
        return -1
    return int(np.rint((p - free_th) / (occ_th - free_th) * 100.0))


def assert_error(exc_type, fragment: str, func, *args, **kwargs):
    with pytest.raises(exc_type) as info:
        func(*args, **kwargs)
    assert fragment in str(info.value), str(info.value)
    assert isinstance(info.value, IgprmError)
    return info.value


# ----------------------------------------------------------- map_server interpretation
def test_trinary_grey_values_follow_the_thresholds():
    px = np.array([[0, 89, 90, 204, 205, 206, 254, 255]], dtype=np.uint8)
    # p = (255 - x) / 255: 1.0, 0.651, 0.647, 0.2, 0.196078, 0.192, 0.0039, 0
    got = mapio.map_server_values(px)
    assert got.tolist() == [[100, 100, -1, -1, -1, 0, 0, 0]]
    # rilo.yaml's free_thresh 0.25 turns map_saver's 205 ("unknown") into free
    assert mapio.map_server_values(px, free_thresh=0.25).tolist() == [[100, 100, -1, 0, 0, 0, 0, 0]]


def test_thresholds_are_strict_and_p_is_computed_as_the_wiki_writes_it():
    # x = 102: p = 153/255 == 0.6 exactly -> not "> 0.6" -> unknown
    px = np.array([[102, 101]], dtype=np.uint8)
    assert mapio.map_server_values(px, occupied_thresh=0.6).tolist() == [[-1, 100]]
    # x = 204: (255 - 204) / 255 == 0.2 (ROS 1 / wiki formula) -> not "< 0.2" -> unknown;
    # 1 - 204/255 would give 0.19999999999999996 and call it free
    px = np.array([[204, 205]], dtype=np.uint8)
    assert mapio.map_server_values(px, free_thresh=0.2).tolist() == [[-1, 0]]


def test_negate_swaps_black_and_white():
    px = np.array([[0, 50, 255]], dtype=np.uint8)
    assert mapio.map_server_values(px, negate=True).tolist() == [[0, -1, 100]]


def test_trinary_averages_alpha_in_and_scale_marks_transparency_unknown():
    grey_opaque = np.array([[[205, 205, 205, 255]]], dtype=np.uint8)
    # (3 * 205 + 255) / 4 = 217.5 -> p = 0.147 < 0.196: free in trinary (map_server's rule)
    assert mapio.map_server_values(grey_opaque).tolist() == [[0]]
    # scale ignores alpha in the mean: p = 0.196 lies between the thresholds -> 0 after rint
    assert mapio.map_server_values(grey_opaque, mode="scale").tolist() == [[0]]
    half = np.array([[[0, 0, 0, 254]]], dtype=np.uint8)
    assert mapio.map_server_values(half, mode="scale").tolist() == [[-1]]
    assert mapio.map_server_values(half).tolist() == [[100]]  # (0+0+0+254)/4 -> p = 0.75


def test_scale_in_between_formula():
    # x = 128: p = 127/255 = 0.498 -> rint((0.498 - 0.196) / 0.454 * 100) = 67
    px = np.array([[128]], dtype=np.uint8)
    expected = int(np.rint((127 / 255 - 0.196) / (0.65 - 0.196) * 100))
    assert mapio.map_server_values(px, mode="scale").tolist() == [[expected]]
    assert expected == 67


def test_raw_passes_values_and_ignores_negate():
    px = np.array([[0, 1, 50, 100, 101, 205, 255]], dtype=np.uint8)
    want = [[0, 1, 50, 100, -1, -1, -1]]
    assert mapio.map_server_values(px, mode="raw").tolist() == want
    assert mapio.map_server_values(px, mode="raw", negate=True).tolist() == want


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_values_match_a_per_pixel_reference(data):
    channels = data.draw(st.sampled_from([1, 2, 3, 4]))
    dtype = data.draw(st.sampled_from([np.uint8, np.uint16]))
    maxval = 255 if dtype == np.uint8 else 65535
    shape = (data.draw(st.integers(1, 5)), data.draw(st.integers(1, 5)))
    full = shape if channels == 1 else (*shape, channels)
    px = data.draw(arrays(dtype, full, elements=st.integers(0, maxval)))
    mode = data.draw(st.sampled_from(mapio.MODES))
    negate = data.draw(st.booleans())
    free = data.draw(st.floats(0.0, 0.6))
    occ = data.draw(st.floats(free + 0.01, 1.0))
    got = mapio.map_server_values(px, mode=mode, negate=negate, occupied_thresh=occ,
                                  free_thresh=free)
    flat = px.reshape(shape[0], shape[1], channels)
    for r in range(shape[0]):
        for c in range(shape[1]):
            ch = [int(v) for v in flat[r, c]]
            rgba = {1: ch * 3, 2: ch[:1] * 3 + ch[1:], 3: ch, 4: ch}[channels]
            want = reference_cell(rgba, channels in (2, 4), maxval, mode, negate, occ, free)
            assert got[r, c] == want, (ch, mode, negate, occ, free)


# ----------------------------------------------------------------------- image formats
def test_p2_and_p5_read_alike(tmp_path):
    arr = np.array([[0, 254, 205], [255, 100, 30]], dtype=np.uint8)
    g5 = mapio.load_map(write_p5(tmp_path / "a.pgm", arr))
    g2 = mapio.load_map(write_p2(tmp_path / "b.pgm", arr))
    np.testing.assert_array_equal(g5.occupancy, g2.occupancy)
    np.testing.assert_array_equal(g5.layers["unknown"], g2.layers["unknown"])
    assert g5.occupancy.tolist() == [[True, False, True], [False, True, True]]
    assert g5.layers["unknown"].tolist() == [[0, 0, 1], [0, 1, 0]]
    assert (g5.resolution, g5.origin) == (1.0, (0.0, 0.0, 0.0))


def test_sixteen_bit_pgm(tmp_path):
    arr = np.array([[0, 65535, 50000, 20000]], dtype=np.uint16)
    # p = 1, 0, 0.237 (unknown), 0.695 (occupied)
    for writer in (write_p5, write_p2):
        path = writer(tmp_path / f"m16_{writer.__name__}.pgm", arr, maxval=65535)
        values, _ = mapio.read_map_values(path)
        assert values.tolist() == [[100, 0, -1, 100]]


def test_sixteen_bit_pgm_with_small_maxval_scales_by_maxval(tmp_path):
    arr = np.array([[0, 1000, 500, 100]], dtype=np.uint16)  # p = 1, 0, 0.5, 0.9
    values, _ = mapio.read_map_values(write_p5(tmp_path / "m.pgm", arr, maxval=1000))
    assert values.tolist() == [[100, 0, -1, 100]]


def test_rgba_png_in_trinary_and_scale(tmp_path):
    px = np.array([[[0, 0, 0, 255], [255, 255, 255, 255],
                    [205, 205, 205, 255], [128, 128, 128, 0]]],
                  dtype=np.uint8)
    Image.fromarray(px, "RGBA").save(tmp_path / "m.png")
    tri = mapio.load_map(map_yaml(tmp_path, "m.png"))
    # trinary: alpha averaged in -> the opaque 205 grey is free; (3*128 + 0)/4 = 96 -> p=0.62
    assert tri.occupancy.tolist() == [[True, False, False, True]]
    assert tri.layers["unknown"].tolist() == [[0, 0, 0, 1]]
    scale = mapio.load_map(map_yaml(tmp_path, "m.png", mode="scale"), unknown_is_obstacle=False)
    values, _ = mapio.read_map_values(tmp_path / "map.yaml")
    assert values.tolist() == [[100, 0, 0, -1]]
    assert scale.occupancy.tolist() == [[True, False, False, False]]
    assert scale.layers["unknown"].tolist() == [[0, 0, 0, 1]]


def test_rgb_and_palette_pngs_average_the_channels(tmp_path):
    rgb = np.array([[[255, 0, 0], [250, 250, 255], [0, 0, 30]]], dtype=np.uint8)
    Image.fromarray(rgb, "RGB").save(tmp_path / "rgb.png")
    # means 85 (p = 0.667: occupied), 251.7 (free), 10 (occupied)
    assert mapio.read_map_values(tmp_path / "rgb.png")[0].tolist() == [[100, 0, 100]]
    pal = Image.fromarray(rgb, "RGB").convert("P", palette=Image.Palette.ADAPTIVE)
    pal.save(tmp_path / "pal.png")
    with Image.open(tmp_path / "pal.png") as im:
        assert im.mode == "P"
    assert mapio.read_map_values(tmp_path / "pal.png")[0].tolist() == [[100, 0, 100]]


def test_la_png_values_by_hand(tmp_path):
    la = np.array([[[0, 255], [254, 255], [100, 0]]], dtype=np.uint8)
    Image.fromarray(la, "LA").save(tmp_path / "la.png")
    # trinary means (3L + A) / 4: 63.75 (p .75 occ), 254.25 (free), 75 (p .706 occ)
    assert mapio.read_map_values(tmp_path / "la.png")[0].tolist() == [[100, 0, 100]]


def test_image_relative_to_yaml_folder_or_absolute(tmp_path):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_p5(sub / "m.pgm", np.array([[0, 254]], dtype=np.uint8))
    rel = mapio.load_map(map_yaml(sub, "m.pgm"))
    assert rel.occupancy.tolist() == [[True, False]]
    assert rel.resolution == 0.05 and rel.origin == (1.0, -2.0, 0.0)
    other = tmp_path / "elsewhere"
    other.mkdir()
    absolute = mapio.load_map(map_yaml(other, str((sub / "m.pgm").resolve())))
    np.testing.assert_array_equal(absolute.occupancy, rel.occupancy)


def test_mode_defaults_to_trinary_and_nothing_else_has_a_default(tmp_path):
    write_p5(tmp_path / "m.pgm", np.array([[0, 205, 254]], dtype=np.uint8))
    path = map_yaml(tmp_path, "m.pgm", origin=[0, 0, 0.5])
    values, meta = mapio.read_map_values(path)
    assert values.tolist() == [[100, -1, 0]]
    assert (meta.mode, meta.negate) == ("trinary", False)
    assert (meta.occupied_thresh, meta.free_thresh) == (0.65, 0.196)
    assert meta.origin == (0.0, 0.0, 0.5)
    bare = write_yaml(tmp_path / "bare.yml", image="m.pgm", resolution=0.1, origin=[0, 0, 0.5])
    assert_error(MapError, "lacks required key(s) free_thresh, occupied_thresh, negate",
                 mapio.read_map_values, bare)


def test_mode_names_are_case_insensitive_and_negate_accepts_bools(tmp_path):
    write_p5(tmp_path / "m.pgm", np.array([[0, 254]], dtype=np.uint8))
    values, meta = mapio.read_map_values(map_yaml(tmp_path, "m.pgm", mode="Trinary", negate=True))
    assert meta.mode == "trinary" and meta.negate is True
    assert values.tolist() == [[0, 100]]


def test_unknown_cells_obstacle_by_default_free_on_request(tmp_path):
    write_p5(tmp_path / "m.pgm", np.array([[205, 254, 0]], dtype=np.uint8))
    yml = map_yaml(tmp_path, "m.pgm")
    assert mapio.load_map(yml).occupancy.tolist() == [[True, False, True]]
    free = mapio.load_map(yml, unknown_is_obstacle=False)
    assert free.occupancy.tolist() == [[False, False, True]]
    assert free.layers["unknown"].tolist() == [[1, 0, 0]]


def test_no_unknown_layer_without_unknown_cells(tmp_path):
    write_p5(tmp_path / "m.pgm", np.array([[0, 254]], dtype=np.uint8))
    assert mapio.load_map(tmp_path / "m.pgm").layers == {}


def test_npy_maps(tmp_path):
    np.save(tmp_path / "b.npy", np.array([[True, False], [False, False]]))
    np.save(tmp_path / "f.npy", np.array([[0.0, 2.5], [0, -1]]))
    assert mapio.load_map(tmp_path / "b.npy").occupancy.tolist() == [[True, False], [False, False]]
    g = mapio.load_map(tmp_path / "f.npy")
    assert g.occupancy.tolist() == [[False, True], [False, True]]
    assert (g.resolution, g.origin, g.layers) == (1.0, (0.0, 0.0, 0.0), {})


# -------------------------------------------------------------------------- round trips
GRIDS = st.integers(1, 9).flatmap(lambda h: st.integers(1, 9).flatmap(lambda w: st.tuples(
    arrays(bool, (h, w)), arrays(bool, (h, w)),
    st.floats(0.001, 10.0), st.tuples(*[st.floats(-1e3, 1e3)] * 2, st.floats(-3.14, 3.14)))))


@settings(max_examples=25, deadline=None)
@given(spec=GRIDS, mode=st.sampled_from(mapio.MODES), negate=st.booleans(),
       fmt=st.sampled_from(["pgm", "pgm_ascii", "png"]))
def test_save_load_round_trip(spec, mode, negate, fmt):
    occ, unknown, res, origin = spec
    if mode == "scale" and fmt != "png":
        fmt = "png"
    layers = {"unknown": unknown.astype(np.float32)} if unknown.any() else {}
    grid = Grid(occ | unknown, res, origin, layers)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sub" / "m.yaml"
        out = mapio.save_map(grid, path, mode=mode, negate=negate,
                             image_format="png" if fmt == "png" else "pgm",
                             pgm_ascii=fmt == "pgm_ascii")
        assert out == path
        back = mapio.load_map(out)
        free_back = mapio.load_map(out, unknown_is_obstacle=False)
        meta = yaml.safe_load(path.read_text())
    np.testing.assert_array_equal(back.occupancy, grid.occupancy)
    np.testing.assert_array_equal(free_back.occupancy, occ & ~unknown)
    assert back.layers.keys() == grid.layers.keys()
    if unknown.any():
        np.testing.assert_array_equal(back.layers["unknown"], unknown.astype(np.float32))
    assert back.resolution == grid.resolution
    assert back.origin == grid.origin
    assert meta["image"] == "m." + ("png" if fmt == "png" else "pgm")
    assert meta["mode"] == mode and meta["negate"] == int(negate)


@pytest.mark.parametrize("mode", ["scale", "raw"])
@pytest.mark.parametrize("negate", [False, True])
def test_in_between_values_survive_scale_and_raw(tmp_path, mode, negate):
    values = np.array([list(range(-1, 50)), list(range(50, 101))], dtype=np.int8)
    grid = mapio.grid_from_values(values, resolution=0.5)
    assert "occupancy_prob" in grid.layers
    np.testing.assert_array_equal(mapio.grid_to_values(grid), values)
    path = mapio.save_map(grid, tmp_path / "v.yaml", mode=mode, negate=negate)
    back, meta = mapio.read_map_values(path)
    np.testing.assert_array_equal(back, values)
    assert meta.mode == mode


def test_saved_files_follow_map_saver(tmp_path):
    grid = Grid(np.array([[True, False, True]]), 0.05, (-42.5, -33.0, 0.0),
                {"unknown": np.array([[0, 0, 1]], dtype=np.float32)})
    p5 = mapio.save_map(grid, tmp_path / "a.yaml")
    data = (tmp_path / "a.pgm").read_bytes()
    assert data.startswith(b"P5") and data.endswith(bytes([0, 254, 205]))
    mapio.save_map(grid, tmp_path / "b.yaml", pgm_ascii=True)
    text = (tmp_path / "b.pgm").read_text()
    assert text.startswith("P2") and text.split()[-3:] == ["0", "254", "205"]
    meta = yaml.safe_load(p5.read_text())
    assert meta == {"image": "a.pgm", "mode": "trinary", "resolution": 0.05,
                    "origin": [-42.5, -33.0, 0.0], "negate": 0, "occupied_thresh": 0.65,
                    "free_thresh": 0.196}
    mapio.save_map(grid, tmp_path / "c.yaml", mode="scale")
    with Image.open(tmp_path / "c.png") as im:
        assert im.mode == "LA"
        assert np.asarray(im)[0, :, 1].tolist() == [255, 255, 0]  # alpha: unknown transparent
        assert np.asarray(im)[0, :, 0].tolist() == [0, 255, 128]  # black occupied, white free


@pytest.mark.parametrize("kwargs, fragment", [
    ({"mode": "scale", "image_format": "pgm"}, "transparency"),
    ({"image_format": "jpg"}, "image_format"),
    ({"mode": "fancy"}, "unknown mode"),
    ({"image_format": "png", "pgm_ascii": True}, "pgm_ascii"),
])
def test_save_map_refuses_bad_parameters(tmp_path, kwargs, fragment):
    grid = Grid(np.zeros((2, 2), bool))
    assert_error(ParameterError, fragment, mapio.save_map, grid, tmp_path / "m.yaml", **kwargs)


def test_save_map_needs_a_yaml_suffix(tmp_path):
    grid = Grid(np.zeros((2, 2), bool))
    assert_error(ParameterError, ".yaml", mapio.save_map, grid, tmp_path / "m.pgm")


# -------------------------------------------------------------------------- bad inputs
def test_missing_map_file(tmp_path):
    assert_error(MapError, "not found", mapio.load_map, tmp_path / "nope.yaml")


def test_directory_is_not_a_map(tmp_path):
    assert_error(MapError, "not a file", mapio.load_map, tmp_path)


def test_malformed_yaml(tmp_path):
    (tmp_path / "m.yaml").write_text("image: [unclosed\nresolution: 0.05\n")
    err = assert_error(MapError, "malformed YAML", mapio.load_map, tmp_path / "m.yaml")
    assert "m.yaml" in str(err)


def test_binary_yaml(tmp_path):
    (tmp_path / "m.yaml").write_bytes(b"\xff\xfe\x00\x81garbage")
    assert_error(MapError, "m.yaml", mapio.load_map, tmp_path / "m.yaml")


@pytest.mark.parametrize("content", ["- a\n- b\n", "just text\n", ""])
def test_yaml_that_is_not_a_mapping(tmp_path, content):
    (tmp_path / "m.yaml").write_text(content)
    assert_error(MapError, "must be a mapping", mapio.load_map, tmp_path / "m.yaml")


@pytest.mark.parametrize("key", ["image", "resolution", "origin"])
def test_missing_required_key(tmp_path, key):
    fields = {"image": "m.pgm", "resolution": 0.05, "origin": [0, 0, 0]}
    del fields[key]
    path = write_yaml(tmp_path / "m.yaml", **fields)
    assert_error(MapError, f"lacks required key(s) {key}", mapio.load_map, path)


@pytest.mark.parametrize("over, fragment", [
    ({"resolution": 0}, "'resolution' must be a positive number"),
    ({"resolution": -0.05}, "'resolution' must be a positive number"),
    ({"resolution": "fine"}, "'resolution' must be a number"),
    ({"resolution": True}, "'resolution' must be a number"),
    ({"resolution": float("nan")}, "'resolution' must be finite"),
    ({"origin": [0, 0]}, "map_server requires all 3), got 2 element(s)"),
    ({"origin": [0, 0, 0, 0]}, "got 4 element(s)"),
    ({"origin": 5}, "'origin' must be a list of 3 numbers"),
    ({"origin": [0, "x", 0]}, "'origin' must be a number"),
    ({"image": ""}, "'image' must be a non-empty file name"),
    ({"image": 3}, "'image' must be a non-empty file name"),
    ({"mode": "fancy"}, "unknown mode 'fancy'"),
    ({"mode": 3}, "unknown mode 3"),
    ({"negate": "maybe"}, "'negate' must be 0, 1, true or false"),
    ({"negate": 0.5}, "'negate' must be 0, 1, true or false"),
    ({"occupied_thresh": 1.5}, "'occupied_thresh' must lie in [0, 1]"),
    ({"free_thresh": -0.1}, "'free_thresh' must lie in [0, 1]"),
    ({"free_thresh": 0.7}, "free_thresh (0.7) must not exceed occupied_thresh (0.65)"),
    ({"mode": "scale", "free_thresh": 0.5, "occupied_thresh": 0.5}, "scale mode needs"),
])
def test_bad_yaml_values(tmp_path, over, fragment):
    write_p5(tmp_path / "m.pgm", np.zeros((2, 2), np.uint8))
    err = assert_error(MapError, fragment, mapio.load_map, map_yaml(tmp_path, "m.pgm", **over))
    assert "map.yaml" in str(err)


def test_missing_image_named_by_yaml(tmp_path):
    path = map_yaml(tmp_path, "gone.pgm")
    err = assert_error(MapError, "named by 'image' not found", mapio.load_map, path)
    assert "gone.pgm" in str(err)


@pytest.mark.parametrize("name, content", [("m.pgm", b"hello, not an image\n"),
                                           ("m.png", b"\x89PNG\r\n\x1a\n" + b"\x00" * 20)])
def test_image_that_is_not_an_image(tmp_path, name, content):
    (tmp_path / name).write_bytes(content)
    assert_error(MapError, name, mapio.load_map, map_yaml(tmp_path, name))
    assert_error(MapError, name, mapio.load_map, tmp_path / name)


def test_truncated_pgm(tmp_path):
    (tmp_path / "t.pgm").write_bytes(b"P5\n10 10\n255\n" + b"\x00" * 7)
    assert_error(MapError, "t.pgm", mapio.load_map, tmp_path / "t.pgm")


def test_unknown_extension(tmp_path):
    (tmp_path / "m.txt").write_text("0 1\n")
    assert_error(MapError, "unknown map file type '.txt'", mapio.load_map, tmp_path / "m.txt")


def test_bad_npy_arrays(tmp_path):
    np.save(tmp_path / "e.npy", np.zeros((0, 3)))
    assert_error(MapError, "empty", mapio.load_map, tmp_path / "e.npy")
    np.save(tmp_path / "o.npy", np.array([{"a": 1}], dtype=object))
    assert_error(MapError, "o.npy", mapio.load_map, tmp_path / "o.npy")
    np.save(tmp_path / "n.npy", np.array([[0.0, np.nan]]))
    assert_error(MapError, "NaN", mapio.load_map, tmp_path / "n.npy")
    np.save(tmp_path / "d.npy", np.zeros((2, 2, 2)))
    assert_error(MapError, "2-D", mapio.load_map, tmp_path / "d.npy")
    (tmp_path / "c.npy").write_bytes(b"\x93NUMPY garbage")
    assert_error(MapError, "c.npy", mapio.load_map, tmp_path / "c.npy")


def test_extra_yaml_keys_warn(tmp_path, caplog):
    write_p5(tmp_path / "m.pgm", np.zeros((2, 2), np.uint8))
    with caplog.at_level(logging.WARNING, logger="igprm.mapio"):
        mapio.load_map(map_yaml(tmp_path, "m.pgm", elevation_image="e.pgm", zz=1))
    assert "elevation_image, zz" in caplog.text


def test_map_server_values_refuses_bad_pixels():
    assert_error(MapError, "uint8 or uint16", mapio.map_server_values, np.zeros((2, 2), np.float32))
    assert_error(MapError, "(H, W, 2|3|4)", mapio.map_server_values, np.zeros((2, 2, 5), np.uint8))


# ---------------------------------------------------------------------------- cost maps
def test_cost_map_from_npy_and_images(tmp_path):
    cost = np.array([[0.0, 0.25], [1.0, 0.5]], dtype=np.float64)
    np.save(tmp_path / "c.npy", cost)
    got = mapio.load_cost_map(tmp_path / "c.npy", shape=(2, 2))
    assert got.dtype == np.float32 and got.flags.c_contiguous
    np.testing.assert_allclose(got, cost)
    Image.fromarray(np.array([[0, 255, 51]], dtype=np.uint8)).save(tmp_path / "c.png")
    np.testing.assert_allclose(mapio.load_cost_map(tmp_path / "c.png"), [[0.0, 1.0, 0.2]])
    write_p5(tmp_path / "c.pgm", np.array([[0, 255]], dtype=np.uint8))
    np.testing.assert_allclose(mapio.load_cost_map(tmp_path / "c.pgm"), [[0.0, 1.0]])
    Image.fromarray(np.array([[0, 65535, 13107]], dtype=np.uint16)).save(tmp_path / "c16.png")
    np.testing.assert_allclose(mapio.load_cost_map(tmp_path / "c16.png"), [[0.0, 1.0, 0.2]],
                               rtol=1e-6)


def test_cost_map_file_errors(tmp_path):
    assert_error(CostMapError, "not found", mapio.load_cost_map, tmp_path / "none.npy")
    np.save(tmp_path / "nan.npy", np.array([[0.0, np.nan]]))
    assert_error(CostMapError, "NaN", mapio.load_cost_map, tmp_path / "nan.npy")
    np.save(tmp_path / "big.npy", np.array([[0.0, 1.5]]))
    err = assert_error(CostMapError, "[0, 1]", mapio.load_cost_map, tmp_path / "big.npy")
    assert "big.npy" in str(err)
    np.save(tmp_path / "ok.npy", np.zeros((2, 3)))
    assert_error(CostMapError, "shape (2, 3), the map has shape (3, 2)",
                 mapio.load_cost_map, tmp_path / "ok.npy", shape=(3, 2))
    (tmp_path / "bad.png").write_bytes(b"not a png")
    assert_error(CostMapError, "bad.png", mapio.load_cost_map, tmp_path / "bad.png")
    (tmp_path / "bad.npy").write_bytes(b"nope")
    assert_error(CostMapError, "bad.npy", mapio.load_cost_map, tmp_path / "bad.npy")
    Image.fromarray(np.zeros((2, 2, 3), np.uint8), "RGB").save(tmp_path / "rgb.png")
    assert_error(CostMapError, "greyscale", mapio.load_cost_map, tmp_path / "rgb.png")
    (tmp_path / "c.csv").write_text("0,1\n")
    assert_error(CostMapError, "unknown cost map file type", mapio.load_cost_map,
                 tmp_path / "c.csv")


@pytest.mark.parametrize("value, fragment", [
    (np.zeros(4), "2-D"),
    (np.zeros((2, 2), dtype=complex), "dtype complex128 (complex numbers)"),
    (np.array([["a", "b"]]), "dtype <U1 (text)"),
    (np.array([[0.0, np.inf]]), "NaN or infinite"),
    (np.array([[-0.01, 0.5]]), "[0, 1]"),
    (np.array([[1.0 + 1e-9]]), "[0, 1]"),
    (np.zeros((0, 3)), "2-D"),
])
def test_check_cost_map_errors(value, fragment):
    assert_error(CostMapError, fragment, check_cost_map, value)


def test_check_cost_map_accepts_lists_bools_and_ints():
    assert check_cost_map([[0, 1], [1, 0]], (2, 2)).dtype == np.float32
    np.testing.assert_array_equal(check_cost_map(np.eye(2, dtype=bool)), np.eye(2))
    assert_error(CostMapError, "shape (2, 2), the map has shape (2, 3)", check_cost_map, np.eye(2), (2, 3))


# ------------------------------------------------------------------------------ hashing
def test_map_hash_tracks_occupancy_shape_resolution_origin():
    occ = np.zeros((4, 6), bool)
    occ[1, 2] = True
    base = Grid(occ, 0.05, (1.0, 2.0, 0.0))
    h = mapio.map_hash(base)
    assert len(h) == 64 and h == mapio.map_hash(Grid(occ.copy(), 0.05, (1.0, 2.0, 0.0)))
    assert h == mapio.map_hash(base.with_layers({"cost": np.zeros((4, 6))}))  # layers aside
    flipped = occ.copy()
    flipped[3, 5] = True
    others = [Grid(flipped, 0.05, (1.0, 2.0, 0.0)), Grid(occ, 0.1, (1.0, 2.0, 0.0)),
              Grid(occ, 0.05, (1.0, 2.0, 0.1)), Grid(occ.reshape(6, 4), 0.05, (1.0, 2.0, 0.0))]
    assert len({h, *(mapio.map_hash(g) for g in others)}) == 5


# ------------------------------------------------------------------------ bundled maps
EXPECTED_MAPS = {
    "willow-full": (584, 526), "willow-full-0.05": (1165, 945), "avz": (975, 477),
    "avz5floor_closed": (904, 477), "avz5floor_open": (897, 481),
    "avz5floor_closed_corridor_only": (577, 80), "avz5floor_plan": (400, 626),
    "cic": (980, 1477), "rilo": (1235, 1200),
}


def test_bundled_maps_are_all_there():
    maps = mapio.bundled_maps()
    assert set(maps) == set(EXPECTED_MAPS)
    assert all(p.is_file() and p.suffix == ".yaml" for p in maps.values())
    assert (next(iter(maps.values())).parent / "SOURCE.md").is_file()


@pytest.mark.parametrize("name", sorted(EXPECTED_MAPS))
def test_bundled_map_loads_as_its_yaml_says(name):
    path = mapio.bundled_map_path(name)
    meta = yaml.safe_load(path.read_text())
    grid = mapio.load_map(path)
    width, height = EXPECTED_MAPS[name]
    assert grid.shape == (height, width)
    assert grid.resolution == pytest.approx(float(meta["resolution"]))
    assert grid.origin == tuple(float(v) for v in meta["origin"])
    assert grid.free.mean() > 0.05
    assert grid.occupancy.any()


def test_unknown_bundled_map_lists_names():
    err = assert_error(MapError, "unknown bundled map 'atlantis'", mapio.bundled_map_path, "atlantis")
    assert "rilo" in str(err) and "willow-full" in str(err)


def test_rilo_world_pixel_round_trip():
    grid = mapio.load_map(mapio.bundled_map_path("rilo"))
    assert grid.origin == (-42.5, -33.0, 0.0)
    # the lower-left corner of the image is the YAML's origin
    np.testing.assert_allclose(grid.pixel_to_world(np.array([0.0, grid.height])), [-42.5, -33.0])
    # the centre of the top-left pixel
    np.testing.assert_allclose(grid.pixel_to_world(np.array([0.5, 0.5])),
                               [-42.5 + 0.025, -33.0 + (grid.height - 0.5) * 0.05])
    rng = np.random.default_rng(0)
    pix = rng.uniform([0, 0], [grid.width, grid.height], size=(50, 2))
    np.testing.assert_allclose(grid.world_to_pixel(grid.pixel_to_world(pix)), pix, atol=1e-9)
    world = rng.uniform([-42.5, -33.0], [-42.5 + 61.75, -33.0 + 60.0], size=(50, 2))
    np.testing.assert_allclose(grid.pixel_to_world(grid.world_to_pixel(world)), world, atol=1e-9)
