"""The embedder interface (the instruction checks it applies live in :mod:`igprm.instructions.text`).

An embedder turns instruction sentences into fixed-size vectors: ``embed(texts)`` returns a
float32 array of shape (n, D) whose rows have unit L2 norm. ``name`` is a stable identifier
(stored in checkpoints, e.g. ``"all-MiniLM-L6-v2"``) and ``dim`` is D.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Sequence

import numpy as np

from igprm.errors import ModelError
from igprm.instructions.text import check_instruction as check_instruction  # kept importable from here
from igprm.instructions.text import check_instructions


def normalize_rows(vectors: np.ndarray, source: str) -> np.ndarray:
    """Return float32 (n, D) ``vectors`` scaled to unit L2 norm per row.

    Raises :class:`ModelError` (naming ``source``) for non-finite values or zero rows.
    """
    out = np.asarray(vectors, dtype=np.float32)
    if not np.isfinite(out).all():
        raise ModelError(f"{source} returned non-finite embedding values")
    norms = np.linalg.norm(out, axis=1, keepdims=True)
    if (norms == 0).any():
        raise ModelError(f"{source} returned an all-zero embedding vector")
    return (out / norms).astype(np.float32, copy=False)


class Embedder(ABC):
    """Turns instructions into unit-length vectors.

    Subclasses set ``name`` (stable identifier stored in checkpoints) and ``dim`` (D, the
    vector length) and implement :meth:`_embed`; :meth:`embed` does the checks.
    """

    name: str
    dim: int

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        """Embed instructions: float32 (n, D), each row L2-normalised; (0, D) for no texts.

        Each text is checked with :func:`check_instruction` (surrounding whitespace is
        dropped, so ``" go "`` and ``"go"`` embed alike).
        """
        checked = check_instructions(texts)
        if not checked:
            return np.zeros((0, self.dim), dtype=np.float32)
        raw = np.asarray(self._embed(checked))
        if raw.ndim != 2 or raw.shape[0] != len(checked):
            raise ModelError(f"embedder {self.name!r} returned shape {raw.shape} for "
                             f"{len(checked)} texts")
        if raw.shape[1] != self.dim:
            raise ModelError(f"embedder {self.name!r} returned {raw.shape[1]}-dimensional "
                             f"vectors; it declares dim={self.dim}")
        return normalize_rows(raw, f"embedder {self.name!r}")

    def embed_one(self, text: str) -> np.ndarray:
        """Embed one instruction: float32 (D,), unit L2 norm."""
        return self.embed([text])[0]

    @abstractmethod
    def _embed(self, texts: list[str]) -> np.ndarray:
        """Embed checked, non-empty ``texts``: array (n, dim); normalisation is done by
        :meth:`embed`."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"
