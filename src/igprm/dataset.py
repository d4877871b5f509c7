"""Datasets of problem instances on disk: build (in parallel, deterministic) and load.

A dataset folder holds one compressed ``<split>.npz`` per split (train, val, test) and a
``manifest.json`` (environment, counts, seed, package version, corpus name and hash,
source maps with hashes for indoor, sha256 of every file, the creating command).

Arrays of a split file (N instances, H x W maps, C layers, M path points in all):

=================  ======================  ============================================
``occupancy``      bool (N, H, W)          True = obstacle
``layers``         float32 (N, C, H, W)    named by ``layer_names`` (indoor: step_height)
``layer_names``    str (C,)                empty for synthetic
``expert_cost``    float32 (N, H, W)       {0, 1}, 1 = avoid
``start``/``goal`` float64 (N, 2)          pixel (x, y)
``intent``         str (N,)
``instruction``    str (N,)
``gt_points``      float64 (M, 2)          ground-truth paths, concatenated
``gt_offsets``     int64 (N + 1,)          path i is ``gt_points[gt_offsets[i]:gt_offsets[i+1]]``
``tags``           str (N,)                one JSON object per instance
=================  ======================  ============================================

Building (``env="building"``): the intents are the reading keys of
:mod:`igprm.reading.fields` ("wide+careful", "none", ...), drawn weighted; sentences come
from the structured-reading corpora when present, else the key itself; train/val mix
procedural floor plans and crops of the seen buildings, and half the test instances come
from the held-out building (tag ``unseen_building``); ``layer_names`` is ``step_height``.

Splits: train and validation instances carry a random *seen* sentence of their intent;
the test split is half seen-instruction and half unseen-instruction instances (tag
``instruction_split``). Intents are balanced (each split cycles through them, then the
order is shuffled). Indoor: the held-out building(s) never appear in train or validation;
a quarter of the test instances (tag ``unseen_building`` true) come from them.

Determinism: instance ``i`` of split ``k`` (train 0, val 1, test 2) is generated from seed
``child_seed(seed, k, 1, i)`` and each split's plan (intents, sentences, subsets) from a
generator seeded by ``SeedSequence(seed, spawn_key=(k, 0))``, so a parallel build equals a
sequential one and the same seed gives byte-identical split files.
"""

from __future__ import annotations

import io
import json
import logging
import sys
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.envs import ENVIRONMENTS, INTENTS, check_env, env_spec
from igprm.envs.base import GT_NODES, Instance, child_seed, generate_instance
from igprm.errors import DatasetError, IgprmError, ParameterError
from igprm.hashing import file_sha256, json_sha256

logger = logging.getLogger(__name__)

SPLITS: tuple[str, ...] = ("train", "val", "test")
DEFAULT_COUNTS: dict[str, int] = {"train": 800, "val": 100, "test": 200}
FORMAT = "igprm-dataset"
FORMAT_VERSION = 1
MANIFEST = "manifest.json"
#: Share of indoor test instances drawn from the held-out building(s).
UNSEEN_BUILDING_FRACTION = ENVIRONMENTS["indoor"].heldout_fraction
#: Share of building test instances drawn from the held-out building(s) (the rest are new
#: floor plans and seen buildings).
BUILDING_HELDOUT_FRACTION = ENVIRONMENTS["building"].heldout_fraction
#: Instances per parallel task.
CHUNK = 16
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


@dataclass(frozen=True)
class Spec:
    """What to generate for one instance (drawn before generation, so order-free)."""

    split: str
    index: int
    seed: int
    intent: str
    instruction: str
    instruction_split: str
    unseen_building: bool


# --------------------------------------------------------------------------- planning
def _check_counts(counts: dict[str, int] | None) -> dict[str, int]:
    out = dict(DEFAULT_COUNTS)
    for name, n in (counts or {}).items():
        if name not in SPLITS:
            raise ParameterError(f"unknown split {name!r}; expected one of {', '.join(SPLITS)}")
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ParameterError(f"instance count of split {name!r} must be an integer >= 0, got {n!r}")
        out[name] = int(n)
    if sum(out.values()) == 0:
        raise ParameterError("all split counts are 0: nothing to build")
    return out


def _sentences(corpus: Any, env: str) -> dict[tuple[str, str], list[str]]:
    out: dict[tuple[str, str], list[str]] = {}
    for split in ("seen", "unseen"):
        for intent, texts in corpus.by_intent(split).items():
            out[(intent, split)] = list(texts)
    return out


