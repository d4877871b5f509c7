"""What the cost sources need of a cost network: :class:`CostNetwork` (a protocol that
:class:`igprm.CostModel` implements), and :data:`ModelRef`, how callers name one."""

from __future__ import annotations

import os
from typing import Any, Mapping, Protocol, Sequence, Union, runtime_checkable

import numpy as np

from igprm.grid import Grid


@runtime_checkable
class CostNetwork(Protocol):
    """A sentence-conditioned cost network, as the cost sources call it.

    Attributes:
        data: the checkpoint's data section (``env``, ``condition``, ``conditionings``,
            ``pixel_scale_m``, ...): it declares the supported conditionings.
        env: the training environment ("synthetic", "indoor", "building") or None.
        embed_dim: length of a conditioning vector.
    """

    data: Mapping[str, Any]

    @property
    def env(self) -> str | None: ...

    @property
    def embed_dim(self) -> int: ...

    def embed(self, texts: str | Sequence[str]) -> np.ndarray:
        """float32 (n, embed_dim): projected sentence embeddings."""

    def project(self, raw: np.ndarray) -> np.ndarray:
        """float32 (n, embed_dim): the projection of raw embedder vectors."""

    def map_channels(self, grid: Grid) -> tuple[np.ndarray, tuple[str, ...]]:
        """float32 (1 + C, H, W) network input of ``grid`` and the layers it lacked."""

    def predict_embedded(self, maps: np.ndarray, embeddings: np.ndarray) -> np.ndarray:
        """float32 (N, H, W) in [0, 1] for maps (N, 1 + C, H, W) and vectors (N, embed_dim)."""


#: How callers name a cost model: None (the default model for map files), a bundled name,
#: a ``.pt`` checkpoint path, or a model object (:func:`igprm.model.resolve.resolve_model`).
ModelRef = Union[None, str, "os.PathLike[str]", CostNetwork]
