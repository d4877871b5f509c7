"""The relevance disk cache: base-encoder vectors and calibrations made on the fly live in
``<igprm cache>/relevance/``; a cache that cannot be written only costs time."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from igprm.support import atomic_write, cache_root

logger = logging.getLogger(__name__)


def _cache_root() -> Path:
    return cache_root() / "relevance"


def _write_atomic(path: Path, write: Any) -> None:
    try:
        atomic_write(path, write)
    except OSError as exc:  # a read-only cache only costs time
        logger.debug("cannot write %s: %s", path, exc)