def reading_sentences() -> tuple[dict[tuple[str, str], list[str]], dict[str, Any]]:
    """Sentences of the structured-reading corpora by (reading key, "seen"|"unseen"), and a
    description of their source for the manifest.

    Reads ``igprm/instructions/data/reading_seen.json`` and ``reading_unseen.json`` when
    present: a list of (or ``{"sentences": [...]}`` holding) objects with ``text`` and the
    fields either under ``reading`` or at the top level; sentences naming places (``avoid``,
    ``via``) are left out, as building instances have no named places. A key without a sentence falls back
    to the key itself (see :func:`plan_split`); the label, not the text, conditions training.
    """
    from importlib import resources

    from igprm.hashing import json_sha256
    from igprm.reading.fields import reading_key

    out: dict[tuple[str, str], list[str]] = {}
    used: dict[str, Any] = {}
    for split in ("seen", "unseen"):
        ref = resources.files("igprm").joinpath("instructions", "data", f"reading_{split}.json")
        if not ref.is_file():
            continue
        try:
            doc = json.loads(ref.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise DatasetError(f"unreadable reading corpus reading_{split}.json: {exc}") from exc
        items = doc.get("sentences", []) if isinstance(doc, dict) else doc
        count = 0
        for item in items if isinstance(items, list) else []:
            if not isinstance(item, dict) or not isinstance(item.get("text"), str):
                continue
            fields = item.get("reading") if isinstance(item.get("reading"), dict) else item
            if fields.get("avoid") or fields.get("via"):
                continue  # building instances name no places
            try:
                key = reading_key(fields)
            except IgprmError:
                continue
            out.setdefault((key, split), []).append(item["text"])
            count += 1
        used[split] = {"file": f"reading_{split}.json", "sentences": count, "hash": json_sha256(doc)}
    return out, used


def plan_split(env: str, split: str, n: int, seed: int, sentences: dict[tuple[str, str], list[str]],
               *, unseen_buildings: bool = False) -> list[Spec]:
    """The :class:`Spec` of every instance of one split.

    ``sentences``: {(intent, "seen"|"unseen"): [text, ...]}. ``unseen_buildings``: mark
    ``round(heldout_fraction * n)`` test instances as drawn from held-out buildings (the
    environment's :attr:`~igprm.envs.registry.EnvSpec.heldout_fraction`: indoor
    ``UNSEEN_BUILDING_FRACTION``, building ``BUILDING_HELDOUT_FRACTION``).

    Building (:attr:`~igprm.envs.registry.EnvSpec.reading_keys`): the reading keys are
    drawn by :func:`igprm.envs.building.sample_keys` (weighted, every key at least once per
    split of >= 27), and a key without a sentence of the wanted split is its own sentence
    ("wide+careful").
    """
    spec = env_spec(env)
    k = SPLITS.index(split)
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(k, 0)))
    drawn = spec.sample_intents(n, rng)
    if drawn is not None:
        intents = np.array(drawn, dtype=str)
    else:
        intents = rng.permutation(np.resize(np.array(INTENTS[env]), n)) if n else np.array([], dtype=str)
    if split == "test":
        n_seen = (n + 1) // 2
        isplit = rng.permutation(np.array(["seen"] * n_seen + ["unseen"] * (n - n_seen)))
    else:
        isplit = np.array(["seen"] * n)
    n_unseen_b = int(round(spec.heldout_fraction * n)) if (unseen_buildings and split == "test") else 0
    ub = rng.permutation(np.arange(n) < n_unseen_b)
    specs = []
    for i in range(n):
        intent, sp = str(intents[i]), str(isplit[i])
        pool = sentences.get((intent, sp), [])
        if not pool and spec.reading_keys:
            pool = [intent]
        if not pool:
            raise DatasetError(f"the corpus has no {sp} sentence for intent {intent!r} of {env!r}")
        text = pool[int(rng.integers(len(pool)))]
        specs.append(Spec(split, i, child_seed(seed, k, 1, i), intent, text, sp, bool(ub[i])))
    return specs


