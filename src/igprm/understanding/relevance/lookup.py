"""Which calibration a reader uses: the bundled one made for this very reader, else one from
the disk cache, else one made now and cached; and re-measuring it on held-out data."""

from __future__ import annotations

import json
import logging
import threading
from pathlib import Path
from typing import Any

from igprm.errors import ModelError
from igprm.understanding.relevance.cache import _cache_root, _write_atomic
from igprm.understanding.relevance.calibrate import _heldout, calibrate
from igprm.understanding.relevance.calibration import (
    Calibration,
    bundled_calibration_path,
    load_calibration,
    reader_hash,
)
from igprm.understanding.relevance.space import _space

logger = logging.getLogger(__name__)

_LOCK = threading.RLock()
_CALIBRATIONS: dict[str, Calibration] = {}


def calibration_for(model: Any = "synthetic") -> Calibration:
    """The calibration of ``model``'s reader: the bundled one when it was made for this very
    reader, else one from the disk cache, else one made now (:func:`calibrate`, seed 0, then
    cached). A bundled calibration made for another adapter or reader is not used: a warning
    says so and the reader is calibrated instead."""
    space = _space(model)
    reader = space.reader
    rhash = reader_hash(reader)
    with _LOCK:
        if rhash in _CALIBRATIONS:
            return _CALIBRATIONS[rhash]
        cal = None
        bundled = bundled_calibration_path(reader.env)
        if bundled.is_file():
            try:
                cal = load_calibration(bundled, reader)
            except ModelError as exc:
                same_family = reader.embedder_name.split("@")[0] == _json_embedder(bundled).split("@")[0]
                (logger.warning if same_family else logger.info)(
                    "%s; calibrating this reader now instead", exc)
        cached = _cache_root() / f"calibration-{rhash[:32]}.json"
        if cal is None and cached.is_file():
            try:
                cal = load_calibration(cached, reader)
            except ModelError as exc:
                logger.info("ignoring the cached calibration: %s", exc)
        if cal is None:
            logger.info("calibrating instruction relevance for the %s reader of %s (once; cached in %s)",
                        reader.env, reader.embedder_name, cached.parent)
            cal = calibrate(space, seed=0)
            text = json.dumps(cal.to_dict(), ensure_ascii=False).encode("utf-8")
            _write_atomic(cached, lambda f: f.write(text))
        _CALIBRATIONS[rhash] = cal
        return cal


def _json_embedder(path: Path) -> str:
    try:
        return str(json.loads(path.read_text(encoding="utf-8")).get("embedder", ""))
    except (OSError, ValueError, AttributeError):
        return ""


def measure(model: Any = "synthetic") -> dict[str, Any]:
    """The held-out measurements (see :func:`calibrate`) of the calibration
    :func:`calibration_for` finds for ``model``, recomputed now from fresh embeddings."""
    space = _space(model)
    cal = calibration_for(space)
    corpus = str(cal.info.get("corpus", "extended"))
    return _heldout(space, corpus, cal.seed, cal.threshold, cal.clause_confidence, cal.whole_confidence)
