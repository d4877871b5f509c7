"""Bundled adapters and readers, and the embedder names that find them again.

Bundled files live in ``igprm/data/adapters/<env>/``: ``adapter.npz`` (an
:class:`~igprm.understanding.adapter.Adapter`) and ``reader.npz`` (a
:class:`~igprm.understanding.reader.Reader` over the adapted embeddings).

Embedder names (declared in :data:`igprm.embed.registry.BUILTIN_EMBEDDERS`):

- ``"minilm+adapter:<env>"``: MiniLM with the bundled adapter of ``<env>``;
- ``"minilm+adapter:<env>@<hash>"``: the same, refused unless the bundled adapter's hash
  starts with ``<hash>``; this is the name an adapted embedder reports (``hash`` = its first
  12 hex digits), so a cost-network checkpoint that stores it finds exactly its adapter;
- ``"minilm+adapter:<path.npz>[@<hash>]"``: an adapter file;
- ``"mpnet"`` / ``"all-mpnet-base-v2"`` and ``"mpnet+adapter:..."``: the same for mpnet.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import Any

from igprm.envs import ENVS
from igprm.errors import ModelError

ADAPTERS_DIR = "data/adapters"
ADAPTER_FILE = "adapter.npz"
READER_FILE = "reader.npz"
_HASH = re.compile(r"^[0-9a-f]{6,64}$")


def bundled_dir(env: str) -> Path:
    """Folder of the bundled files of ``env`` (it may not exist)."""
    return Path(str(resources.files("igprm").joinpath(ADAPTERS_DIR, env)))


def bundled_envs() -> tuple[str, ...]:
    """Environments with a bundled adapter and reader."""
    return tuple(env for env in ENVS
                 if (bundled_dir(env) / ADAPTER_FILE).is_file() and (bundled_dir(env) / READER_FILE).is_file())


def split_ref(model: str) -> tuple[str, str | None]:
    """``"synthetic@1a2b3c"`` -> ``("synthetic", "1a2b3c")``; without ``@hash`` the hash is None."""
    ref, sep, tail = model.rpartition("@")
    if sep and ref and _HASH.match(tail):
        return ref, tail
    return model, None


def adapter_path(ref: str) -> Path:
    """The adapter file a reference names: a bundled environment or a path."""
    if ref in ENVS:
        path = bundled_dir(ref) / ADAPTER_FILE
        if not path.is_file():
            have = ", ".join(bundled_envs()) or "none"
            raise ModelError(f"no bundled adapter for environment {ref!r} (bundled: {have})")
        return path
    path = Path(ref).expanduser()
    if not path.is_file():
        raise ModelError(f"adapter {ref!r} is neither a bundled environment "
                         f"({', '.join(ENVS)}) nor an existing file")
    return path


def adapted_embedder(base: str, model: str, **options: Any) -> Any:
    """An :class:`~igprm.understanding.adapter.AdaptedEmbedder` of base encoder ``base``
    (name or alias) with the adapter ``model`` (``"<env>"`` or a path, optionally
    ``"@<hash>"``); ``options`` go to the embedder (backend, cache_dir, threads)."""
    from igprm.understanding.adapter import Adapter, AdaptedEmbedder

    if not isinstance(model, str) or not model:
        raise ModelError(f"an adapted embedder needs an adapter name, got {model!r}")
    ref, expect = split_ref(model)
    path = adapter_path(ref)
    adapter = Adapter.load(path, base=base)
    if expect is not None and not adapter.hash.startswith(expect):
        raise ModelError(f"adapter {ref!r} has hash {adapter.hash[:12]}, but {expect} was asked "
                         f"for (a cost model trained on another adapter): retrain the cost model "
                         f"on this adapter or install the adapter it was trained with")
    return AdaptedEmbedder(adapter, ref, **options)


def minilm_adapted(model: str = "", **options: Any) -> Any:
    """``"minilm+adapter:<ref>"``: MiniLM with the LoRA adapter ``ref`` (see :func:`adapted_embedder`)."""
    return adapted_embedder("minilm", model, **options)


def mpnet_adapted(model: str = "", **options: Any) -> Any:
    """``"mpnet+adapter:<ref>"``: mpnet with the LoRA adapter ``ref``."""
    return adapted_embedder("mpnet", model, **options)


def adapted_name(env: str) -> str:
    """The embedder name to train a cost network of ``env`` on: ``"minilm+adapter:<env>"``."""
    return f"minilm+adapter:{env}"
