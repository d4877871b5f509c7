"""Instruction embeddings: sentence -> unit vector (D) -> random projection (d = 128).

>>> from igprm.embed import get_embedder, Projection
>>> embedder = get_embedder()                    # all-MiniLM-L6-v2, offline, cached
>>> vectors = embedder.embed(["aim for wider paths"])      # float32 (1, 384), unit rows
>>> Projection(embedder.dim, 128, seed=0).apply(vectors)    # float32 (1, 128)

Registered names: "minilm" (default; alias "all-MiniLM-L6-v2"), "openai" (an
OpenAI-compatible HTTP endpoint) and "reading" (the structured reading's one-hot code, for
the building model). Importing this package loads no model and imports neither
torch nor sentence-transformers; they load on the first ``embed``.
"""

from __future__ import annotations

from igprm.embed.base import Embedder
from igprm.embed.cache import CacheInfo, CachedEmbedder
from igprm.embed.http import OpenAIEmbedder
from igprm.embed.minilm import MiniLMEmbedder
from igprm.embed.projection import DEFAULT_DIM, Projection
from igprm.embed.reading import ReadingEmbedder
from igprm.embed.registry import BUILTIN_EMBEDDERS, get_embedder, register_embedder, registered_embedders
from igprm.instructions.text import MAX_INSTRUCTION_CHARS, check_instruction, check_instructions

__all__ = [
    "BUILTIN_EMBEDDERS", "DEFAULT_DIM", "MAX_INSTRUCTION_CHARS", "CacheInfo", "CachedEmbedder", "Embedder",
    "MiniLMEmbedder", "OpenAIEmbedder", "Projection", "ReadingEmbedder", "check_instruction", "check_instructions",
    "get_embedder", "register_embedder", "registered_embedders",
]
