"""Inputs of an evaluation: the default dataset (built once, cached), dataset and model
identity (hashes), the cost model from a name or path, and ``--instructions`` sentences."""

from __future__ import annotations

import logging
import os
import shutil
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from igprm.dataset import DatasetSplit
from igprm.envs import check_env
from igprm.errors import DatasetError, ModelError
from igprm.grid import Grid
from igprm.hashing import file_sha256
from igprm.model.resolve import model_identity
from igprm.support import cache_root

logger = logging.getLogger(__name__)

#: Spawn-key tag of the generator that draws ``--instructions`` sentences.
_CUSTOM_KEY = 7


def default_dataset(env: str, *, corpus: str = "extended", seed: int = 0, jobs: int = 1,
                    progress: bool = True) -> Path:
    """The folder of the default dataset of ``env`` (default counts, ``seed``), built on first
    use under ``cache_root()/datasets`` and reused afterwards."""
    from igprm.dataset import MANIFEST, build_dataset

    check_env(env)
    folder = cache_root() / "datasets" / f"{env}-seed{seed}-{corpus}"
    if (folder / MANIFEST).is_file():
        return folder
    logger.info("building the default %s dataset (seed %d, corpus %s) into %s", env, seed, corpus, folder)
    tmp = folder.with_name(f"{folder.name}.tmp-{os.getpid()}")
    build_dataset(env, tmp, seed=seed, corpus=corpus, jobs=jobs, progress=progress,
                  command=f"igprm evaluate (default dataset: {env}, seed {seed}, corpus {corpus})")
    try:
        tmp.replace(folder)
    except OSError:  # another process finished first
        shutil.rmtree(tmp, ignore_errors=True)
        if not (folder / MANIFEST).is_file():
            raise
    return folder


def load_model(model: Any, env: str) -> tuple[Any, dict[str, Any]]:
    """Resolve ``model`` (a CostModel, a checkpoint path, a bundled name, or None = the
    bundled model named like ``env``) into ``(CostModel, info)``.

    Raises :class:`ModelError` when no such model exists or it was trained on another
    environment."""
    from igprm.model.costmodel import CostModel
    from igprm.model.resolve import is_model_object, resolve_model

    path: Path | None = None
    name: str | None = None
    if is_model_object(model):
        obj = model
    else:
        ref = env if model is None else model
        if not isinstance(ref, (str, Path)):
            raise ModelError(f"model must be a bundled name, a checkpoint path or a CostModel, got {ref!r}")
        candidate = Path(ref).expanduser()
        if candidate.is_file():
            path = candidate
        elif str(ref) in CostModel.available_pretrained():
            name = str(ref)
        else:
            have = ", ".join(CostModel.available_pretrained()) or "none are bundled in this installation"
            raise ModelError(f"no model {str(ref)!r}: not a checkpoint file and not a bundled name "
                             f"(bundled: {have})")
        obj, _ = resolve_model(str(candidate) if path is not None else name)
    if obj.env is not None and obj.env != env:
        raise ModelError(f"the model was trained on {obj.env!r} data; this evaluation is on {env!r}")
    info: dict[str, Any] = {
        "name": name, "path": None if path is None else str(path.resolve()),
        "sha256": None if path is None else file_sha256(path), "fingerprint": model_identity(obj),
        "backbone": obj.config.get("backbone"), "backbone_kwargs": obj.config.get("backbone_kwargs"),
        "embed_dim": obj.embed_dim, "embedder": obj.embedder_name, "env": obj.env,
        "train_data_hash": obj.data.get("data_hash"), "corpus": obj.data.get("corpus"),
        "training": {k: obj.training.get(k) for k in ("epochs", "epochs_done", "best_epoch", "val_loss", "seed")},
    }
    if name is not None:
        from importlib import resources

        from igprm.model.costmodel import PRETRAINED_DIR

        with resources.as_file(resources.files("igprm").joinpath(PRETRAINED_DIR, f"{name}.pt")) as p:
            info["sha256"] = file_sha256(Path(p))
    return obj, info


def custom_instructions(split: DatasetSplit, mapping: Mapping[str, Sequence[str]], seed: int,
                        source: str = "instructions") -> list[str]:
    """One sentence per instance, of the instance's own intent, drawn from ``mapping``
    ({intent: [sentences]}); instance i draws with ``SeedSequence(seed, spawn_key=(7, i))``.

    Raises :class:`DatasetError` naming the intent when ``mapping`` lacks an intent the
    split needs."""
    needed = list(dict.fromkeys(split.intent))
    missing = [i for i in needed if not mapping.get(i)]
    if missing:
        have = ", ".join(k for k in mapping if mapping[k]) or "none"
        raise DatasetError(f"{source} has no sentence for intent(s) {', '.join(map(repr, missing))}, which "
                           f"the {split.split} split needs (it has: {have})")
    out = []
    for i, intent in enumerate(split.intent):
        rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(_CUSTOM_KEY, i)))
        pool = list(mapping[intent])
        out.append(str(pool[int(rng.integers(len(pool)))]))
    return out


def instance_grid(split: DatasetSplit, i: int, resolution: float = 1.0) -> Grid:
    """Instance ``i`` of ``split`` as a :class:`Grid` with its layers (indoor: step_height)
    and ``resolution`` m/px (dataset instances are at their model's working scale)."""
    layers = {name: split.layers[i, c] for c, name in enumerate(split.layer_names)}
    return Grid(split.occupancy[i], resolution=resolution, layers=layers)
