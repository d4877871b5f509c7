"""HTTP errors of the web API: every refusal is JSON ``{"error": code, "detail": message, ...}``.

:class:`ApiError` carries a status, a short machine-readable code and a sentence; library
errors (:class:`igprm.IgprmError` subclasses) map to 4xx codes by :func:`from_library_error`.
"""

from __future__ import annotations

from typing import Any

from igprm.errors import (
    CostMapError,
    DatasetError,
    IgprmError,
    InstructionError,
    MapError,
    ModelError,
    ParameterError,
    PointError,
    RegionError,
)

#: Library error class -> (HTTP status, error code). Checked in order (subclasses first).
LIBRARY_ERRORS: tuple[tuple[type[IgprmError], int, str], ...] = (
    (PointError, 422, "invalid_point"),
    (InstructionError, 422, "invalid_instruction"),
    (ParameterError, 422, "invalid_parameter"),
    (ModelError, 422, "invalid_model"),
    (MapError, 400, "invalid_map"),
    (CostMapError, 400, "invalid_cost_map"),
    (DatasetError, 422, "invalid_dataset"),
    (RegionError, 422, "invalid_regions"),
)


class ApiError(Exception):
    """A refusal with an HTTP status, a code (``error``), a sentence (``detail``) and
    optional extra JSON fields."""

    def __init__(self, status: int, error: str, detail: str, **extra: Any) -> None:
        super().__init__(detail)
        self.status = int(status)
        self.error = error
        self.detail = detail
        self.extra = extra

    def body(self) -> dict[str, Any]:
        """The JSON body of the response."""
        return {"error": self.error, "detail": self.detail, **self.extra}


def not_found(what: str, detail: str) -> ApiError:
    """404 for an unknown map, result or file."""
    return ApiError(404, f"unknown_{what}", detail)


def too_large(detail: str) -> ApiError:
    """413 for a body or map above its cap."""
    return ApiError(413, "too_large", detail)


def from_library_error(exc: IgprmError, **extra: Any) -> ApiError:
    """The :class:`ApiError` for a library error (400 for unreadable maps, 422 otherwise)."""
    for cls, status, code in LIBRARY_ERRORS:
        if isinstance(exc, cls):
            return ApiError(status, code, str(exc), **extra)
    return ApiError(422, "invalid_input", str(exc), **extra)
