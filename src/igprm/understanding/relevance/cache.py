"""The relevance disk cache: base-encoder vectors and calibrations made on the fly live in
``<igprm cache>/relevance/``; a cache that cannot be written only costs time."""

from __future__ import annotations

import logging
import threading
from pathlib import Path
from typing import Any

logger = logging.getLogger(__name__)


def _cache_root() -> Path:
    from igprm.embed.onnx import default_cache_dir

    return Path(default_cache_dir()) / "relevance"


def _write_atomic(path: Path, write: Any) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{threading.get_ident()}.tmp")
        with open(tmp, "wb") as f:
            write(f)
        tmp.replace(path)
    except OSError as exc:  # a read-only cache only costs time
        logger.debug("cannot write %s: %s", path, exc)
