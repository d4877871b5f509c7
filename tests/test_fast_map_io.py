"""The fast map reading and mask writing (issue 25): 8-bit PGMs read and written without
Pillow, cell classes straight from grey levels, masks computed in blocks, YAML from
templates. Each is pinned to the form it replaced: Pillow's decoder and encoder, the
values array, the whole-array formulas, PyYAML's emitter."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from igprm import exports, mapio
from igprm.errors import MapError
from igprm.grid import Grid


# ------------------------------------------------------------------ PGM reading
def _pillow_pixels(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        im.load()
        return mapio._pil_to_array(im, path)


_WS = st.sampled_from([b" ", b"\n", b"\t", b"\r", b"\r\n", b"  ", b"\x0b", b"\x0c"])
_COMMENT = st.sampled_from([b"", b"# CREATOR: GIMP\n", b"#\n", b"# x\r", b"#no newline after"])


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.sampled_from([255, 255, 255, 254, 1000, 65535, 15]),
       st.lists(_WS, min_size=4, max_size=4), st.lists(_COMMENT, min_size=3, max_size=3),
       st.integers(-3, 4), st.sampled_from([b"", b"0", b"00"]), st.integers(0, 2**32 - 1))
def test_pgm_reader_gives_pillows_pixels_or_leaves_the_file_to_pillow(tmp_path_factory, width, height, maxval,
                                                                       spaces, comments, extra, zeros, seed):
    """Headers with comments, odd whitespace, leading zeros and other maxvals; files with
    trailing or missing bytes: read_pgm returns exactly Pillow's array or None."""
    rng = np.random.default_rng(seed)
    depth = 2 if maxval > 255 else 1
    size = max(0, width * height * depth + extra)
    body = rng.integers(0, 256, size, dtype=np.uint8).tobytes()
    head = (b"P5" + spaces[0] + comments[0] + zeros + str(width).encode() + spaces[1] + comments[1]
            + str(height).encode() + spaces[2] + comments[2] + str(maxval).encode() + spaces[3])
    path = tmp_path_factory.mktemp("pgm") / "m.pgm"
    path.write_bytes(head + body)
    fast = mapio.read_pgm(path)
    try:
        pillow = _pillow_pixels(path)
    except Exception:  # noqa: BLE001 (Pillow refuses it: so must the fast reader)
        assert fast is None
        return
    if fast is not None:
        assert fast.dtype == pillow.dtype and np.array_equal(fast, pillow)
        assert fast.flags.writeable and fast.flags.c_contiguous
    assert np.array_equal(mapio.read_image_pixels(path), pillow)


def test_pgm_reader_takes_map_savers_header_and_refuses_others():
    head = b"P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n4 3\n255\n"
    assert mapio.pgm_layout(head + bytes(12)) == (4, 3, len(head))
    assert mapio.pgm_layout(b"P5 4 3 255 ") == (4, 3, 11)
    for head in (b"P2\n4 3\n255\n", b"P6\n4 3\n255\n", b"P5\n4 3\n65535\n", b"P5\n4 3\n255", b"P5\n4 3",
                 b"P5\n4#c\n3\n255\n", b"P5\n0 3\n255\n", b"P5x 4 3 255\n", b"P5\n12345678901 3\n255\n",
                 b"\x89PNG\r\n", b""):
        assert mapio.pgm_layout(head) is None, head


def test_truncated_pgm_keeps_pillows_message(tmp_path):
    path = tmp_path / "m.pgm"
    path.write_bytes(b"P5\n10 10\n255\n" + bytes(50))
    assert mapio.read_pgm(path) is None
    with pytest.raises(MapError, match="cannot decode image"):
        mapio.read_image_pixels(path)


def test_pgm_size_limit_is_checked_before_reading(tmp_path, monkeypatch):
    path = tmp_path / "m.pgm"
    path.write_bytes(b"P5\n50 40\n255\n" + bytes(2000))
    monkeypatch.setenv("IGPRM_MAX_MAP_PIXELS", "1999")
    with pytest.raises(MapError, match=r"m.pgm is 50x40 = 2,000 px, above the limit of 1,999 px"):
        mapio.read_pgm(path)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 500)  # Pillow's guard: left to Pillow
    monkeypatch.setenv("IGPRM_MAX_MAP_PIXELS", "5000")
    assert mapio.read_pgm(path) is None
    with pytest.raises(MapError, match="Pillow's safety limit"):
        mapio.load_map(path)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(0, 2**32 - 1))
