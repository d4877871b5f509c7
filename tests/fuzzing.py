"""Seeded mutation fuzzing of every file kind igprm reads (docs/fuzzing.md).

A *file kind* is one entry of :data:`KINDS`: a function that writes valid seed files into
a folder, the reader to call on a (mutated) file, and the structural mutators that know
its format (on top of the byte mutators every kind gets). Each case copies the seeds into
a fresh folder, mutates one seed file 1 to 3 times and calls the reader under a per-case
time limit. The outcome is one of:

* ``loaded``: the reader returned;
* ``clear_error``: it raised an :class:`igprm.IgprmError` with a one-line message;
* ``unclear_error``: an IgprmError with an empty or multi-line message;
* ``other``: any other exception (a bug: the reader let a library error through);
* ``timeout``: the case ran past its time limit.

Only the first two are acceptable. Case ``i`` of kind ``k`` under seed ``s`` is
reproducible on its own: its random generator is seeded with ``"s:k:i"``.

Run from the command line (the slow tests do, under an address-space limit)::

    .venv/bin/python tests/fuzzing.py map_yaml --cases 1000 --seed 1 --json
"""

from __future__ import annotations

import argparse
import io
import json
import random
import re
import resource
import shutil
import signal
import struct
import sys
import tempfile
import time
import traceback
import warnings
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import yaml
from PIL import Image

OUTCOMES = ("loaded", "clear_error", "unclear_error", "other", "timeout")
#: Per-case wall-clock limit (s) and the default address-space cap of a fuzz process (bytes).
CASE_TIME_LIMIT_S = 5.0
MEMORY_CAP_BYTES = 3 * 1024**3

Mutator = Callable[[bytes, random.Random], bytes]


class CaseTimeout(BaseException):
    """Raised by the alarm inside a case that ran past its limit (a BaseException, so that
    no ``except Exception`` in the code under test can swallow it)."""


# ------------------------------------------------------------------ byte mutators
INTERESTING = [b"\x00", b"\xff", b"\x7f", b"\x80", b"\xfe", b"9", b"-", b"\n", b" ", b"\r\n", b"\t"]
BIG_NUMBERS = [b"0", b"-1", b"65535", b"65536", b"2147483647", b"4294967296", b"99999999999999999999",
               b"1e309", b"nan", b"-0", b"0x10", b"1.5"]


def flip_bits(data: bytes, rng: random.Random) -> bytes:
    if not data:
        return data
    buf = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(len(buf))
        buf[i] ^= 1 << rng.randrange(8)
    return bytes(buf)


def set_bytes(data: bytes, rng: random.Random) -> bytes:
    if not data:
        return rng.choice(INTERESTING)
    buf = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        i = rng.randrange(len(buf))
        piece = rng.choice(INTERESTING)
        buf[i:i + len(piece)] = piece
    return bytes(buf)


