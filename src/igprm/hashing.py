"""SHA-256 identities of files and of JSON-shaped data (hex digests), and short content keys
of arrays and settings (:func:`content_key`)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np


def file_sha256(path: str | Path) -> str:
    """SHA-256 hex of a file's bytes (read in blocks)."""
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def json_sha256(doc: Any) -> str:
    """SHA-256 hex of ``doc`` as canonical JSON (sorted keys, no whitespace, ASCII;
    non-JSON values by ``str``)."""
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def content_key(*parts: Any) -> bytes:
    """A 20-byte digest of ``parts``: numpy arrays by dtype, shape and bytes, anything else
    by its ``repr``."""
    h = hashlib.blake2b(digest_size=20)
    for part in parts:
        if isinstance(part, np.ndarray):
            a = np.ascontiguousarray(part)
            h.update(repr((a.dtype.str, a.shape)).encode())
            h.update(a.tobytes())
        else:
            h.update(repr(part).encode())
        h.update(b"|")
    return h.digest()