def test_pgm_writer_writes_pillows_bytes(tmp_path_factory, width, height, seed):
    grey = np.random.default_rng(seed).integers(0, 256, (height, width), dtype=np.uint8)
    buf = io.BytesIO()
    Image.fromarray(grey).save(buf, format="PPM")
    out = tmp_path_factory.mktemp("pgm") / "m.pgm"
    mapio.write_pgm(out, grey[:, ::-1][:, ::-1])  # a non-contiguous view is written in order
    assert out.read_bytes() == buf.getvalue()


def test_common_suffixes_are_pillows():
    assert mapio.COMMON_IMAGE_SUFFIXES <= mapio.image_suffixes()


# ------------------------------------------------------------- grey -> cell classes
def _old_values(pixels: np.ndarray, mode: str, negate: bool, occ: float, free: float) -> np.ndarray:
    """map_server_values as it was: the table over channel sums, indexed by 3 x."""
    total = pixels.astype(np.uint16) * 3
    lut = mapio._values_from_mean(np.arange(255 * 3 + 1, dtype=np.float64) / 3, 255.0, mode, negate, occ, free)
    return lut[total]


_THRESH = st.sampled_from([(0.65, 0.196), (0.999, 0.001), (0.5, 0.5), (0.8, 0.2), (1.0, 0.0), (0.65, 0.2),
                           (0.196, 0.196)])


@settings(max_examples=120, deadline=None)
@given(st.sampled_from(mapio.MODES), st.booleans(), _THRESH, st.booleans(), st.integers(0, 2**32 - 1),
       st.sampled_from(["all", "saver", "few"]))
def test_grid_from_grey_levels_equals_the_values_route(mode, negate, thresholds, unknown_is_obstacle, seed, levels):
    occ, free = thresholds
    if mode == "scale" and occ == free:
        return
    rng = np.random.default_rng(seed)
    choice = {"all": np.arange(256), "saver": np.array([0, 205, 254]), "few": np.array([0, 128, 254, 255])}[levels]
    pixels = rng.choice(choice, size=(23, 31)).astype(np.uint8)
    values = mapio.map_server_values(pixels, mode=mode, negate=negate, occupied_thresh=occ, free_thresh=free)
    assert np.array_equal(values, _old_values(pixels, mode, negate, occ, free))
    meta = mapio.MapMetadata(Path("m.pgm"), 0.05, (1.0, -2.0, 0.5), negate, occ, free, mode)
    fast = mapio._grid_from_pixels(pixels, meta, unknown_is_obstacle)
    ref = mapio.grid_from_values(values, resolution=0.05, origin=(1.0, -2.0, 0.5),
                                 unknown_is_obstacle=unknown_is_obstacle)
    assert np.array_equal(fast.occupancy, ref.occupancy)
    assert fast.layers.keys() == ref.layers.keys()
    for name, layer in ref.layers.items():
        assert fast.layers[name].dtype == np.float32 and np.array_equal(fast.layers[name], layer)
    assert (fast.resolution, fast.origin) == (ref.resolution, ref.origin)


def test_bundled_maps_load_as_through_pillow_and_the_values_array():
    for name, path in mapio.bundled_maps().items():
        meta = mapio.read_map_yaml(path)
        values = mapio.map_server_values(_pillow_pixels(meta.image), mode=meta.mode, negate=meta.negate,
                                         occupied_thresh=meta.occupied_thresh, free_thresh=meta.free_thresh)
        ref = mapio.grid_from_values(values, resolution=meta.resolution, origin=meta.origin)
        grid = mapio.load_map(path)
        assert np.array_equal(grid.occupancy, ref.occupancy), name
        assert grid.layers.keys() == ref.layers.keys(), name
        for key in ref.layers:
            assert np.array_equal(grid.layers[key], ref.layers[key]), (name, key)


# ------------------------------------------------------------------ mask writing
def _old_mask_pixels(cost: np.ndarray, occupancy: np.ndarray | None) -> np.ndarray:
    v = np.minimum(np.floor(cost.astype(np.float64) * 100.0 + 0.5), 99).astype(np.uint8)
    if occupancy is not None:
        v[occupancy] = 100
    return np.floor(2.55 * (100.0 - v.astype(np.float64)) + 0.5).astype(np.uint8), v


