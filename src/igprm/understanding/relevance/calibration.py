"""A relevance calibration: the record (threshold, ambiguity settings and what they were
measured on), its JSON file, and the reader it is tied to (:func:`reader_hash`).

Bundled calibrations live in ``igprm/data/adapters/<env>/relevance.json``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from igprm.envs import check_env
from igprm.errors import ModelError, ParameterError
from igprm.understanding.reader import Reader
from igprm.understanding.registry import bundled_dir
from igprm.understanding.relevance.space import SCORE_RANGE

#: Name of a calibration file (bundled next to the adapter and reader).
CALIBRATION_FILE = "relevance.json"
#: Bump when the calibration file layout changes.
CALIBRATION_FORMAT = 1


def reader_hash(reader: Reader) -> str:
    """SHA-256 hex digest of a reader: env, intents, embedder name, sentences, labels and
    its coefficient, intercept and vector arrays."""
    meta = {"env": reader.env, "intents": list(reader.intents), "embedder": reader.embedder_name,
            "texts": list(reader.texts), "labels": list(reader.labels)}
    digest = hashlib.sha256(json.dumps(meta, sort_keys=True, ensure_ascii=False).encode("utf-8"))
    for arr in (reader.coef, reader.intercept, reader.vectors):
        digest.update(np.ascontiguousarray(arr, dtype="<f4").tobytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class Calibration:
    """A reader's relevance threshold and ambiguity settings, with what they were measured on.

    Attributes:
        env: environment.
        embedder: the reader's embedder name (an adapted one carries its adapter hash).
        reader_hash: :func:`reader_hash` of the reader it was made for.
        threshold: score below which a sentence is unrelated.
        clause_confidence, whole_confidence: the ambiguity settings (package docstring).
        seed: seed of the unrelated/ambiguous halves and of the cross-validation folds.
        info: score definition, data hashes and counts, calibration and held-out measurements.
    """

    env: str
    embedder: str
    reader_hash: str
    threshold: float
    clause_confidence: float
    whole_confidence: float
    seed: int
    info: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"format": CALIBRATION_FORMAT, "env": self.env, "embedder": self.embedder,
                "reader_hash": self.reader_hash, "threshold": self.threshold,
                "clause_confidence": self.clause_confidence, "whole_confidence": self.whole_confidence,
                "seed": self.seed, **self.info}

    @classmethod
    def from_dict(cls, data: Any, label: str = "relevance calibration") -> "Calibration":
        if not isinstance(data, dict):
            raise ModelError(f"{label} is not a JSON object")
        if data.get("format") != CALIBRATION_FORMAT:
            raise ModelError(f"{label} has format {data.get('format')!r}; this igprm reads "
                             f"format {CALIBRATION_FORMAT}")
        fixed = ("format", "env", "embedder", "reader_hash", "threshold", "clause_confidence",
                 "whole_confidence", "seed")
        try:
            cal = cls(str(data["env"]), str(data["embedder"]), str(data["reader_hash"]),
                      float(data["threshold"]), float(data["clause_confidence"]),
                      float(data["whole_confidence"]), int(data["seed"]),
                      {k: v for k, v in data.items() if k not in fixed})
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"{label} lacks or mangles {exc}") from exc
        if not SCORE_RANGE[0] <= cal.threshold <= SCORE_RANGE[1]:
            raise ModelError(f"{label} has threshold {cal.threshold} outside {list(SCORE_RANGE)}")
        return cal

    def save(self, path: str | Path) -> Path:
        """Write as indented JSON; returns the path."""
        out = Path(path)
        text = json.dumps(self.to_dict(), indent=1, ensure_ascii=False) + "\n"
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise ParameterError(f"cannot write the calibration to {str(out)!r}: {exc}") from exc
        return out

    def check_reader(self, reader: Reader, label: str = "relevance calibration") -> None:
        """Raise :class:`ModelError` unless this calibration was made for ``reader``."""
        if self.env != reader.env or self.embedder != reader.embedder_name:
            raise ModelError(f"{label} was made for the {self.env} reader of {self.embedder!r}, not for "
                             f"the {reader.env} reader of {reader.embedder_name!r} (another adapter): "
                             f"recompute it with 'igprm instructions calibrate --env {reader.env}'")
        if self.reader_hash != reader_hash(reader):
            raise ModelError(f"{label} was made for reader {self.reader_hash[:12]}, not for reader "
                             f"{reader_hash(reader)[:12]} (same embedder, refitted readout): recompute "
                             f"it with 'igprm instructions calibrate --env {reader.env}'")


def load_calibration(path: str | Path, reader: Reader | None = None) -> Calibration:
    """Read a calibration file; with ``reader``, refuse one made for another reader or adapter.

    Raises:
        ModelError: missing or malformed file, or made for another reader.
    """
    src = Path(path)
    label = f"relevance calibration {str(src)!r}"
    try:
        data = json.loads(src.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ModelError(f"{label} does not exist") from None
    except (OSError, ValueError) as exc:
        raise ModelError(f"{label} cannot be read: {exc}") from exc
    cal = Calibration.from_dict(data, label)
    if reader is not None:
        cal.check_reader(reader, label)
    return cal


def bundled_calibration_path(env: str) -> Path:
    """Where the bundled calibration of ``env`` lives (it may not exist)."""
    return bundled_dir(check_env(env)) / CALIBRATION_FILE
