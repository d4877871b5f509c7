"""Small helpers shared by the library and the CLI, with no dependency beyond numpy:
JSON conversion and output, atomic file writes, the cache root, and argparse value types.

The CLI (``igprm.commands``) is a leaf: library modules (benchmarks, the web server) take
these helpers from here, never from the CLI.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path
from typing import IO, Any, Callable

import numpy as np

#: Environment variable naming igprm's cache folder.
CACHE_ENV = "IGPRM_CACHE_DIR"


# ------------------------------------------------------------------------- files
def cache_root() -> Path:
    """``$IGPRM_CACHE_DIR``, else ``$XDG_CACHE_HOME/igprm``, else ``~/.cache/igprm``."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".cache") / "igprm"


def atomic_write(target: str | Path, write: Callable[[IO[bytes]], Any] | bytes, *, mode: int = 0o644) -> Path:
    """Write ``target`` atomically: ``write(fh)`` (or the given bytes) into a temporary file
    beside it, then rename it into place, so readers never see a half-written file.

    The file gets permissions ``mode`` (temporary files are owner-only). Parent folders are
    created. A failing ``write`` leaves nothing behind and re-raises.
    """
    out = Path(target)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            if isinstance(write, (bytes, bytearray, memoryview)):
                fh.write(write)
            else:
                write(fh)
        os.chmod(tmp, mode)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out


# ------------------------------------------------------------------------- JSON
def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays (nested in dicts/lists) to plain JSON types; non-finite
    floats become None."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json(path: str | Path, payload: Any) -> Path:
    """Write ``payload`` as indented JSON (atomically, parent folders created)."""
    return atomic_write(path, (json.dumps(to_jsonable(payload), indent=2) + "\n").encode())


def json_line(payload: Any) -> str:
    """``payload`` as one compact JSON line (what benchmarks print last)."""
    return json.dumps(to_jsonable(payload))


# ------------------------------------------------------------------------- argparse types
#: A coordinate pair as people type it: "3,4", "-1.2,-0.4", "1e-3, 2".
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
POINT_PATTERN = rf"^\s*{_NUMBER}\s*,\s*{_NUMBER}\s*$"


def parse_point(text: str) -> tuple[float, float]:
    """Parse ``"X,Y"`` into two finite floats (argparse type)."""
    parts = text.replace(" ", "").split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a point as X,Y (two numbers), got {text!r}") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise argparse.ArgumentTypeError(f"point coordinates must be finite, got {text!r}")
    return x, y


def parse_int_list(text: str) -> list[int]:
    """Parse ``"50,150,300"`` into a list of ints (argparse type)."""
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one integer")
    return values


def positive_int(text: str) -> int:
    """Parse a whole number >= 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def print_json_line(payload: Any) -> None:
    """Print ``payload`` as one compact JSON line on stdout (the last line of a command or
    benchmark run with ``--json``); for command entry points only, never library code."""
    print(json_line(payload))