def _generate(env: str, specs: Sequence[Spec], seen_maps: Any, held_maps: Any) -> list[Instance]:
    held_out = env_spec(env).held_out
    out = []
    for s in specs:
        maps = held_maps if s.unseen_building else seen_maps
        tags: dict[str, Any] = {"split": s.split, "index": s.index, "instruction_split": s.instruction_split}
        if held_out:
            tags["unseen_building"] = s.unseen_building
        # held-out buildings only from their maps, no floor plans (environments that draw none ignore it)
        out.append(generate_instance(env, s.intent, s.seed, instruction=s.instruction, maps=maps, tags=tags,
                                     plans=not s.unseen_building))
    return out


# ----------------------------------------------------------------------------- files
def manifest_hash(manifest: Mapping[str, Any]) -> str:
    """SHA-256 (hex) of ``manifest`` as canonical JSON (sorted keys, no whitespace)."""
    return json_sha256(manifest)


def data_hash(manifest: Mapping[str, Any]) -> str:
    """Hash of what the data *is*: the environment and the split files' sha256 when the
    manifest lists them (so a byte-identical rebuild keeps its hash), else the manifest."""
    if isinstance(manifest.get("files"), Mapping):
        return manifest_hash({"env": manifest.get("env"), "files": manifest["files"]})
    return manifest_hash(manifest)


def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Compressed .npz with fixed zip timestamps, so equal arrays give equal bytes."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asanyarray(arr), allow_pickle=False)
            zf.writestr(info, buf.getvalue())


def _split_arrays(env: str, instances: Sequence[Instance]) -> dict[str, np.ndarray]:
    names = env_spec(env).layers
    if instances:
        h, w = instances[0].shape
    else:
        h = w = 0
    n = len(instances)
    paths = [inst.gt_path for inst in instances]
    offsets = np.zeros(n + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(p) for p in paths])
    return {
        "occupancy": np.array([i.occupancy for i in instances], dtype=bool).reshape(n, h, w),
        "layers": np.array([[i.layers[k] for k in names] for i in instances],
                           dtype=np.float32).reshape(n, len(names), h, w),
        "layer_names": np.array(names, dtype=str),
        "expert_cost": np.array([i.expert_cost for i in instances], dtype=np.float32).reshape(n, h, w),
        "start": np.array([i.start for i in instances], dtype=np.float64).reshape(n, 2),
        "goal": np.array([i.goal for i in instances], dtype=np.float64).reshape(n, 2),
        "intent": np.array([i.intent for i in instances], dtype=str),
        "instruction": np.array([i.instruction for i in instances], dtype=str),
        "gt_points": (np.concatenate(paths) if paths else np.zeros((0, 2))).astype(np.float64),
        "gt_offsets": offsets,
        "tags": np.array([json.dumps(i.tags, sort_keys=True) for i in instances], dtype=str),
    }


def _params(env: str) -> dict[str, Any]:
    """Generator constants recorded in the manifest."""
    out = env_spec(env).manifest_params()
    out["gt_nodes"] = GT_NODES
    return json.loads(json.dumps(out))


