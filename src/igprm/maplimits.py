"""The largest map igprm reads: ``$IGPRM_MAX_MAP_PIXELS`` or 25,000,000 pixels (H * W).

Map and cost-map readers check an image's or array's declared size against it from the
file header, before decoding, so a file whose header claims a giant size (a decompression
bomb, a damaged header) is refused without allocating its pixels. Kept free of image and
planning imports so that every reader, however low, can use it.
"""

from __future__ import annotations

import os
from typing import Sequence

from igprm.errors import IgprmError, MapError, ParameterError

#: Environment variable holding the largest map (pixels, H * W) accepted.
MAX_MAP_PIXELS_ENV = "IGPRM_MAX_MAP_PIXELS"
DEFAULT_MAX_MAP_PIXELS = 25_000_000


def max_map_pixels() -> int:
    """The map size limit in pixels: ``$IGPRM_MAX_MAP_PIXELS`` or 25,000,000.

    Raises:
        ParameterError: the variable is set to something other than a positive integer.
    """
    text = os.environ.get(MAX_MAP_PIXELS_ENV)
    if text is None or not text.strip():
        return DEFAULT_MAX_MAP_PIXELS
    try:
        value = int(text.strip().replace("_", ""))
    except ValueError:
        raise ParameterError(f"{MAX_MAP_PIXELS_ENV} must be a positive integer number of pixels, "
                             f"got {text!r}") from None
    if value < 1:
        raise ParameterError(f"{MAX_MAP_PIXELS_ENV} must be a positive integer number of pixels, got {text!r}")
    return value


def check_map_size(shape: Sequence[int], where: str = "map", error: type[IgprmError] = MapError,
                   limit: int | None = None) -> None:
    """Raise ``error`` when ``shape`` (H, W) holds more than ``limit`` pixels.

    Args:
        shape: (H, W) in pixels (further dimensions, e.g. channels, are not counted).
        where: what to name in the message (a file, "map").
        error: the IgprmError subclass to raise (MapError; CostMapError for cost maps).
        limit: pixels allowed; None reads :func:`max_map_pixels`.
    """
    cap = max_map_pixels() if limit is None else int(limit)
    h, w = int(shape[0]), int(shape[1])
    if h * w > cap:
        raise error(f"{where} is {w}x{h} = {h * w:,} px, above the limit of {cap:,} px; "
                    f"crop or downsample it, or raise {MAX_MAP_PIXELS_ENV}")