def _edge_costs(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """Costs on and next to every rounding edge k/100 - 0.005 (float32 neighbours too)."""
    edges = (np.arange(101) / 100.0 - 0.005).clip(0, 1).astype(np.float32)
    near = np.concatenate([edges, np.nextafter(edges, np.float32(0)), np.nextafter(edges, np.float32(1)),
                           np.float32([0.0, 1.0, 0.995, 0.005])]).clip(0, 1)
    cost = rng.random(shape, dtype=np.float32)
    picks = rng.random(shape) < 0.5
    cost[picks] = rng.choice(near, size=int(picks.sum()))
    return cost


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 70), st.integers(1, 70), st.sampled_from([1, 7, 64, 1 << 18]), st.booleans(),
       st.integers(0, 2**32 - 1))
def test_blocked_mask_is_the_whole_array_formula(height, width, block, with_occupancy, seed):
    rng = np.random.default_rng(seed)
    cost = _edge_costs(rng, (height, width))
    occ = rng.random((height, width)) < 0.3 if with_occupancy else None
    old_pixels, old_values = _old_mask_pixels(cost, occ)
    saved = exports.MASK_BLOCK_CELLS
    exports.MASK_BLOCK_CELLS = block
    try:
        assert np.array_equal(exports.cost_to_nav2_mask(cost, occ), old_pixels)
        assert np.array_equal(exports.cost_to_mask_values(cost, occ), old_values)
        assert np.array_equal(exports.mask_values_to_pixels(old_values), old_pixels)
    finally:
        exports.MASK_BLOCK_CELLS = saved


def _old_write_nav2_mask(cost: np.ndarray, grid: Grid, out: Path) -> None:
    """write_nav2_mask as it was: Pillow's PPM writer and PyYAML."""
    pixels, _ = _old_mask_pixels(cost, grid.occupancy)
    image = out.with_suffix(".pgm")
    Image.fromarray(pixels).save(image, format="PPM")
    meta = {"image": image.name, "mode": "scale", "resolution": float(grid.resolution),
            "origin": [float(v) for v in grid.origin], "negate": 0,
            "occupied_thresh": exports.MASK_OCCUPIED_THRESH, "free_thresh": exports.MASK_FREE_THRESH}
    out.write_text(yaml.safe_dump(meta, sort_keys=False, default_flow_style=None), encoding="utf-8")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_nav2_mask_files_are_the_old_writers_bytes(tmp_path, seed):
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 300)), int(rng.integers(1, 300)))
    grid = Grid(rng.random(shape) < 0.2, float(rng.choice([0.05, 0.1, 1 / 3])),
                tuple(float(v) for v in rng.normal(0, 50, 3)))
    cost = _edge_costs(rng, shape)
    exports.write_nav2_mask(cost, grid, tmp_path / "new" / "mask.yaml")
    (tmp_path / "old").mkdir()
    _old_write_nav2_mask(cost, grid, tmp_path / "old" / "mask.yaml")
    for name in ("mask.yaml", "mask.pgm"):
        assert (tmp_path / "new" / name).read_bytes() == (tmp_path / "old" / name).read_bytes(), name


_FLOAT = st.one_of(st.floats(-1e6, 1e6, allow_nan=False), st.floats(allow_nan=False, allow_infinity=False),
                   st.sampled_from([0.0, -0.0, 1e-7, 1e17, 2.5e-5, 0.05, 1 / 3, -1.7976931348623157e308]))
_NAMES = st.one_of(st.sampled_from(["m.pgm", "mask.pgm", "a" * 70 + ".pgm", "yes.pgm", "2020-01-01.pgm", "-x.pgm",
                                    "x y.pgm", "é.pgm", "1e5.pgm", "null.pgm", ".pgm", "_.pgm"]),
                   st.text(st.sampled_from("ab0_.-: #é"), min_size=1, max_size=12).map(lambda t: t + ".pgm"))


@settings(max_examples=300, deadline=None)
@given(_NAMES, st.floats(1e-9, 1e6, allow_nan=False), st.tuples(_FLOAT, _FLOAT, _FLOAT))
def test_mask_yaml_is_what_pyyaml_writes(name, resolution, origin):
    grid = Grid(np.zeros((2, 3), bool), resolution, origin)
    meta = {"image": name, "mode": "scale", "resolution": float(grid.resolution),
            "origin": [float(v) for v in grid.origin], "negate": 0,
            "occupied_thresh": exports.MASK_OCCUPIED_THRESH, "free_thresh": exports.MASK_FREE_THRESH}
    assert exports.mask_yaml(name, grid) == yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)


