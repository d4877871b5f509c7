"""An embedder running a local sentence model, on ONNX Runtime or on torch
(sentence-transformers), loaded on first use.

Subclasses say how to open each backend (:meth:`LocalEmbedder._open_onnx`,
:meth:`LocalEmbedder._open_torch`, each returning an ``encode(texts) -> (n, D)`` function);
this class validates the settings, chooses the backend ("auto": ONNX Runtime when installed
and loadable, else torch) and loads it once, thread-safely.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path
from typing import Any, Callable

import numpy as np

from igprm.embed import onnx as onnx_backend
from igprm.embed.base import Embedder
from igprm.errors import ModelError, ParameterError

logger = logging.getLogger(__name__)

#: Backends a local embedder can be asked for.
BACKENDS = ("auto", "onnx", "torch")

Encode = Callable[[list[str]], np.ndarray]


def sentence_transformer_encode(model: Any, batch_size: int) -> Encode:
    """``encode`` over a loaded sentence-transformers model: unit rows, numpy, no progress bar."""

    def encode(texts: list[str]) -> np.ndarray:
        return model.encode(texts, batch_size=batch_size, convert_to_numpy=True,
                            normalize_embeddings=True, show_progress_bar=False)

    return encode


class LocalEmbedder(Embedder):
    """Base of the local embedders (see the module docstring).

    Args:
        backend: "auto", "onnx" or "torch".
        batch_size: sentences per forward pass (positive integer).
        cache_dir: root of the ONNX export cache (None: the default).
        threads: ONNX Runtime threads (None: its default).
    """

    #: What the backend error messages call this embedder.
    kind = "local embedder"

    def __init__(self, backend: str = "auto", batch_size: int = 32,
                 cache_dir: str | Path | None = None, threads: int | None = None) -> None:
        if backend not in BACKENDS:
            raise ParameterError(f"unknown {self.kind} backend {backend!r}; expected one of "
                                 f"{', '.join(BACKENDS)}")
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ParameterError(f"batch_size must be a positive integer, got {batch_size!r}")
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)
                                    or threads < 1):
            raise ParameterError(f"threads must be a positive integer or None, got {threads!r}")
        self.requested_backend = backend
        self.batch_size = batch_size
        self.cache_dir = Path(cache_dir).expanduser() if cache_dir is not None else None
        self.threads = threads
        self._encode: Encode | None = None
        self._backend: str | None = None
        self._lock = threading.Lock()

    def _open_onnx(self) -> Encode:
        """Open the ONNX Runtime backend; :class:`ModelError` when it cannot be used."""
        raise NotImplementedError

    def _open_torch(self) -> Encode:
        """Open the torch (sentence-transformers) backend."""
        raise NotImplementedError

    def _fatal(self, exc: ModelError) -> bool:
        """Whether an ONNX failure under "auto" must propagate instead of falling back."""
        return False

    @property
    def backend(self) -> str:
        """The backend in use, "onnx" or "torch" (loads the model if not loaded yet)."""
        self._load()
        assert self._backend is not None
        return self._backend

    def _use(self, backend: str) -> None:
        self._encode = self._open_onnx() if backend == "onnx" else self._open_torch()
        self._backend = backend

    def _load(self) -> None:
        with self._lock:
            if self._encode is not None:
                return
            if self.requested_backend != "auto":
                self._use(self.requested_backend)
            elif not onnx_backend.runtime_available():
                logger.info("onnxruntime/tokenizers not installed; %s uses sentence-transformers", self.name)
                self._use("torch")
            else:
                try:
                    self._use("onnx")
                except ModelError as exc:
                    if self._fatal(exc):
                        raise
                    logger.warning("ONNX backend unavailable for %s (%s); using sentence-transformers",
                                   self.name, exc)
                    self._use("torch")

    def _embed(self, texts: list[str]) -> np.ndarray:
        self._load()
        assert self._encode is not None
        return self._encode(texts)