def delete_range(data: bytes, rng: random.Random) -> bytes:
    if len(data) < 2:
        return b""
    i = rng.randrange(len(data))
    return data[:i] + data[i + rng.randint(1, max(1, len(data) // 4)):]


def insert_random(data: bytes, rng: random.Random) -> bytes:
    i = rng.randint(0, len(data))
    junk = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    return data[:i] + junk + data[i:]


def duplicate_range(data: bytes, rng: random.Random) -> bytes:
    if not data:
        return data
    i = rng.randrange(len(data))
    j = min(len(data), i + rng.randint(1, 256))
    return data[:j] + data[i:j] * rng.randint(1, 8) + data[j:]


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[:rng.randint(0, max(0, len(data) - 1))]


def replace_number(data: bytes, rng: random.Random) -> bytes:
    """Replace one run of ASCII digits with a big, negative or odd number."""
    runs = [(m.start(), m.end()) for m in _DIGITS.finditer(data)]
    if not runs:
        return insert_random(data, rng)
    a, b = rng.choice(runs)
    return data[:a] + rng.choice(BIG_NUMBERS) + data[b:]


_DIGITS = re.compile(rb"\d+")

BYTE_MUTATORS: tuple[Mutator, ...] = (flip_bits, set_bytes, delete_range, insert_random, duplicate_range,
                                      truncate, replace_number)


# ------------------------------------------------------------------ structural helpers
ODD_VALUES: list[Any] = [None, True, False, "", "x", "0.05", "1_0", -1, 0, 1, 2**70, -2**70, 1e308, -1e308,
                         float("nan"), float("inf"), [], [1, 2], [0, 0, 0], [[1]], {}, {"a": 1}, "é" * 3,
                         "a" * 10_000, 0.5, "trinary", "RAW"]


def odd_value(rng: random.Random, depth: int = 0) -> Any:
    value = rng.choice(ODD_VALUES)
    if depth < 2 and rng.random() < 0.1:
        return [odd_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    return value


def mutate_tree(doc: Any, rng: random.Random) -> Any:
    """One structural edit somewhere in a JSON/YAML document: drop, rename, replace a key or
    value, add a key, or wrap a value in a list."""
    if isinstance(doc, dict) and doc:
        key = rng.choice(list(doc))
        op = rng.randrange(6)
        out = dict(doc)
        if op == 0:
            del out[key]
        elif op == 1:
            new = str(key)
            i = rng.randrange(max(1, len(new)))
            out[new[:i] + rng.choice("aeiox_") + new[i + 1:]] = out.pop(key)
        elif op == 2:
            out[key] = odd_value(rng)
        elif op == 3:
            out[rng.choice(["extra", "zz", 1, "image2", ""])] = odd_value(rng)
        elif op == 4:
            out[key] = [out[key]]
        else:
            out[key] = mutate_tree(out[key], rng)
        return out
    if isinstance(doc, list) and doc:
        out_list = list(doc)
        i = rng.randrange(len(out_list))
        op = rng.randrange(4)
        if op == 0:
            del out_list[i]
        elif op == 1:
            out_list[i] = odd_value(rng)
        elif op == 2:
            out_list.append(odd_value(rng))
        else:
            out_list[i] = mutate_tree(out_list[i], rng)
        return out_list
    return odd_value(rng)


def _yaml_tree(data: bytes, rng: random.Random) -> bytes:
    try:
        doc = yaml.load(data.decode("utf-8"), Loader=YAML_LOADER)
    except Exception:
        return flip_bits(data, rng)
    return yaml.dump(mutate_tree(doc, rng), Dumper=YAML_DUMPER, sort_keys=False, allow_unicode=True).encode()


def _json_tree(data: bytes, rng: random.Random) -> bytes:
    try:
        doc = json.loads(data.decode("utf-8"))
    except Exception:
        return flip_bits(data, rng)
    return json.dumps(mutate_tree(doc, rng)).encode()


def _yaml_bomb(data: bytes, rng: random.Random) -> bytes:
    """Append aliases that expand exponentially ("billion laughs") or nest deeply."""
    if rng.random() < 0.5:
        lines = ["a0: &a0 [x, x, x, x, x, x, x, x]"]
        lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 8)}]" for i in range(1, 9)]
        key = rng.choice(["origin", "image", "resolution", "negate", "regions", "extra"])
        return data + ("\n" + "\n".join(lines) + f"\n{key}: *a8\n").encode()
    depth = rng.choice([100, 1000, 5000])
    return data + b"\nextra: " + b"[" * depth + b"]" * depth + b"\n"


YAML_MUTATORS: tuple[Mutator, ...] = (_yaml_tree, _yaml_tree, _yaml_tree, _yaml_bomb)
YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
YAML_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
def _json_bomb(data: bytes, rng: random.Random) -> bytes:
    """Nest the document (or a value in it) tens of thousands of brackets deep."""
    depth = rng.choice([1000, 50_000])
    if rng.random() < 0.5:
        return b"[" * depth + data + b"]" * depth
    i = data.find(b":")
    return data if i < 0 else data[:i + 1] + b"[" * depth + b"1" + b"]" * depth + b"," + data[i + 1:]


JSON_MUTATORS: tuple[Mutator, ...] = (_json_tree, _json_tree, _json_tree, _json_bomb)


#: Values a route graph's ids, ends, costs and coordinates are set to (duplicates, signs,
#: the uint16 edge, types Nav2 would read otherwise).
ROUTE_VALUES = (-1, 0, 1, 65535, 65536, 2**32, 1.5, "3", None, True, float("nan"), float("inf"), -0.0, [], {})


def _route_features(data: bytes, rng: random.Random) -> bytes:
    """One edit of a route graph's features: an id, an end, a cost, ``overridable``, a
    coordinate or the metadata set to an odd value, another feature's id copied, a feature's
    properties or geometry mutated, or every node (or every edge) removed."""
    try:
        doc = json.loads(data.decode("utf-8"))
        features = doc["features"]
        assert isinstance(features, list) and features
    except Exception:
        return _json_tree(data, rng)
    op = rng.randrange(6)
    f = rng.choice(features)
    if not isinstance(f, dict) or not isinstance(f.get("properties"), dict):
        return _json_tree(data, rng)
    props = f["properties"]
    if op == 0:
        props[rng.choice(["id", "startid", "endid", "cost", "overridable", "frame"])] = rng.choice(ROUTE_VALUES)
    elif op == 1:
        other = rng.choice(features)
        if isinstance(other, dict) and isinstance(other.get("properties"), dict) and "id" in other["properties"]:
            props[rng.choice(["id", "startid", "endid"])] = other["properties"]["id"]
    elif op == 2 and isinstance(f.get("geometry"), dict):
        coords = f["geometry"].get("coordinates")
        if isinstance(coords, list) and coords:
            coords[rng.randrange(len(coords))] = rng.choice(ROUTE_VALUES)
    elif op == 3:
        props["metadata"] = rng.choice([{"class": rng.choice(ROUTE_VALUES)}, rng.choice(ROUTE_VALUES),
                                        {"class": "lab", "speed_limit": rng.choice(ROUTE_VALUES)}])
    elif op == 4:
        key = rng.choice(["properties", "geometry"])
        f[key] = mutate_tree(f.get(key), rng)
    else:
        point = rng.random() < 0.5
        doc["features"] = [g for g in features if not isinstance(g, dict) or not isinstance(g.get("geometry"), dict)
                           or (g["geometry"].get("type") == "Point") != point]
    return json.dumps(doc).encode()


ROUTE_MUTATORS: tuple[Mutator, ...] = (_route_features, _route_features, _route_features, _json_tree, _json_bomb)


# ------------------------------------------------------------------ image mutators
GIANT_SIDES = [0, 1, 4999, 5001, 65535, 65536, 100_000, 2**31 - 1, 2**31, 2**32 - 1]


def _pgm_header(data: bytes, rng: random.Random) -> bytes:
    """Rewrite a PGM's header: magic, width, height, maxval (giant, zero, odd)."""
    m = re.match(rb"(P[1-7])(\s+(?:#[^\n]*\n\s*)*)(\d+)\s+(\d+)\s+(\d+)\s", data)
    if m is None:
        return replace_number(data, rng)
    magic, w, h, maxval = m.group(1), int(m.group(3)), int(m.group(4)), int(m.group(5))
    op = rng.randrange(4)
    if op == 0:
        magic = rng.choice([b"P1", b"P2", b"P3", b"P4", b"P5", b"P6", b"P7", b"P8", b"P0", b"PX", b"p5"])
    elif op == 1:
        w, h = rng.choice(GIANT_SIDES), rng.choice(GIANT_SIDES)
    elif op == 2:
        maxval = rng.choice([0, 1, 254, 256, 65535, 65536, 2**31])
    else:
        w = rng.choice(GIANT_SIDES)
    return magic + b"\n%d %d\n%d\n" % (w, h, maxval) + data[m.end():]


def _png_chunks(data: bytes) -> list[tuple[bytes, bytes]] | None:
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        return None
    out, i = [], 8
    while i + 8 <= len(data):
        (n,) = struct.unpack(">I", data[i:i + 4])
        kind = data[i + 4:i + 8]
        out.append((kind, data[i + 8:i + 8 + n]))
        i += 12 + n
    return out


def _png_build(chunks: Sequence[tuple[bytes, bytes]]) -> bytes:
    parts = [b"\x89PNG\r\n\x1a\n"]
    for kind, body in chunks:
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        parts.append(struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc))
    return b"".join(parts)