@settings(max_examples=200, deadline=None)
@given(st.text(st.sampled_from("aAmpNnyYoOeEsSuUlL_/0 :#"), min_size=1, max_size=8),
       st.integers(0, 2**40), st.integers(0, 999_999_999))
def test_path_header_template_is_what_pyyaml_writes(frame, sec, nanosec):
    if not frame.strip():
        return
    doc = {"header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": frame},
           "poses": [{"header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": frame},
                      "pose": {"position": {"x": 1.0, "y": 2.0, "z": 0.0},
                               "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}]}
    assert exports.nav_msgs_yaml(doc) == yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)


def test_save_map_pgm_is_pillows_bytes(tmp_path):
    rng = np.random.default_rng(3)
    grid = Grid(rng.random((37, 41)) < 0.3, 0.05, (0.0, 0.0, 0.0),
                {"unknown": (rng.random((37, 41)) < 0.1).astype(np.float32)})
    for mode in ("trinary", "raw"):
        out = mapio.save_map(grid, tmp_path / mode / "m.yaml", mode=mode)
        buf = io.BytesIO()
        Image.fromarray(mapio._pixels_for(mapio.grid_to_values(grid), mode, False)).save(buf, format="PPM")
        assert out.with_suffix(".pgm").read_bytes() == buf.getvalue()


# ------------------------------------------------------------------ map YAML
def _typed(value):
    """A document with every scalar tagged by its type (True == 1 would hide a bool read as an int)."""
    if isinstance(value, dict):
        return {k: _typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v) for v in value]
    return (type(value).__name__, value)


_KEYS = ["image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "Image", "other"]
_VALUES = ["m.pgm", "willow-full-0.05.pgm", "dir/m.PNG", "/abs/m.pgm", "1.pgm", "2001-01-01", "a b.pgm", "'m.pgm'",
           "\"m.pgm\"", "trinary", "Scale", "RAW", "raw ", "0.050000", "0.05", "5.", ".5", "-0.5", "+0.5", "1e-3",
           "1.0e-3", "1.5e+3", "1.5E+3", "1_000", "0", "-0", "00", "010", "0x10", "0o7", "1:20", "1", "-1", "yes", "No",
           "TRUE", "off", "y", "n", "~", "null", "", "[0.0, 0.0, 0.0]", "[0.000000, 0.000000, 0.000000]", "[1,2,3]",
           "[ -1 , 2.5 ,3 ]", "[1, 2,]", "[]", "[ ]", "[1, [2]]", "[yes, 1, 2]", "[a, 1, 2]", "{a: 1}", "&a 1", "*a",
           "!!str 1", "0.05 # comment", "0.05#c", "|", ">", "- 1", "m.pgm\t", ".inf", "-.inf", ".nan", "1.e-5",
           "1.ee", "m.pg", "x.tar.gz", "ab"]
_LINES = st.one_of(
    st.tuples(st.sampled_from(_KEYS), st.sampled_from([": ", ":  ", ":", " : ", ":\t"]), st.sampled_from(_VALUES))
    .map("".join),
    st.sampled_from(["", "   ", "# a comment", "#image: x.pgm", "  # indented comment", "---", "...", "\t",
                     "origin:", "  - 1.0", "\ufeffimage: m.pgm", "negate: 0\r", "# \x01", "image: m.pgm # ok"]))


@settings(max_examples=1000, deadline=None)
@given(st.lists(_LINES, min_size=0, max_size=6), st.booleans())
def test_plain_map_yaml_reads_what_pyyaml_reads_or_leaves_it(lines, final_newline):
    text = "\n".join(lines) + ("\n" if final_newline else "")
    plain = mapio.plain_map_yaml(text)
    if plain is None:
        return
    assert _typed(plain) == _typed(yaml.safe_load(text))


def test_map_savers_yaml_is_read_without_pyyaml():
    text = ("image: willow-full-0.05.pgm\nmode: trinary\nresolution: 0.050000\n"
            "origin: [-51.224998, -51.224998, 0.000000]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n")
    assert mapio.plain_map_yaml(text) == yaml.safe_load(text)
    for path in mapio.bundled_maps().values():
        assert mapio.plain_map_yaml(path.read_text()) == yaml.safe_load(path.read_text()), path