# ----------------------------------------------------------------------------- build
def build_dataset(env: str, out: str | Path, *, seed: int = 0, counts: dict[str, int] | None = None,
                  maps: str | Path | None = None, holdout: Sequence[str] | None = None,
                  corpus: str = "extended", jobs: int = 1, progress: bool = True,
                  command: str | None = None) -> dict[str, Any]:
    """Generate a dataset of ``env`` into folder ``out`` and return its manifest.

    Args:
        env: an environment name (:data:`igprm.envs.ALL_ENVS`).
        out: output folder (created; existing split files and manifest are replaced).
        seed: integer >= 0; the same seed gives identical arrays.
        counts: instances per split, defaults ``{"train": 800, "val": 100, "test": 200}``.
        maps: indoor only: a folder of map_server YAMLs (default: the bundled maps).
        holdout: indoor only: building(s) kept out of train/val (default "cic").
        corpus: instruction corpus name ("paper" or "extended").
        jobs: parallel worker processes (joblib); results do not depend on it.
        progress: show a tqdm progress bar on stderr.
        command: the creating command line, stored in the manifest.
    """
    from tqdm import tqdm

    from igprm import __version__
    from igprm.instructions.corpus import load_corpus

    spec = env_spec(env)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs == 0 or jobs < -1:
        raise ParameterError(f"jobs must be a positive integer or -1 (all cores), got {jobs!r}")
    if spec.sources is None and (maps is not None or holdout):
        cropping = [name for name, s in ENVIRONMENTS.items() if s.sources is not None]
        raise ParameterError(f"maps and holdout apply to the {' and '.join(cropping)} environments only")
    n_per = _check_counts(counts)
    t0 = time.perf_counter()
    if spec.reading_keys:
        sentences, used = reading_sentences()
        corpus_info: dict[str, Any] = {"name": "reading" if used else "reading-keys", "files": used,
                                       "sentences": sum(len(v) for v in sentences.values())}
    else:
        corp = load_corpus(env, corpus)
        sentences = _sentences(corp, env)
        corpus_info = {"name": corp.name, "hash": corp.hash, "sentences": len(corp)}

    seen_maps = held_maps = None
    manifest_maps: dict[str, Any] = {}
    if spec.sources is not None:
        from igprm.envs.indoor import split_buildings

        all_maps = spec.load_sources(maps)
        seen_maps, held_maps = split_buildings(all_maps, holdout)
        manifest_maps = {
            "maps_folder": "bundled" if maps is None else str(Path(maps).resolve()),
            "maps": [m.describe() for m in all_maps],
            "seen_buildings": sorted({m.building for m in seen_maps}),
            "holdout_buildings": sorted({m.building for m in held_maps}),
        }

    specs = [s for split in SPLITS
             for s in plan_split(env, split, n_per[split], seed, sentences,
                                 unseen_buildings=spec.held_out)]
    chunks = [specs[i:i + CHUNK] for i in range(0, len(specs), CHUNK)]
    bar = tqdm(total=len(specs), desc=f"{env} dataset", unit="inst", disable=not progress, file=sys.stderr)
    results: list[list[Instance]] = []
    if jobs == 1:
        for chunk in chunks:
            results.append(_generate(env, chunk, seen_maps, held_maps))
            bar.update(len(chunk))
    else:
        from joblib import Parallel, delayed

        par = Parallel(n_jobs=int(jobs), return_as="generator")
        for chunk, res in zip(chunks, par(delayed(_generate)(env, c, seen_maps, held_maps) for c in chunks)):
            results.append(res)
            bar.update(len(chunk))
    bar.close()
    instances = [inst for res in results for inst in res]

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    files: dict[str, Any] = {}
    for split in SPLITS:
        part = [inst for inst in instances if inst.tags["split"] == split]
        path = folder / f"{split}.npz"
        _write_npz(path, _split_arrays(env, part))
        files[split] = {"file": path.name, "sha256": file_sha256(path), "instances": len(part)}
    seconds = time.perf_counter() - t0
    manifest: dict[str, Any] = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "env": env, "seed": int(seed),
        "counts": n_per, "igprm_version": __version__,
        "corpus": corpus_info,
        **manifest_maps,
        "intents": list(INTENTS[env]), "params": _params(env), "files": files,
        "command": command if command is not None else " ".join(sys.argv),
        "jobs": int(jobs), "build_seconds": round(seconds, 2),
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    logger.info("wrote %d %s instances to %s in %.1f s", len(instances), env, folder, seconds)
    return manifest


