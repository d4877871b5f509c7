"""Test doubles shared by several test modules."""

from __future__ import annotations

import zlib

import numpy as np

from igprm.embed import register_embedder
from igprm.embed.base import Embedder


def seeded_embedder(name: str, dim: int) -> type[Embedder]:
    """Register (under ``name``) and return an embedder class whose vector for a text is a
    normal draw seeded by the text's CRC-32: deterministic, no model files."""

    class SeededEmbedder(Embedder):
        def _embed(self, texts):
            return np.stack([np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim)
                             for t in texts])

    SeededEmbedder.name, SeededEmbedder.dim = name, dim
    SeededEmbedder.__qualname__ = SeededEmbedder.__name__ = f"SeededEmbedder[{name}]"
    register_embedder(name, SeededEmbedder, replace=True)
    return SeededEmbedder


#: Server timeout for tests (seconds): plan requests may start cold models (a fresh cache
#: exports the sentence encoder); the 60 s default is for operators, not a loaded 2-core CI machine.
TEST_TIMEOUT_S = 600.0
