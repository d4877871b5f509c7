"""Reading the JSON result documents the experiments write (summary.json, ablation.json)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from igprm.errors import DatasetError


def read_document(path: str | Path, filename: str, fmt: str, what: str) -> dict[str, Any]:
    """Read ``path`` (the file, or a folder holding ``filename``) as a JSON object whose
    ``format`` is ``fmt``; :class:`DatasetError` naming ``what`` if it cannot be read or is
    not such a document."""
    p = Path(path)
    if p.is_dir():
        p = p / filename
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DatasetError(f"cannot read {what} {p}: {exc}") from exc
    if not isinstance(doc, dict) or doc.get("format") != fmt:
        raise DatasetError(f"{p} is not an igprm {what} (format {fmt!r} expected)")
    return doc