def _png_structure(data: bytes, rng: random.Random) -> bytes:
    """Edit a PNG with valid CRCs so that Pillow reads past them: a giant or zero IHDR size,
    another bit depth or colour type, damaged or recompressed IDAT data, dropped chunks."""
    chunks = _png_chunks(data)
    if not chunks:
        return flip_bits(data, rng)
    op = rng.randrange(5)
    out = list(chunks)
    idx = {k: i for i, (k, _) in enumerate(out)}
    if op == 0 and b"IHDR" in idx:
        body = bytearray(out[idx[b"IHDR"]][1])
        body[0:8] = struct.pack(">II", rng.choice(GIANT_SIDES), rng.choice(GIANT_SIDES))
        out[idx[b"IHDR"]] = (b"IHDR", bytes(body))
    elif op == 1 and b"IHDR" in idx:
        body = bytearray(out[idx[b"IHDR"]][1])
        body[8] = rng.choice([1, 2, 4, 8, 16, 3, 0, 255])
        body[9] = rng.choice([0, 2, 3, 4, 6, 1, 7])
        out[idx[b"IHDR"]] = (b"IHDR", bytes(body))
    elif op == 2 and b"IDAT" in idx:
        raw = out[idx[b"IDAT"]][1]
        try:
            plain = zlib.decompress(raw)
            plain = rng.choice(BYTE_MUTATORS)(plain, rng)
            out[idx[b"IDAT"]] = (b"IDAT", zlib.compress(plain))
        except zlib.error:
            out[idx[b"IDAT"]] = (b"IDAT", flip_bits(raw, rng))
    elif op == 3:
        del out[rng.randrange(len(out))]
    else:  # a huge text chunk or many IDATs
        if rng.random() < 0.5:
            out.insert(1, (b"zTXt", b"k\x00\x00" + zlib.compress(b"x" * 5_000_000)))
        else:
            out.insert(1, (b"tEXt", b"k\x00" + b"y" * rng.randint(1, 100_000)))
    return _png_build(out)


