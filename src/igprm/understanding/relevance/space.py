"""The relevance score space of a reader: nearest-neighbour cosines of a sentence to the
reader's seen sentences in the reader's space and in its base encoder's space, and the score
that combines them (the package docstring defines it)."""

from __future__ import annotations

import hashlib
import logging
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.errors import ModelError, ParameterError
from igprm.understanding.reader import Reader
from igprm.understanding.relevance.cache import _cache_root, _write_atomic
from igprm.understanding.relevance.data import texts_hash

logger = logging.getLogger(__name__)

#: Range of the relevance score.
SCORE_RANGE: tuple[float, float] = (-1.0, 1.0)
#: Weight of the reader-space nearest-neighbour cosine in the score (the rest: base encoder).
ADAPTED_WEIGHT = 0.5

_LOCK = threading.RLock()
_SPACES: dict[tuple[int, int], "_Space"] = {}
_MAX_SPACES = 16


@dataclass(eq=False)
class _Space:
    """What scoring needs for one reader: the reader, the embedder of its space, and the
    base encoder (None when the reader's space is a plain encoder) with the base vectors
    of the reader's sentences."""

    reader: Reader
    embedder: Any
    base: Any | None
    _base_vectors: np.ndarray | None = None

    @property
    def base_vectors(self) -> np.ndarray | None:
        if self.base is not None and self._base_vectors is None:
            self._base_vectors = _base_vectors(self.base, self.reader.texts, self.embedder)
        return self._base_vectors

    def embed(self, texts: Sequence[str]) -> tuple[np.ndarray, np.ndarray | None]:
        """(reader-space float32 (n, D), base-space float32 (n, Db) or None)."""
        texts = list(texts)
        vecs = np.asarray(self.embedder.embed(texts), dtype=np.float32)
        base = None if self.base is None else np.asarray(self.base.embed(texts), dtype=np.float32)
        return vecs, base

    def nearest(self, vecs: np.ndarray, base: np.ndarray | None,
                exclude: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(reader-space, base-space) highest cosine to the seen sentences, float64 (n,)
        each (the same array twice without a base encoder). ``exclude``: bool (n, n_seen)
        pairs left out."""
        def top(x: np.ndarray, ref: np.ndarray) -> np.ndarray:
            sims = x.astype(np.float64) @ ref.T.astype(np.float64)
            if exclude is not None:
                sims = np.where(exclude, -np.inf, sims)
            best = sims.max(axis=1)
            return np.clip(np.where(np.isfinite(best), best, -1.0), -1.0, 1.0)

        a = top(vecs, self.reader.vectors)
        b = a if base is None or self.base_vectors is None else top(base, self.base_vectors)
        return a, b


def combine(nn_reader: np.ndarray, nn_base: np.ndarray, weight: float = ADAPTED_WEIGHT) -> np.ndarray:
    """The relevance score from the two nearest-neighbour cosines (float (n,) each), in [-1, 1]."""
    return np.clip(weight * np.asarray(nn_reader) + (1.0 - weight) * np.asarray(nn_base), -1.0, 1.0)


def _base_embedder(embedder: Any) -> Any | None:
    """The base encoder of an adapted embedder (its ``adapter.base``), else None."""
    inner = getattr(embedder, "inner", embedder)
    adapter = getattr(inner, "adapter", None)
    base = getattr(adapter, "base", None)
    if not isinstance(base, str):
        return None
    from igprm.embed import get_embedder

    return get_embedder(base)


def _base_vectors(base: Any, texts: Sequence[str], embedder: Any) -> np.ndarray:
    """Base-encoder vectors of ``texts``, float32 (n, Db), cached on disk (keyed by the base
    name, the adapter's base fingerprint and the texts)."""
    inner = getattr(embedder, "inner", embedder)
    fingerprint = str(getattr(getattr(inner, "adapter", None), "base_fingerprint", ""))
    key = hashlib.sha256(f"{base.name}\0{fingerprint}\0{texts_hash(texts)}".encode()).hexdigest()[:32]
    path = _cache_root() / f"base-{key}.npy"
    try:
        arr = np.load(path, allow_pickle=False)
        check_plain_array(arr.dtype, arr.shape, f"cached vectors {path}", ModelError)  # else recomputed
        if arr.shape == (len(texts), int(base.dim)) and np.isfinite(arr).all():
            return arr.astype(np.float32, copy=False)
    except (OSError, ValueError):
        pass
    logger.info("embedding %d seen sentences with %s for the relevance score (cached in %s)",
                len(texts), base.name, path.parent)
    arr = np.asarray(base.embed(list(texts)), dtype=np.float32)
    _write_atomic(path, lambda f: np.save(f, arr, allow_pickle=False))
    return arr


def _space(model: Any) -> _Space:
    """The scoring space of ``model``: an env name / reader file (as
    :func:`igprm.understanding.api.load_reader` reads them), a Reader, or a CostModel."""
    from igprm.understanding.api import load_reader, reader_for

    if isinstance(model, _Space):
        return model
    if isinstance(model, Reader):
        reader, embedder = model, None
    elif isinstance(model, (str, Path)):
        reader, embedder = load_reader(model), None
    elif hasattr(model, "embedder") and hasattr(model, "env"):
        if model.env is None:
            raise ModelError("the cost model records no environment, so no instruction reader fits it")
        embedder = model.embedder
        reader = reader_for(str(embedder.name), model.env)
    else:
        raise ParameterError(f"model must be an environment name, a reader (file) or a CostModel, "
                             f"got {type(model).__name__}")
    embedder = reader.embedder if embedder is None else embedder
    key = (id(reader), id(embedder))
    with _LOCK:
        space = _SPACES.get(key)
        if space is None or space.reader is not reader or space.embedder is not embedder:
            space = _Space(reader, embedder, _base_embedder(embedder))
            if len(_SPACES) >= _MAX_SPACES:
                _SPACES.pop(next(iter(_SPACES)))
            _SPACES[key] = space
        return space
