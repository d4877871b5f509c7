"""map_server parity on the YAML: igprm refuses what Nav2's loadMapYaml
(nav2_map_server/src/map_io.cpp) refuses, naming the key, and loads what it loads;
``strict=False`` is the documented lenient exception. Also: every YAML igprm writes
carries every key map_server requires."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest
import yaml

from igprm import exports, mapio
from igprm.errors import IgprmError, MapError
from igprm.grid import Grid

FULL = {"image": "m.pgm", "resolution": 0.05, "origin": [1.0, -2.0, 0.0], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.196}
PIXELS = np.array([[0, 205, 254]], dtype=np.uint8)  # occupied, unknown, free


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    h, w = PIXELS.shape
    (tmp_path / "m.pgm").write_bytes(b"P5\n%d %d\n255\n" % (w, h) + PIXELS.tobytes())
    return tmp_path


def write(folder: Path, text: str) -> Path:
    path = folder / "map.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def dump(folder: Path, fields: dict) -> Path:
    return write(folder, yaml.safe_dump(fields, sort_keys=False))


def lines_with(key: str, text: str) -> str:
    """FULL as YAML text (one ``key: value`` a line) with ``key``'s value written as ``text``."""
    return "".join(f"{k}: {text if k == key else json.dumps(v)}\n" for k, v in FULL.items())


def refused(path: Path, *fragments: str, **kwargs) -> str:
    with pytest.raises(MapError) as info:
        mapio.load_map(path, **kwargs)
    message = str(info.value)
    assert isinstance(info.value, IgprmError)
    assert str(path) in message and "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


# ------------------------------------------------------------------ required keys
def test_the_required_keys_are_nav2s() -> None:
    assert mapio.REQUIRED_KEYS == ("image", "resolution", "origin", "free_thresh", "occupied_thresh", "negate")


def test_a_complete_yaml_loads(folder: Path) -> None:
    grid = mapio.load_map(dump(folder, FULL))
    assert grid.occupancy.tolist() == [[True, True, False]]
    assert grid.layers["unknown"].tolist() == [[0, 1, 0]]
    assert (grid.resolution, grid.origin) == (0.05, (1.0, -2.0, 0.0))


@pytest.mark.parametrize("key", mapio.REQUIRED_KEYS)
def test_each_missing_required_key_is_refused_by_name(folder: Path, key: str) -> None:
    fields = {k: v for k, v in FULL.items() if k != key}
    refused(dump(folder, fields), f"lacks required key(s) {key}:", "map_server")


@pytest.mark.parametrize("key", mapio.REQUIRED_KEYS)
def test_a_required_key_with_no_value_is_refused_by_name(folder: Path, key: str) -> None:
    refused(write(folder, lines_with(key, "")), f"'{key}'")


def test_a_misspelt_threshold_is_refused_naming_the_key_and_the_misspelling(folder: Path) -> None:
    fields = {("occupaed_thresh" if k == "occupied_thresh" else k): v for k, v in FULL.items()}
    refused(dump(folder, fields), "lacks required key(s) occupied_thresh",
            "'occupaed_thresh' looks like a misspelt 'occupied_thresh'", "strict=False")


def test_mode_is_the_only_default(folder: Path) -> None:
    values, meta = mapio.read_map_values(dump(folder, FULL))
    assert meta.mode == "trinary" and values.tolist() == [[100, -1, 0]]


@pytest.mark.parametrize("mode, want", [("trinary", "trinary"), ("Scale", "scale"), ("RAW", "raw")])
def test_mode_names_in_any_case(folder: Path, mode: str, want: str) -> None:
    assert mapio.read_map_yaml(dump(folder, {**FULL, "mode": mode})).mode == want


@pytest.mark.parametrize("text, want", [
    ("0", False), ("1", True), ("2", True), ("-1", True), ("true", True), ("false", False),
    ("True", True), ("yes", True), ("'1'", True), ("'0'", False), ("'on'", True), ("'Y'", True),
    ("'FALSE'", False), ("'Off'", False),
])
def test_negate_reads_as_an_int_or_a_bool(folder: Path, text: str, want: bool) -> None:
    meta = mapio.read_map_yaml(write(folder, lines_with("negate", text)))
    assert meta.negate is want


@pytest.mark.parametrize("text", ["0.5", "maybe", "[0]", "{a: 1}", "'tRuE'", "'1.0'"])
def test_negate_that_is_neither_int_nor_bool_is_refused(folder: Path, text: str) -> None:
    refused(write(folder, lines_with("negate", text)), "'negate' must be 0, 1, true or false")


def test_negate_inverts_the_reading(folder: Path) -> None:
    values, meta = mapio.read_map_values(dump(folder, {**FULL, "negate": True}))
    assert meta.negate and values.tolist() == [[0, 100, 100]]  # 205: p = 205/255 = 0.80 > 0.65


