"""Embedders by name: ``get_embedder("minilm")``, ``get_embedder("openai", model=...)``.

Every embedder igprm ships is declared once, in :data:`BUILTIN_EMBEDDERS` (name -> the
``module:factory`` that builds it), and imported only when first asked for: importing
this registry registers nothing and loads no model. Users add their own with
:func:`register_embedder`. A name of the form ``"prefix:rest"``
whose prefix is registered calls that factory with ``model=rest``; so the name an embedder
stores in a checkpoint (``"openai:text-embedding-3-small"``, ``"all-MiniLM-L6-v2"``) finds
it again.
"""

from __future__ import annotations

import logging
import threading
from typing import Any, Callable

from igprm.embed.base import Embedder
from igprm.embed.cache import CachedEmbedder
from igprm.errors import ModelError, ParameterError

logger = logging.getLogger(__name__)

EmbedderFactory = Callable[..., Embedder]

_FACTORIES: dict[str, EmbedderFactory] = {}
_SHARED: dict[tuple, Embedder] = {}  # (factory, cache_size, options) -> shared instance
_LOCK = threading.Lock()


def register_embedder(name: str, factory: EmbedderFactory, *, replace: bool = False) -> None:
    """Register ``factory(**options) -> Embedder`` under ``name``.

    Raises :class:`ParameterError` for an empty name, a name containing ``":"`` (reserved
    for ``"prefix:model"``) or one already registered unless ``replace`` is true.
    """
    if not isinstance(name, str) or not name or ":" in name:
        raise ParameterError(f"embedder name must be a non-empty string without ':', got {name!r}")
    if not callable(factory):
        raise ParameterError(f"embedder factory for {name!r} is not callable")
    with _LOCK:
        if (name in _FACTORIES or name in BUILTIN_EMBEDDERS) and not replace:
            raise ParameterError(f"an embedder named {name!r} is already registered")
        old = _FACTORIES.get(name)
        _FACTORIES[name] = factory
        for key in [k for k in _SHARED if k[0] is old]:
            del _SHARED[key]


def registered_embedders() -> tuple[str, ...]:
    """The registered and declared names, sorted."""
    return tuple(sorted(set(_FACTORIES) | set(BUILTIN_EMBEDDERS)))


#: The embedders igprm ships: name -> "module:factory" (imported on first use).
BUILTIN_EMBEDDERS: dict[str, str] = {
    "minilm": "igprm.embed.minilm:MiniLMEmbedder",
    "all-MiniLM-L6-v2": "igprm.embed.minilm:MiniLMEmbedder",
    "openai": "igprm.embed.http:OpenAIEmbedder",
    "reading": "igprm.embed.reading:ReadingEmbedder",
    "minilm+adapter": "igprm.understanding.registry:minilm_adapted",
    "mpnet+adapter": "igprm.understanding.registry:mpnet_adapted",
    "mpnet": "igprm.understanding.encoders:MPNetEmbedder",
    "all-mpnet-base-v2": "igprm.understanding.encoders:MPNetEmbedder",
}


def _factory(name: str) -> EmbedderFactory | None:
    """The factory registered or declared as ``name`` (None when there is none)."""
    with _LOCK:
        if name in _FACTORIES:
            return _FACTORIES[name]
    target = BUILTIN_EMBEDDERS.get(name)
    if target is None:
        return None
    import importlib

    module, _, attr = target.partition(":")
    factory = getattr(importlib.import_module(module), attr)
    with _LOCK:
        return _FACTORIES.setdefault(name, factory)


def _resolve(name: str, options: dict[str, Any]) -> tuple[EmbedderFactory, dict[str, Any]]:
    if not isinstance(name, str):
        raise ModelError(f"embedder name must be a string, got {type(name).__name__}")
    factory = _factory(name)
    if factory is not None:
        return factory, options
    prefix, sep, rest = name.partition(":")
    prefix_factory = _factory(prefix) if sep and rest else None
    if prefix_factory is not None:
        if "model" in options and options["model"] != rest:
            raise ParameterError(f"embedder {name!r} names model {rest!r} but model="
                                 f"{options['model']!r} was given too")
        return prefix_factory, {**options, "model": rest}
    raise ModelError(f"unknown embedder {name!r}; registered: {', '.join(registered_embedders())}")


def get_embedder(name: str = "minilm", *, cache: bool = True, cache_size: int = 4096,
                 **options: Any) -> Embedder:
    """Build (or reuse) the embedder registered as ``name`` with ``options``.

    With ``cache`` (the default) it is wrapped in a :class:`CachedEmbedder` of
    ``cache_size`` entries, and equal arguments return the same shared instance, so a model
    loads once per process. Unknown names raise :class:`ModelError` listing the registered
    ones. Construction is cheap: models load on the first ``embed``.
    """
    factory, options = _resolve(name, options)
    if not cache:
        return factory(**options)
    try:
        key: tuple | None = (factory, cache_size, tuple(sorted(options.items())))
        hash(key)
    except TypeError:
        key = None  # unhashable options: build a fresh instance
    with _LOCK:
        if key is not None and key in _SHARED:
            return _SHARED[key]
    embedder = CachedEmbedder(factory(**options), maxsize=cache_size)
    if key is not None:
        with _LOCK:
            embedder = _SHARED.setdefault(key, embedder)
    logger.debug("embedder %r ready: %r", name, embedder)
    return embedder
