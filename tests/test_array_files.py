"""Every reader of array files refuses arrays it cannot use (objects, strings, records,
dates, complex numbers, the wrong number of dimensions) through one check
(igprm.arraycheck.check_plain_array), with one IgprmError line naming the file and the
dtype; and YAML alias bombs are refused by the one YAML reader before anything walks them."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import fuzzing
from igprm import mapio
from igprm.arraycheck import check_plain_array
from igprm.cli import main
from igprm.dropin.layers import check_layer
from igprm.dropin.storage import load_map_roadmap
from igprm.errors import CostMapError, IgprmError, MapError, ParameterError, RegionError
from igprm.grid import Grid
from igprm.regions import load_regions

#: name -> (array, the dtype as the message gives it)
UNUSABLE = {
    "byte_strings": (np.array([[b"ab", b"cd"], [b"ef", b"gh"]]), "|S2"),
    "text": (np.array([["ab", "cd"], ["ef", "gh"]]), "<U2"),
    "records": (np.zeros((2, 2), dtype=[("a", "<i4"), ("b", "<f8")]), "('a', '<i4')"),
    "dates": (np.full((2, 2), np.datetime64("2026-01-01", "s")), "datetime64[s]"),
    "time_spans": (np.zeros((2, 2), "m8[s]"), "timedelta64[s]"),
    "complex": (np.ones((2, 2), complex), "complex128"),
    "raw_bytes": (np.zeros((2, 2), "V8"), "|V8"),
}
BAD_SHAPES = {"cube": np.zeros((2, 2, 2)), "vector": np.zeros(4), "scalar": np.float64(0.5), "empty": np.zeros((0, 3))}


def one_line(exc: pytest.ExceptionInfo, *fragments: str) -> str:
    message = str(exc.value)
    assert message.strip() and "\n" not in message, message
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    return message


# ------------------------------------------------------------------ the reproducer
def test_a_cost_map_of_byte_strings_is_refused_naming_file_and_dtype(tmp_path: Path) -> None:
    np.save(tmp_path / "strings.npy", np.array([[b"ab", b"cd"], [b"ef", b"gh"]]))
    with pytest.raises(CostMapError) as info:
        mapio.load_cost_map(tmp_path / "strings.npy")
    one_line(info, "strings.npy", "|S2", "byte strings")


def test_plan_with_a_cost_map_of_byte_strings_exits_1_with_one_line(tmp_path: Path, capsys) -> None:
    np.save(tmp_path / "m.npy", np.zeros((2, 2), bool))
    np.save(tmp_path / "strings.npy", np.array([[b"ab", b"cd"], [b"ef", b"gh"]]))
    code = main(["plan", "--map", str(tmp_path / "m.npy"), "--cost", str(tmp_path / "strings.npy"),
                 "--start", "0,0", "--goal", "1,1"])
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert len(err.splitlines()) == 1 and "strings.npy" in err and "|S2" in err, err
    assert "Traceback" not in err


# ------------------------------------------------------------------ every .npy reader
def _readers(tmp_path: Path) -> dict:
    return {"map": (lambda p: mapio.load_map(p), MapError),
            "cost": (lambda p: mapio.load_cost_map(p, (2, 2)), CostMapError),
            "layer": (lambda p: check_layer(p, "step_height", (2, 2)), MapError)}


@pytest.mark.parametrize("reader", ["map", "cost", "layer"])
@pytest.mark.parametrize("name", sorted(UNUSABLE))
def test_npy_readers_refuse_unusable_dtypes(tmp_path: Path, reader: str, name: str) -> None:
    arr, dtype = UNUSABLE[name]
    path = tmp_path / f"{name}.npy"
    np.save(path, arr)
    read, error = _readers(tmp_path)[reader]
    with pytest.raises(error) as info:
        read(path)
    one_line(info, f"{name}.npy", dtype)


@pytest.mark.parametrize("reader", ["map", "cost", "layer"])
@pytest.mark.parametrize("name", sorted(BAD_SHAPES))
def test_npy_readers_refuse_shapes_they_cannot_use(tmp_path: Path, reader: str, name: str) -> None:
    arr = BAD_SHAPES[name]
    path = tmp_path / f"{name}.npy"
    np.save(path, arr)
    read, error = _readers(tmp_path)[reader]
    with pytest.raises(error) as info:
        read(path)
    one_line(info, f"{name}.npy", f"shape {tuple(np.shape(arr))}", "dtype float64", "2-D (H, W)")


def test_plain_arrays_still_read(tmp_path: Path) -> None:
    for dtype in (bool, np.uint8, np.int32, np.float16, np.float32, ">f8"):
        np.save(tmp_path / "ok.npy", np.eye(2, dtype=dtype))
        assert mapio.load_map(tmp_path / "ok.npy").occupancy.tolist() == [[True, False], [False, True]]
        assert mapio.load_cost_map(tmp_path / "ok.npy").tolist() == [[1.0, 0.0], [0.0, 1.0]]


def test_in_memory_maps_and_cost_maps_use_the_same_rule() -> None:
    arr, dtype = UNUSABLE["time_spans"]
    with pytest.raises(MapError) as info:
        Grid(arr)
    one_line(info, "occupancy", dtype)
    with pytest.raises(CostMapError) as info:
        mapio.check_cost_map(arr)
    one_line(info, "cost map", dtype)


def test_the_check_names_what_each_dtype_holds() -> None:
    for name, (arr, _) in UNUSABLE.items():
        with pytest.raises(ParameterError) as info:
            check_plain_array(arr.dtype, arr.shape, "x.npz: entry 'a'", ParameterError)
        words = name.replace("_", " ").replace("complex", "complex numbers").replace("records", "fields a, b")
        one_line(info, "x.npz: entry 'a'", words)
    check_plain_array(np.dtype(bool), (0,), "any shape")  # ndim=None: any shape, empty included


# ------------------------------------------------------------------ roadmap files
@pytest.mark.parametrize("entry", ["points", "weights", "occupancy"])
def test_a_roadmap_with_a_text_entry_is_refused_naming_the_entry(tmp_path: Path, entry: str) -> None:
    path = fuzzing.seeds_roadmap(tmp_path)[0]
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays[entry] = arrays[entry].astype(str)
    np.savez_compressed(path, **arrays)
    with pytest.raises(ParameterError) as info:
        load_map_roadmap(path)
    one_line(info, path.name, f"'{entry}'", "<U")


# ------------------------------------------------------------------ YAML found by the seeds 0-2 runs
def test_yaml_alias_bombs_in_a_label_table_are_refused_fast(tmp_path: Path) -> None:
    """Seed 0 of the regions fuzz run: an alias bomb as the table's 'image' (or its
    'resolution', 'origin') took 16-22 s, printing the value in the message."""
    fuzzing.seeds_regions(tmp_path)
    table = tmp_path / "rooms.labels.yaml"
    text = table.read_text()
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x]", *(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 8)}]" for i in range(1, 9))]
    for key in ("image", "resolution", "origin"):
        table.write_text(text + "\n" + "\n".join(lines) + f"\n{key}: *a8\n")
        t = time.perf_counter()
        with pytest.raises(RegionError) as info:
            load_regions(table)
        assert time.perf_counter() - t < 1.0
        one_line(info, "alias bomb")


def test_yaml_aliases_within_the_allowance_still_read() -> None:
    doc = mapio.safe_load_yaml("origin: &o [1.0, 2.0, 0.0]\nother: *o\nbase: &b {a: 1}\nmerged: {<<: *b, c: 2}\n")
    assert doc["other"] == [1.0, 2.0, 0.0] and doc["merged"] == {"a": 1, "c": 2}


def test_a_map_yaml_naming_an_image_too_long_for_the_file_system_is_not_found(tmp_path: Path) -> None:
    """Seed 2 of the map_yaml fuzz run: a 10,000-character 'image' raised OSError (File
    name too long) from Path.exists."""
    (tmp_path / "m.yaml").write_text(f"image: {'a' * 10_000}\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(MapError) as info:
        mapio.load_map(tmp_path / "m.yaml")
    one_line(info, "not found")
    with pytest.raises(IgprmError) as info:
        mapio.load_map(tmp_path / ("b" * 300 + ".npy"))
    one_line(info, "not found")


# ------------------------------------------------------------------ other .npz readers
def test_a_dataset_split_with_a_text_array_is_refused_naming_it(tmp_path: Path) -> None:
    import json

    from igprm.dataset import build_dataset, load_dataset
    from igprm.errors import DatasetError
    from igprm.hashing import file_sha256

    build_dataset("synthetic", tmp_path, seed=3, counts={"train": 1, "val": 1, "test": 1}, progress=False)
    path = tmp_path / "val.npz"
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["occupancy"] = arrays["occupancy"].astype(str)
    np.savez_compressed(path, **arrays)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    manifest["files"]["val"]["sha256"] = file_sha256(path)  # damaged consistently, past the hash check
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError) as info:
        load_dataset(tmp_path, "val")
    one_line(info, "val.npz", "'occupancy'", "<U")


def test_a_reader_file_with_a_text_array_is_refused_naming_it(tmp_path: Path) -> None:
    from igprm.errors import ModelError
    from igprm.understanding.reader import Reader

    path = tmp_path / "reader.npz"
    np.savez_compressed(path, __meta__=np.frombuffer(b"{}", np.uint8), coef=np.array([["a"]]),
                        intercept=np.zeros(1), vectors=np.zeros((1, 1)))
    with pytest.raises(ModelError) as info:
        Reader.load(path)
    one_line(info, "reader.npz", "'coef'", "<U1")
