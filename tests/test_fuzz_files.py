"""Mutation fuzzing of every file kind igprm reads (harness: tests/fuzzing.py; numbers:
docs/fuzzing.md). A short run per kind in the default suite, 1,000 cases per kind and
seed (0, 1, 2) under an address-space cap in the slow run; plus the size guards the
fuzzers rely on."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import fuzzing
from igprm import mapio
from igprm.errors import CostMapError, IgprmError, MapError
from igprm.maplimits import MAX_MAP_PIXELS_ENV

SHORT_CASES = 100
LONG_CASES = 1000
#: Seeds of the slow runs: each gives other cases (seeds 0 and 2 found bugs seed 1 did not).
LONG_SEEDS = (0, 1, 2)
#: Address-space cap of a slow-run fuzz process (MiB): the documented memory bound.
LONG_MEMORY_CAP_MIB = 3072
#: Kinds with a finding still open in a module this suite does not own (reason shown).
OPEN_FINDINGS: dict[str, str] = {}


def kinds() -> list:
    return [pytest.param(k, marks=pytest.mark.xfail(reason=OPEN_FINDINGS[k], strict=False))
            if k in OPEN_FINDINGS else k for k in sorted(fuzzing.KINDS)]


# ------------------------------------------------------------------ the fuzz runs
@pytest.mark.parametrize("kind", kinds())
def test_short_fuzz_run_gives_only_loads_and_clear_errors(kind: str) -> None:
    report = fuzzing.fuzz(kind, SHORT_CASES, seed=0)
    assert report.cases == SHORT_CASES
    assert report.bad == 0, json.dumps(report.failures[:5], indent=1)
    # the mutations reach the readers' checks, and some damaged files still read
    assert report.counts["clear_error"] > SHORT_CASES // 2
    assert report.counts["loaded"] + report.counts["clear_error"] == SHORT_CASES


@pytest.mark.slow
@pytest.mark.parametrize("seed", LONG_SEEDS)
@pytest.mark.parametrize("kind", kinds())
def test_long_fuzz_run_under_a_memory_cap(kind: str, seed: int) -> None:
    script = Path(fuzzing.__file__)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    run = subprocess.run([sys.executable, str(script), kind, "--cases", str(LONG_CASES), "--seed", str(seed), "--json",
                          "--memory-cap-mib", str(LONG_MEMORY_CAP_MIB)],
                         capture_output=True, text=True, timeout=900, env=env)
    lines = [line for line in run.stdout.splitlines() if line.startswith("{")]
    assert lines, run.stderr[-2000:]
    report = json.loads(lines[-1])
    assert report["cases"] == LONG_CASES
    assert report["other"] == report["timeout"] == report["unclear_error"] == 0, report["failures"][:5]
    assert report["peak_rss_mib"] < LONG_MEMORY_CAP_MIB
    assert run.returncode == 0


def test_cases_are_reproducible_one_by_one() -> None:
    a, b = fuzzing.fuzz("map_yaml", 30, seed=4), fuzzing.fuzz("map_yaml", 30, seed=4)
    assert a.counts == b.counts
    kind = fuzzing.KINDS["map_yaml"]
    data = b"image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
    same = [fuzzing.mutate(data, kind, fuzzing.random.Random("4:map_yaml:7")) for _ in range(2)]
    assert same[0] == same[1]
    others = {fuzzing.mutate(data, kind, fuzzing.random.Random(f"4:map_yaml:{i}"))[0] for i in range(20)}
    assert len(others) > 10


def _probe(monkeypatch: pytest.MonkeyPatch, read) -> None:
    def seeds(folder: Path) -> list[Path]:
        (folder / "x.bin").write_bytes(b"0123456789" * 4)
        return [folder / "x.bin"]

    monkeypatch.setitem(fuzzing.KINDS, "probe", fuzzing.FileKind("probe", seeds, read))


def test_the_harness_counts_a_leaked_exception_as_a_bug(monkeypatch: pytest.MonkeyPatch) -> None:
    def read(path: Path) -> None:
        raise KeyError("leaked")

    _probe(monkeypatch, read)
    report = fuzzing.fuzz("probe", 5)
    assert report.counts["other"] == report.bad == 5
    assert all("KeyError" in f["error"] for f in report.failures)


def test_the_harness_counts_a_one_line_igprm_error_as_clear(monkeypatch: pytest.MonkeyPatch) -> None:
    def read(path: Path) -> None:
        raise MapError(f"{path}: bad")

    _probe(monkeypatch, read)
    report = fuzzing.fuzz("probe", 5)
    assert report.counts["clear_error"] == 5 and report.bad == 0


def test_a_reader_that_hangs_is_cut_off_at_the_time_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    def read(path: Path) -> None:
        while True:
            time.sleep(0.01)

    _probe(monkeypatch, read)
    t = time.perf_counter()
    report = fuzzing.fuzz("probe", 3, time_limit_s=0.1)
    assert report.counts["timeout"] == 3 and time.perf_counter() - t < 3


def test_a_multi_line_message_is_not_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def read(path: Path) -> None:
        raise MapError("first line\n  in <unicode string>, line 2")

    _probe(monkeypatch, read)
    assert fuzzing.fuzz("probe", 2).counts["unclear_error"] == 2


# ------------------------------------------------------------------ size guards
def png_claiming(width: int, height: int) -> bytes:
    """A valid 1x1 grey PNG whose IHDR (CRC fixed) claims ``width`` x ``height``."""
    import io

    buf = io.BytesIO()
    Image.fromarray(np.zeros((1, 1), np.uint8)).save(buf, format="PNG")
    chunks = fuzzing._png_chunks(buf.getvalue())
    assert chunks is not None
    ihdr = bytearray(chunks[0][1])
    ihdr[0:8] = struct.pack(">II", width, height)
    return fuzzing._png_build([(b"IHDR", bytes(ihdr)), *chunks[1:]])


@pytest.mark.parametrize("width, height", [(6000, 5000), (100_000, 100_000), (2**31 - 1, 2**31 - 1)])
def test_images_declaring_more_than_the_map_limit_are_refused_from_the_header(tmp_path: Path, width: int,
                                                                              height: int) -> None:
    png = tmp_path / "bomb.png"
    png.write_bytes(png_claiming(width, height))
    pgm = tmp_path / "bomb.pgm"
    pgm.write_bytes(b"P5\n%d %d\n255\n" % (width, height) + b"\x00" * 16)
    for path in (png, pgm):
        with pytest.raises(MapError, match=r"bomb\.(png|pgm)") as info:
            mapio.load_map(path)
        assert "limit" in str(info.value)
        with pytest.raises(CostMapError, match="limit"):
            mapio.load_cost_map(path)


def test_the_limit_follows_the_environment_variable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    Image.fromarray(np.full((40, 50), 254, np.uint8)).save(tmp_path / "m.png")
    np.save(tmp_path / "m.npy", np.zeros((40, 50), bool))
    assert mapio.load_map(tmp_path / "m.png").shape == (40, 50)
    monkeypatch.setenv(MAX_MAP_PIXELS_ENV, "1999")
    for name in ("m.png", "m.npy"):
        with pytest.raises(MapError, match="above the limit of 1,999 px"):
            mapio.load_map(tmp_path / name)
    monkeypatch.setenv(MAX_MAP_PIXELS_ENV, "2000")
    assert mapio.load_map(tmp_path / "m.npy").shape == (40, 50)


def test_pillows_decompression_bomb_guard_surfaces_as_map_error(tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    Image.fromarray(np.full((40, 50), 254, np.uint8)).save(tmp_path / "m.png")
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 500)  # Pillow errors above twice this
    with pytest.raises(MapError, match="Pillow's safety limit"):
        mapio.load_map(tmp_path / "m.png")
    with pytest.raises(CostMapError, match="Pillow's safety limit"):
        mapio.load_cost_map(tmp_path / "m.png")


@pytest.mark.parametrize("shape", ["(100000, 100000)", "(2**40,)", "(6000, 5000)"])
def test_npy_declaring_a_giant_shape_is_refused_before_reading(tmp_path: Path, shape: str) -> None:
    path = tmp_path / "big.npy"
    np.save(path, np.zeros((2, 2), np.float64))
    data = path.read_bytes().replace(b"'shape': (2, 2)", f"'shape': {shape}".encode())
    path.write_bytes(data)
    with pytest.raises(MapError, match="above the limit|not a plain .npy"):
        mapio.load_map(path)
    with pytest.raises(CostMapError, match="above the limit|not a plain .npy"):
        mapio.load_cost_map(path)


def test_truncated_npy_is_refused_with_the_byte_counts(tmp_path: Path) -> None:
    path = tmp_path / "cut.npy"
    np.save(path, np.zeros((20, 20), np.float64))
    path.write_bytes(path.read_bytes()[:-100])
    with pytest.raises(MapError, match="truncated .npy file: the header declares 3,200 bytes"):
        mapio.load_map(path)


@pytest.mark.parametrize("descr", ["'|O'", "[('a', '<i4'), ('b', '<i4')]"])
def test_npy_of_objects_or_records_is_refused(tmp_path: Path, descr: str) -> None:
    path = tmp_path / "odd.npy"
    if descr == "'|O'":
        np.save(path, np.array([[1, 2]], dtype=object), allow_pickle=True)
    else:
        np.save(path, np.zeros((2, 2), dtype=[("a", "<i4"), ("b", "<i4")]))
    with pytest.raises(MapError, match="odd.npy"):
        mapio.load_map(path)


def test_yaml_alias_bombs_and_deep_nesting_are_refused_fast(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 1\n255\n\x00\xfe")
    laughs = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    laughs += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 10)]
    bodies = {"laughs.yaml": "\n".join(laughs) + "\nimage: *a9\nresolution: *a9\norigin: *a9\n",
              "deep.yaml": "image: m.pgm\nresolution: " + "[" * 20_000 + "]" * 20_000 + "\n"}
    for name, body in bodies.items():
        (tmp_path / name).write_text(body)
        t = time.perf_counter()
        with pytest.raises(IgprmError) as info:
            mapio.load_map(tmp_path / name)
        assert time.perf_counter() - t < 1.0, name
        assert "\n" not in str(info.value) and len(str(info.value)) < 600


def test_png_with_a_huge_compressed_text_chunk_reads(tmp_path: Path) -> None:
    import io

    buf = io.BytesIO()
    Image.fromarray(np.full((3, 4), 254, np.uint8)).save(buf, format="PNG")
    chunks = fuzzing._png_chunks(buf.getvalue())
    assert chunks is not None
    bomb = (b"zTXt", b"k\x00\x00" + zlib.compress(b"x" * 50_000_000))
    (tmp_path / "t.png").write_bytes(fuzzing._png_build([chunks[0], bomb, *chunks[1:]]))
    try:
        grid = mapio.load_map(tmp_path / "t.png")
    except MapError:
        return  # Pillow's text-chunk limit refused it: also fine
    assert grid.shape == (3, 4)