# ------------------------------------------------------------------------------ load
def load_manifest(path: str | Path) -> dict[str, Any]:
    """The manifest of dataset folder ``path``; :class:`DatasetError` if missing or malformed."""
    folder = Path(path)
    if not folder.is_dir():
        raise DatasetError(f"dataset folder not found: {folder}")
    mpath = folder / MANIFEST
    if not mpath.is_file():
        raise DatasetError(f"{folder} is not a dataset folder: {MANIFEST} is missing")
    try:
        manifest = json.loads(mpath.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DatasetError(f"{mpath}: unreadable manifest: {exc}") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise DatasetError(f"{mpath}: not an igprm dataset manifest (format {FORMAT!r} expected)")
    if manifest.get("format_version") != FORMAT_VERSION:
        raise DatasetError(f"{mpath}: dataset format version {manifest.get('format_version')!r}; "
                           f"this igprm reads version {FORMAT_VERSION}")
    if not isinstance(manifest.get("files"), dict):
        raise DatasetError(f"{mpath}: manifest lacks its 'files' table")
    return manifest


def verify_dataset(path: str | Path) -> dict[str, Any]:
    """Check every file of dataset ``path`` against the manifest's sha256; return the
    manifest. Raises :class:`DatasetError` on a missing or modified file."""
    manifest = load_manifest(path)
    for split in manifest["files"]:
        _checked_file(Path(path), manifest, split)
    return manifest


def _checked_file(folder: Path, manifest: dict[str, Any], split: str) -> Path:
    entry = manifest["files"].get(split)
    if not isinstance(entry, dict) or "file" not in entry or "sha256" not in entry:
        raise DatasetError(f"{folder}: the manifest lists no file for split {split!r} "
                           f"(splits: {', '.join(manifest['files'])})")
    fpath = folder / str(entry["file"])
    if not fpath.is_file():
        raise DatasetError(f"{folder}: file {entry['file']} of split {split!r} is missing")
    digest = file_sha256(fpath)
    if digest != entry["sha256"]:
        raise DatasetError(f"{fpath}: sha256 {digest[:12]}... does not match the manifest's "
                           f"{str(entry['sha256'])[:12]}...: the file was modified or corrupted")
    return fpath


@dataclass
class DatasetSplit:
    """One split of a dataset, as arrays (see the module docstring for shapes).

    ``len(ds)``, ``ds[i]`` (an :class:`Instance`) and ``iter(ds)`` give instances.
    """

    env: str
    split: str
    occupancy: np.ndarray
    layers: np.ndarray
    layer_names: tuple[str, ...]
    expert_cost: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    intent: list[str]
    instruction: list[str]
    gt_path: list[np.ndarray]
    tags: list[dict[str, Any]]
    manifest: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.occupancy.shape[0])

    def __getitem__(self, i: int) -> Instance:
        n = len(self)
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"dataset index must be an integer, got {type(i).__name__}")
        if not -n <= i < n:
            raise IndexError(f"index {i} out of range for a split of {n} instances")
        i = int(i) % n
        layers = {name: self.layers[i, c] for c, name in enumerate(self.layer_names)}
        return Instance(self.env, self.occupancy[i], layers, self.start[i], self.goal[i], self.intent[i],
                        self.instruction[i], self.expert_cost[i], self.gt_path[i], dict(self.tags[i]))

    def __iter__(self) -> Iterator[Instance]:
        for i in range(len(self)):
            yield self[i]


_ARRAYS = ("occupancy", "layers", "layer_names", "expert_cost", "start", "goal", "intent", "instruction",
           "gt_points", "gt_offsets", "tags")
#: The arrays of a split that hold numbers (the others hold text).
_NUMERIC = ("occupancy", "layers", "expert_cost", "start", "goal", "gt_points", "gt_offsets")


def load_dataset(path: str | Path, split: str) -> DatasetSplit:
    """Load split ``split`` ("train", "val" or "test") of the dataset folder ``path``.

    Verifies the split file's sha256 against the manifest. Raises :class:`DatasetError`
    for a missing folder, manifest or file, a hash mismatch or malformed arrays.
    """
    if split not in SPLITS:
        raise DatasetError(f"unknown split {split!r}; expected one of {', '.join(SPLITS)}")
    folder = Path(path)
    manifest = load_manifest(folder)
    env = check_env(str(manifest.get("env")))
    fpath = _checked_file(folder, manifest, split)
    try:
        with np.load(fpath, allow_pickle=False) as z:
            missing = [k for k in _ARRAYS if k not in z.files]
            if missing:
                raise DatasetError(f"{fpath}: missing array(s) {', '.join(missing)}")
            a = {k: z[k] for k in _ARRAYS}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise DatasetError(f"{fpath}: unreadable split file: {exc}") from exc
    for k in _NUMERIC:
        check_plain_array(a[k].dtype, a[k].shape, f"{fpath}: array {k!r}", DatasetError)
    n = a["occupancy"].shape[0]
    off = a["gt_offsets"]
    if (a["occupancy"].ndim != 3 or a["layers"].shape[:2] != (n, len(a["layer_names"]))
            or a["expert_cost"].shape != a["occupancy"].shape or a["start"].shape != (n, 2)
            or a["goal"].shape != (n, 2) or len(a["intent"]) != n or len(a["instruction"]) != n
            or len(a["tags"]) != n or off.shape != (n + 1,) or (n and off[-1] != len(a["gt_points"]))):
        raise DatasetError(f"{fpath}: arrays have inconsistent shapes")
    paths = [a["gt_points"][off[i]:off[i + 1]] for i in range(n)]
    return DatasetSplit(env, split, a["occupancy"].astype(bool), a["layers"].astype(np.float32),
                        tuple(str(s) for s in a["layer_names"]), a["expert_cost"].astype(np.float32),
                        a["start"], a["goal"], [str(s) for s in a["intent"]],
                        [str(s) for s in a["instruction"]], paths, [json.loads(str(t)) for t in a["tags"]],
                        manifest)
