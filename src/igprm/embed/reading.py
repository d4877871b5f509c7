"""The "reading" embedder: a sentence -> the one-hot code of its structured reading.

``embed(texts)`` reads each text with :func:`igprm.reading.read` (deterministic, no
model weights) and returns :func:`igprm.reading.fields.reading_code` of its categorical
fields, scaled to unit length: float32 (n, 9), one "said value or not said" slot per field.
The building cost model is conditioned on it; training uses :meth:`embed_labels` on the
instances' reading keys (the label, never a re-reading of the text), so reader mistakes
cannot reach the training data.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from igprm.embed.base import Embedder, normalize_rows
from igprm.errors import ModelError
from igprm.reading.fields import CODE_DIM, parse_reading_key, reading_code


def _reader() -> Any:
    try:
        from igprm.reading import read
    except ImportError as exc:  # the structured reader is a separate module of the package
        raise ModelError("the structured reader igprm.reading.read is not available in this "
                         "installation; the 'reading' embedder needs it") from exc
    return read


def _fields(reading: Any) -> dict[str, Any]:
    if isinstance(reading, dict):
        return reading
    return {f: getattr(reading, f, None) for f in ("passage", "pace", "robot")}


class ReadingEmbedder(Embedder):
    """Structured-reading code of each sentence (module docstring); ``dim`` = 9."""

    name = "reading"
    dim = CODE_DIM

    def _embed(self, texts: list[str]) -> np.ndarray:
        read = _reader()
        return np.stack([reading_code(_fields(read(t))) for t in texts]).astype(np.float32)

    def embed_labels(self, keys: Sequence[str]) -> np.ndarray:
        """Codes of reading keys ("wide+careful", "none"): float32 (n, 9), unit rows, the
        same vectors :meth:`embed` gives a sentence read that way."""
        if isinstance(keys, str):
            raise ModelError("embed_labels takes a sequence of reading keys, got one string")
        return field_codes([parse_reading_key(k) for k in keys])


def field_codes(fields: Sequence[Any]) -> np.ndarray:
    """float32 (n, 9) unit rows: the code of each reading's categorical fields (a mapping or
    an object with ``passage``/``pace``/``robot``), the vectors the building model is
    trained and conditioned on."""
    if not len(fields):
        return np.zeros((0, CODE_DIM), dtype=np.float32)
    codes = np.stack([reading_code(_fields(f)) for f in fields]).astype(np.float32)
    return normalize_rows(codes, "reading labels")
