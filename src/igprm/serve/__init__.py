"""The operator web page and JSON API of ``igprm serve`` (FastAPI + uvicorn).

``create_app(Settings(...))`` builds the app; :mod:`igprm.serve.app` lists the routes and
docs/web.md documents them. Needs the optional packages fastapi, uvicorn and
python-multipart.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from igprm.serve.settings import Settings

if TYPE_CHECKING:
    from fastapi import FastAPI

__all__ = ["Settings", "create_app"]


def create_app(settings: Settings | None = None, **kwargs: Any) -> "FastAPI":
    """:func:`igprm.serve.app.create_app` (imported on first use, so that importing
    :mod:`igprm.serve` needs no web framework)."""
    from igprm.serve.app import create_app as _create_app

    return _create_app(settings, **kwargs)