def _wrong_magic(data: bytes, rng: random.Random) -> bytes:
    magic = rng.choice([b"\x89PNG\r\n\x1a\n", b"P5\n", b"P2\n", b"GIF89a", b"BM", b"\xff\xd8\xff", b"II*\x00",
                        b"\x93NUMPY", b"PK\x03\x04", b"\x00\x00\x01\x00", b"8BPS", b"RIFF"])
    return magic + data[rng.randint(0, min(len(data), 8)):]


IMAGE_MUTATORS: tuple[Mutator, ...] = (_pgm_header, _pgm_header, _png_structure, _png_structure, _png_structure,
                                       _wrong_magic)


# ------------------------------------------------------------------ .npy mutators
NPY_DESCRS = ["'|O'", "'<c16'", "'|V8'", "[('a', '<i4')]", "'<M8[s]'", "'|S5'", "'>f8'", "'<f2'", "'|b1'", "'<u8'",
              "'bogus'", "3", "'<U3'"]
NPY_SHAPES = ["()", "(0,)", "(3,)", "(2, 2, 2)", "(0, 5)", "(-1, 4)", "(100000, 100000)", "(5001, 5000)",
              "(2**40,)", "(4, 'a')", "(4, 4.0)", "[4, 4]"]


def _npy_header(data: bytes, rng: random.Random) -> bytes:
    m = re.search(rb"\{.*?\}", data[:512], re.S)
    if m is None:
        return flip_bits(data, rng)
    header = m.group(0).decode("latin1")
    op = rng.randrange(4)
    if op == 0:
        header = re.sub(r"'descr': [^,]+,", f"'descr': {rng.choice(NPY_DESCRS)},", header)
    elif op == 1:
        header = re.sub(r"'shape': \([^)]*\)", f"'shape': {rng.choice(NPY_SHAPES)}", header)
    elif op == 2:
        header = header.replace("False", "True") if "False" in header else header.replace("True", "False")
    else:
        header = header[:rng.randrange(len(header))]
    return data[:m.start()] + header.encode("latin1") + data[m.end():]


NPY_MUTATORS: tuple[Mutator, ...] = (_npy_header, _npy_header, _npy_header)