@pytest.mark.parametrize("origin, fragment", [([0, 0], "got 2 element(s)"), ([0, 0, 0, 0], "got 4 element(s)"),
                                              ({"x": 0}, "'origin' must be a list of 3 numbers")])
def test_origin_needs_three_numbers(folder: Path, origin, fragment: str) -> None:
    refused(dump(folder, {**FULL, "origin": origin}), fragment)


@pytest.mark.parametrize("value, ok", [("'0.05'", True), ("'5e-2'", True), ("'1_0'", False), ("'inf'", False),
                                       (".inf", False), (".nan", False), ("'0.05 m'", False), ("1e400", False)])
def test_numbers_as_yaml_cpp_reads_them(folder: Path, value: str, ok: bool) -> None:
    path = write(folder, lines_with("resolution", value))
    if ok:
        assert mapio.load_map(path).resolution == 0.05
    else:
        refused(path, "'resolution'")


def test_unknown_keys_are_ignored_with_a_warning(folder: Path, caplog) -> None:
    with caplog.at_level(logging.WARNING, logger="igprm.mapio"):
        grid = mapio.load_map(dump(folder, {**FULL, "elevation_image": "e.pgm", "frame_id": "map"}))
    assert grid.occupancy.tolist() == [[True, True, False]]
    assert "ignoring unknown map YAML key(s) elevation_image, frame_id" in caplog.text


# ------------------------------------------------------------------ lenient reading
def test_lenient_reading_fills_map_server_defaults_with_a_warning(folder: Path, caplog) -> None:
    path = dump(folder, {"image": "m.pgm", "resolution": 0.1, "origin": [0, 0, 0]})
    refused(path, "lacks required key(s) free_thresh, occupied_thresh, negate")
    with caplog.at_level(logging.WARNING, logger="igprm.mapio"):
        grid = mapio.load_map(path, strict=False)
        _, meta = mapio.read_map_values(path, strict=False)
    assert (meta.free_thresh, meta.occupied_thresh, meta.negate) == (0.196, 0.65, False)
    assert grid.occupancy.tolist() == [[True, True, False]] and grid.resolution == 0.1
    assert "lacks free_thresh, occupied_thresh, negate" in caplog.text
    assert "map_server itself refuses this file" in caplog.text


def test_lenient_reading_fills_only_what_is_missing(folder: Path) -> None:
    path = dump(folder, {**{k: v for k, v in FULL.items() if k != "negate"}, "free_thresh": 0.25})
    meta = mapio.read_map_yaml(path, strict=False)
    assert (meta.free_thresh, meta.occupied_thresh, meta.negate) == (0.25, 0.65, False)


@pytest.mark.parametrize("key", ["image", "resolution", "origin"])
def test_lenient_reading_still_needs_image_resolution_and_origin(folder: Path, key: str) -> None:
    message = refused(dump(folder, {k: v for k, v in FULL.items() if k != key}), f"lacks required key(s) {key}",
                      strict=False)
    assert "strict=False" not in message  # no lenient hint where leniency does not help


def test_lenient_reading_still_checks_values(folder: Path) -> None:
    refused(dump(folder, {**FULL, "free_thresh": "low"}), "'free_thresh' must be a number", strict=False)


# ------------------------------------------------------------------ what igprm writes
def _written_yamls(tmp_path: Path) -> list[Path]:
    grid = Grid(np.array([[True, False], [False, False]]), 0.05, (1.0, 2.0, 0.0))
    out = [mapio.save_map(grid, tmp_path / f"{mode}.yaml", mode=mode) for mode in mapio.MODES]
    out.append(mapio.save_map(grid, tmp_path / "neg.yaml", negate=True))
    out.append(exports.write_nav2_mask(np.zeros(grid.shape), grid, tmp_path / "mask.yaml"))
    from igprm.regions import regions_from_masks

    places = regions_from_masks({"desk": np.array([[False, True], [True, True]])}, grid)
    out.append(exports.write_keepout_mask(tmp_path / "keepout.yaml", grid, places))
    return out


def test_every_yaml_igprm_writes_has_every_required_key(tmp_path: Path) -> None:
    for path in _written_yamls(tmp_path):
        doc = yaml.safe_load(path.read_text())
        assert set(mapio.REQUIRED_KEYS) <= set(doc), (path.name, doc)
        assert isinstance(doc["negate"], int) and len(doc["origin"]) == 3
        mapio.load_map(path)  # strict


@pytest.mark.parametrize("name", sorted(mapio.bundled_maps()))
def test_bundled_yamls_have_every_required_key(name: str) -> None:
    path = mapio.bundled_map_path(name)
    doc = yaml.safe_load(path.read_text())
    assert set(mapio.REQUIRED_KEYS) <= set(doc)
    assert not set(doc) - {*mapio.REQUIRED_KEYS, "mode"}
