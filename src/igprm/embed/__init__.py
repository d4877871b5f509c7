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

from igprm.lazy import lazy_getattr

# Imported on first use: the building model's reading code (igprm.embed.reading) loads
# neither the HTTP client, the MiniLM/ONNX encoders nor the registry.
_LAZY = {
    "Embedder": "igprm.embed.base", "CacheInfo": "igprm.embed.cache", "CachedEmbedder": "igprm.embed.cache",
    "OpenAIEmbedder": "igprm.embed.http", "MiniLMEmbedder": "igprm.embed.minilm",
    "DEFAULT_DIM": "igprm.embed.projection", "Projection": "igprm.embed.projection",
    "ReadingEmbedder": "igprm.embed.reading", "BUILTIN_EMBEDDERS": "igprm.embed.registry",
    "get_embedder": "igprm.embed.registry", "register_embedder": "igprm.embed.registry",
    "registered_embedders": "igprm.embed.registry", "MAX_INSTRUCTION_CHARS": "igprm.instructions.text",
    "check_instruction": "igprm.instructions.text", "check_instructions": "igprm.instructions.text",
}

__all__ = [
    "BUILTIN_EMBEDDERS", "DEFAULT_DIM", "MAX_INSTRUCTION_CHARS", "CacheInfo", "CachedEmbedder", "Embedder",
    "MiniLMEmbedder", "OpenAIEmbedder", "Projection", "ReadingEmbedder", "check_instruction", "check_instructions",
    "get_embedder", "register_embedder", "registered_embedders",
]

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