# ------------------------------------------------------------------ .npz (roadmap) mutators
def _npz_arrays(data: bytes, rng: random.Random) -> bytes:
    """Rewrite a roadmap .npz with one entry changed: its JSON meta, an array's dtype,
    shape or values (NaN, huge, negative, out-of-range indices), or an entry dropped."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception:
        return flip_bits(data, rng)
    if not arrays:
        return data
    key = rng.choice(sorted(arrays))
    if key == "meta" and rng.random() < 0.8:
        try:
            meta = json.loads(str(arrays["meta"]))
            arrays["meta"] = np.array(json.dumps(mutate_tree(meta, rng)))
        except ValueError:
            arrays["meta"] = np.array("{")
    else:
        arr = arrays[key]
        op = rng.randrange(7)
        if op == 0:
            del arrays[key]
        elif op == 1:
            arrays[key] = arr.astype(rng.choice([np.float64, np.int8, np.uint8, np.int64, bool, np.complex64]))
        elif op == 2:
            arrays[key] = arr.reshape(-1)[: max(0, arr.size - rng.randint(1, 5))]
        elif op == 3 and arr.size and arr.dtype.kind in "fiu":
            out = arr.astype(np.float64).copy()
            out.flat[rng.randrange(out.size)] = rng.choice([np.nan, np.inf, -1.0, 1e30, -1e30, 2**40])
            arrays[key] = out.astype(arr.dtype) if arr.dtype.kind == "f" else out
        elif op == 4 and arr.size and arr.dtype.kind in "iu":
            out = arr.astype(np.int64)
            out.flat[rng.randrange(out.size)] = rng.choice([-1, 10**6, int(np.iinfo(arr.dtype).max)])
            arrays[key] = out
        elif op == 5:
            arrays[key] = np.zeros((0,) + arr.shape[1:], dtype=arr.dtype)
        else:
            arrays[key] = np.array("text")
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


NPZ_MUTATORS: tuple[Mutator, ...] = (_npz_arrays, _npz_arrays, _npz_arrays, _npz_arrays)


# ------------------------------------------------------------------ file kinds
@dataclass(frozen=True)
class FileKind:
    """One kind of file igprm reads.

    Attributes:
        name: the kind's name (``--kind``).
        make_seeds: writes valid seed files (and the files they refer to) into a folder and
            returns the ones to mutate.
        read: the reader under test, called on a mutated seed file.
        mutators: the kind's structural mutators (byte mutators are always added).
        byte_share: the share of cases mutated at the byte level only.
    """

    name: str
    make_seeds: Callable[[Path], list[Path]]
    read: Callable[[Path], Any]
    mutators: tuple[Mutator, ...] = ()
    byte_share: float = 0.5


def _room(h: int = 30, w: int = 40) -> np.ndarray:
    occ = np.zeros((h, w), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[:, w // 2] = True
    occ[h // 3: h // 3 + 6, w // 2] = False
    return occ


def _grid() -> Any:
    from igprm.grid import Grid

    occ = _room()
    unknown = np.zeros(occ.shape, dtype=np.float32)
    unknown[-5:, :5] = 1.0
    return Grid(occ | (unknown > 0), 0.05, (-1.0, 2.0, 0.0), {"unknown": unknown})


def seeds_map_yaml(folder: Path) -> list[Path]:
    from igprm.mapio import bundled_map_path, save_map

    out = [save_map(_grid(), folder / "tri.yaml"), save_map(_grid(), folder / "scale.yaml", mode="scale"),
           save_map(_grid(), folder / "raw.yaml", mode="raw", negate=False)]
    # a Nav2-style hand-written file: the corridor map's YAML text beside its own image
    src = bundled_map_path("avz5floor_closed_corridor_only")
    meta = yaml.safe_load(src.read_text())
    shutil.copy(src.parent / meta["image"], folder / meta["image"])
    (folder / "nav2.yaml").write_text(src.read_text())
    out.append(folder / "nav2.yaml")
    return out


def _read_map(path: Path) -> Any:
    from igprm.mapio import load_map

    return load_map(path)


def seeds_images(folder: Path) -> list[Path]:
    from igprm.mapio import save_map

    grid = _grid()
    save_map(grid, folder / "p5.yaml")
    save_map(grid, folder / "p2.yaml", pgm_ascii=True)
    save_map(grid, folder / "grey.yaml", image_format="png")
    save_map(grid, folder / "la.yaml", mode="scale")
    px = np.where(_room(), 0, 254).astype(np.uint8)
    Image.fromarray(np.stack([px] * 3 + [np.full_like(px, 255)], axis=2), "RGBA").save(folder / "rgba.png")
    Image.fromarray(px).convert("P").save(folder / "pal.png")
    Image.fromarray(px.astype(np.uint16) * 257).save(folder / "sixteen.png")
    h, w = px.shape
    (folder / "p5_16.pgm").write_bytes(b"P5\n%d %d\n65535\n" % (w, h) + (px.astype(">u2") * 257).tobytes())
    return sorted(p for p in folder.iterdir() if p.suffix in (".pgm", ".png"))


def seeds_npy(folder: Path) -> list[Path]:
    occ = _room()
    arrays = {"bool": occ, "float": occ.astype(np.float64) * 0.5, "uint8": occ.astype(np.uint8) * 100,
              "fortran": np.asfortranarray(occ.astype(np.int32)), "f32": occ.astype(np.float32)}
    for name, arr in arrays.items():
        np.save(folder / f"{name}.npy", arr)
    return sorted(folder.glob("*.npy"))


def seeds_cost(folder: Path) -> list[Path]:
    rng = np.random.default_rng(0)
    cost = rng.random(_room().shape)
    np.save(folder / "cost.npy", cost)
    np.save(folder / "cost32.npy", cost.astype(np.float32))
    Image.fromarray((cost * 255).astype(np.uint8)).save(folder / "cost.png")
    Image.fromarray((cost * 255).astype(np.uint8)).save(folder / "cost.pgm")
    Image.fromarray((cost * 65535).astype(np.uint16)).save(folder / "cost16.png")
    return sorted(p for p in folder.iterdir())


def _read_cost(path: Path) -> Any:
    from igprm.mapio import load_cost_map

    return load_cost_map(path, _room().shape if path.stem.endswith("32") else None)


def seeds_roadmap(folder: Path) -> list[Path]:
    from igprm.dropin import build_map_roadmap
    from igprm.dropin.storage import save_map_roadmap

    grid = _grid()
    cost = np.random.default_rng(1).random(grid.shape) * 0.5
    with_cost = build_map_roadmap(grid, cost=cost, nodes=60, seed=0)
    plain = build_map_roadmap(grid, planner="prm", nodes=60, seed=0)
    return [save_map_roadmap(with_cost, folder / "cost.npz"), save_map_roadmap(plain, folder / "prm.npz")]


#: Free points of :func:`_room` (world metres) queried on every roadmap that loads.
ROADMAP_QUERY = ((-0.8, 3.2), (0.6, 3.2))


def _read_roadmap(path: Path) -> Any:
    from igprm.dropin.storage import load_map_roadmap
    from igprm.errors import IgprmError

    prepared = load_map_roadmap(path)
    try:  # a roadmap that loads must answer a query, or refuse it clearly
        prepared.query(*ROADMAP_QUERY)
    except IgprmError:
        pass
    return prepared


def seeds_instructions(folder: Path) -> list[Path]:
    from igprm.instructions import load_corpus

    (folder / "lines.txt").write_text("aim for wider paths\nsqueeze through the small gaps\n\nkeep it quick\n")
    by_intent = load_corpus("synthetic", "paper").by_intent("seen")
    small = {k: v[:3] for k, v in by_intent.items()}
    (folder / "by_intent.json").write_text(json.dumps(small, indent=1))
    return [folder / "lines.txt", folder / "by_intent.json"]


def _read_instructions(path: Path) -> Any:
    from igprm.commands.interpret import read_sentence_file

    return read_sentence_file(path, "synthetic")


def seeds_regions(folder: Path) -> list[Path]:
    from igprm.mapio import save_map
    from igprm.regions import regions_from_masks, save_regions

    grid = _grid()
    save_map(grid, folder / "map.yaml")
    left = np.zeros(grid.shape, dtype=bool)
    left[3:12, 3:12] = True
    right = np.zeros(grid.shape, dtype=bool)
    right[15:25, 24:36] = True
    regions = regions_from_masks({"kitchen": left, "lab": right}, grid, aliases={"lab": ["workshop"]})
    out = [save_regions(regions, folder / "places.yaml"), save_regions(regions, folder / "places.geojson")]
    labels = np.zeros(grid.shape, dtype=np.uint8)
    labels[left], labels[right] = 1, 2
    Image.fromarray(labels).save(folder / "rooms.png")
    (folder / "rooms.labels.yaml").write_text(yaml.safe_dump({"labels": {1: "kitchen", 2: "lab"}, "resolution": 0.05,
                                                              "origin": [-1.0, 2.0, 0.0]}))
    keep = np.where(left, 0, 254).astype(np.uint8)
    Image.fromarray(keep).save(folder / "keepout.pgm")
    (folder / "keepout.yaml").write_text(yaml.safe_dump({"image": "keepout.pgm", "mode": "trinary", "resolution": 0.05,
                                                         "origin": [-1.0, 2.0, 0.0], "negate": 0,
                                                         "occupied_thresh": 0.65, "free_thresh": 0.196}))
    return [*out, folder / "rooms.png", folder / "rooms.labels.yaml", folder / "keepout.yaml"]


def _read_regions(path: Path) -> Any:
    from igprm.regions import load_regions

    regions = load_regions(path)
    return load_regions(path, _grid()) if len(regions) else regions


def seeds_route_graph(folder: Path) -> list[Path]:
    """A graph igprm wrote (with its recorded pairs) and a hand-written one in the style of
    nav2_route's graphs/sample_graph.geojson (MultiLineString edges, nested metadata,
    operations, a cost without ``overridable``)."""
    from igprm.dropin import build_map_roadmap
    from igprm.integrations.nav2_route import export_route_graph

    grid = _grid()
    cost = np.random.default_rng(1).random(grid.shape) * 0.5
    export_route_graph(build_map_roadmap(grid, cost=cost, nodes=60, seed=0), folder / "igprm.geojson", pairs=10)
    node = lambda i, x, y: {"type": "Feature", "properties": {"id": i, "frame": "map"},  # noqa: E731
                            "geometry": {"type": "Point", "coordinates": [x, y]}}
    features = [node(0, 0.0, 0.0), node(1, 1.0, 0.0), node(2, 1.0, 1.0)]
    features[0]["properties"]["metadata"] = {"region": {"x_values": [1.0, -1.0], "properties": {"class_type": "a"}}}
    for k, (a, b) in enumerate([(0, 1), (1, 0), (1, 2), (2, 1)], start=3):
        props: dict[str, Any] = {"id": k, "startid": a, "endid": b}
        if k == 3:
            props.update(cost=10.0, overridable=False, metadata={"speed_limit": 0.85, "class": "aisle"},
                         operations={"open_door": {"type": "open_door", "trigger": "ON_ENTER"}})
        if k == 5:
            props["cost"] = 2.5
        features.append({"type": "Feature", "properties": props, "geometry": {
            "type": "MultiLineString", "coordinates": [[features[a]["geometry"]["coordinates"],
                                                        features[b]["geometry"]["coordinates"]]]}})
    (folder / "nav2.geojson").write_text(json.dumps({"type": "FeatureCollection", "name": "graph",
                                                     "features": features}, indent=1))
    return [folder / "igprm.geojson", folder / "nav2.geojson"]


def _read_route_graph(path: Path) -> Any:
    from igprm.integrations.nav2_route import check_route_graph

    graph = check_route_graph(path).graph
    graph.costs_between(graph.node_ids[:1], graph.node_ids[-1:])  # a graph that loads can be searched
    return graph


def _regions_available() -> bool:
    try:
        import igprm.regions  # noqa: F401
    except ModuleNotFoundError:
        return False
    return True


KINDS: dict[str, FileKind] = {k.name: k for k in [
    FileKind("map_yaml", seeds_map_yaml, _read_map, YAML_MUTATORS),
    FileKind("image", seeds_images, _read_map, IMAGE_MUTATORS),
    FileKind("npy", seeds_npy, _read_map, NPY_MUTATORS),
    FileKind("cost", seeds_cost, _read_cost, NPY_MUTATORS + IMAGE_MUTATORS),
    FileKind("roadmap", seeds_roadmap, _read_roadmap, NPZ_MUTATORS, byte_share=0.3),
    FileKind("instructions", seeds_instructions, _read_instructions, JSON_MUTATORS),
    FileKind("route_graph", seeds_route_graph, _read_route_graph, ROUTE_MUTATORS, byte_share=0.3),
    *([FileKind("regions", seeds_regions, _read_regions, YAML_MUTATORS + JSON_MUTATORS + IMAGE_MUTATORS)]
      if _regions_available() else []),
]}


# ------------------------------------------------------------------ the loop
@dataclass
class FuzzReport:
    """What a fuzz run of one kind gave."""

    kind: str
    seed: int
    cases: int = 0
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(OUTCOMES, 0))
    failures: list[dict[str, Any]] = field(default_factory=list)
    slowest_s: float = 0.0
    wall_s: float = 0.0
    peak_rss_mib: float = 0.0

    @property
    def bad(self) -> int:
        return self.counts["unclear_error"] + self.counts["other"] + self.counts["timeout"]

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "seed": self.seed, "cases": self.cases, **self.counts,
                "slowest_s": round(self.slowest_s, 3), "wall_s": round(self.wall_s, 2),
                "peak_rss_mib": round(self.peak_rss_mib, 1), "failures": self.failures[:20]}


def _alarm(signum: int, frame: Any) -> None:
    raise CaseTimeout()


def mutate(data: bytes, kind: FileKind, rng: random.Random) -> tuple[bytes, list[str]]:
    """``data`` after 1 to 3 mutations (byte-level, or structural for the kind)."""
    pool = BYTE_MUTATORS if (not kind.mutators or rng.random() < kind.byte_share) else kind.mutators
    names = []
    for _ in range(rng.randint(1, 3)):
        fn = rng.choice(pool)
        try:
            data = fn(data, rng)
        except Exception:  # a structural mutator that cannot edit this input
            data = flip_bits(data, rng)
        names.append(fn.__name__)
    return data, names


def run_case(kind: FileKind, seeds_dir: Path, seeds: Sequence[Path], work: Path, rng: random.Random,
             time_limit_s: float) -> tuple[str, dict[str, Any], float]:
    """(outcome, details, seconds) of one case."""
    from igprm.errors import IgprmError

    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(seeds_dir, work)
    target = work / rng.choice(seeds).name
    data, names = mutate(target.read_bytes(), kind, rng)
    target.write_bytes(data)
    details: dict[str, Any] = {"file": target.name, "mutators": names, "bytes": len(data)}
    use_alarm = hasattr(signal, "setitimer")
    t0 = time.perf_counter()
    try:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, time_limit_s)
        kind.read(target)
        outcome = "loaded"
    except CaseTimeout:
        outcome = "timeout"
    except IgprmError as exc:
        message = str(exc)
        outcome = "clear_error" if message.strip() and "\n" not in message else "unclear_error"
        if outcome != "clear_error":
            details["error"] = f"{type(exc).__name__}: {message[:300]!r}"
    except Exception as exc:  # the bugs this harness looks for
        outcome = "other"
        details["error"] = f"{type(exc).__name__}: {str(exc)[:300]}"
        details["where"] = traceback.format_exc().strip().splitlines()[-3:]
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
    seconds = time.perf_counter() - t0
    if outcome in ("loaded", "clear_error") and seconds > time_limit_s:
        outcome = "timeout"
    return outcome, details, seconds


def fuzz(kind_name: str, cases: int, seed: int = 0, time_limit_s: float = CASE_TIME_LIMIT_S) -> FuzzReport:
    """Run ``cases`` mutation cases of file kind ``kind_name`` and count the outcomes."""
    import logging

    kind = KINDS[kind_name]
    report = FuzzReport(kind_name, seed)
    logging.disable(logging.CRITICAL)  # the readers warn on odd files; thousands of lines otherwise
    warnings.simplefilter("ignore")  # so do Pillow's plugins (corrupt EXIF and the like)
    previous = signal.signal(signal.SIGALRM, _alarm) if hasattr(signal, "SIGALRM") else None
    t0 = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory(prefix=f"igprm-fuzz-{kind_name}-") as tmp:
            seeds_dir = Path(tmp) / "seeds"
            seeds_dir.mkdir()
            seeds = kind.make_seeds(seeds_dir)
            for i in range(cases):
                rng = random.Random(f"{seed}:{kind_name}:{i}")
                outcome, details, seconds = run_case(kind, seeds_dir, seeds, Path(tmp) / "case", rng, time_limit_s)
                report.cases += 1
                report.counts[outcome] += 1
                report.slowest_s = max(report.slowest_s, seconds)
                if outcome not in ("loaded", "clear_error"):
                    report.failures.append({"case": i, "outcome": outcome, **details})
    finally:
        logging.disable(logging.NOTSET)
        warnings.resetwarnings()
        if previous is not None:
            signal.signal(signal.SIGALRM, previous)
    report.wall_s = time.perf_counter() - t0
    report.peak_rss_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return report


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="mutation-fuzz igprm's file readers")
    parser.add_argument("kinds", nargs="*", help=f"file kinds (default all: {', '.join(KINDS)})")
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time-limit-s", type=float, default=CASE_TIME_LIMIT_S)
    parser.add_argument("--memory-cap-mib", type=float, default=MEMORY_CAP_BYTES / 2**20,
                        help="address-space limit of this process (RLIMIT_AS), MiB; 0 = none")
    parser.add_argument("--json", action="store_true", help="one JSON line per kind")
    args = parser.parse_args(argv)
    if args.memory_cap_mib > 0:
        cap = int(args.memory_cap_mib * 2**20)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    bad = 0
    for name in args.kinds or list(KINDS):
        report = fuzz(name, args.cases, args.seed, args.time_limit_s)
        bad += report.bad
        if args.json:
            print(json.dumps(report.to_dict()), flush=True)
        else:
            d = report.to_dict()
            print(f"{name}: {d['cases']} cases, {d['loaded']} loaded, {d['clear_error']} clear errors, "
                  f"{d['unclear_error']} unclear, {d['other']} other exceptions, {d['timeout']} timeouts; "
                  f"slowest {d['slowest_s']} s, {d['wall_s']} s, peak RSS {d['peak_rss_mib']} MiB", flush=True)
            for f in d["failures"]:
                print("   ", f, flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
