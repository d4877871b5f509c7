"""Tiled prediction: a cost network over a working map of any size, one window at a time.

The network is fully convolutional; a working map larger than ``tile`` px on a side is cut
into windows of at most ``tile x tile`` px, each predicted alone, and only each window's
core (the window minus at least ``margin`` px of context on the sides that face other
windows) is kept. Windows start on the network's pooling grid (``size_multiple``), so
where the receptive field fits in the margin the tiles reproduce the whole-map prediction.
Memory is bounded by one window whatever the map size.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from igprm.errors import ModelError, ParameterError
from igprm.grid import Grid

logger = logging.getLogger(__name__)

#: Largest window side (working px) predicted in one pass, and the context dropped per side.
DEFAULT_TILE, DEFAULT_MARGIN = 768, 48


def tile_windows(size: int, tile: int, margin: int, align: int = 1) -> list[tuple[int, int, int, int]]:
    """Windows along one axis of ``size`` px: ``(win_start, win_stop, core_start, core_stop)``.

    The cores partition ``[0, size)``; each window is its core plus at least ``margin`` px
    of context on each side that has any, and at most ``tile`` px long. Window starts are
    multiples of ``align`` (the network's pooling grid, so that a window sees the map as
    the whole-map pass does). One window when ``size <= tile``.
    """
    if size <= tile:
        return [(0, size, 0, size)]
    lead = -(-margin // align) * align          # context before a core, rounded up to the grid
    core = (tile - lead - margin) // align * align
    if core < align:
        raise ParameterError(f"tile {tile} leaves no core for margin {margin} at alignment {align}")
    out = []
    for c0 in range(0, size, core):
        c1 = min(c0 + core, size)
        out.append((max(0, c0 - lead), min(size, c1 + margin), c0, c1))
    return out


def check_tiling(tile: Any, margin: Any) -> tuple[int, int]:
    """Validate ``tile`` (>= 32 px) and ``margin`` (>= 0, ``tile - 2 margin >= 16``)."""
    for name, v, lo in (("tile", tile, 32), ("margin", margin, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ParameterError(f"{name} must be an integer >= {lo} px, got {v!r}")
    if tile - 2 * margin < 16:
        raise ParameterError(f"tile ({tile}) must exceed twice the margin ({margin}) by at least 16 px")
    return int(tile), int(margin)


def predict_tiled(network: Any, grid: Grid, embedding: np.ndarray, *, tile: int = DEFAULT_TILE,
                  margin: int = DEFAULT_MARGIN, progress: bool = False,
                  channels: tuple[np.ndarray, Any] | None = None) -> np.ndarray:
    """Cost map float32 (H, W) in [0, 1] of ``grid`` (already at working scale) under one
    conditioning vector ``embedding`` (float (d,) or (1, d)), predicted in windows (module
    docstring).

    ``network`` needs ``map_channels(grid) -> ((1 + C, H, W), missing layer names)`` and
    ``predict_embedded(maps (N, 1 + C, h, w), embeddings (N, d)) -> (N, h, w)``, as
    :class:`igprm.CostModel` has; ``network.net.size_multiple`` (if any) aligns the windows;
    ``channels``: that ``map_channels(grid)`` result when the caller has it already.

    Raises:
        ParameterError: a bad tile or margin.
        ModelError: the network returns the wrong shape or values outside [0, 1].
    """
    tile, margin = check_tiling(tile, margin)
    emb = np.asarray(embedding, dtype=np.float32).reshape(1, -1)
    maps, missing = network.map_channels(grid) if channels is None else channels
    if missing:
        logger.info("map has no layer(s) %s; the model reads them as 0", ", ".join(missing))
    h, w = grid.shape
    align = int(getattr(getattr(network, "net", None), "size_multiple", 1) or 1)
    rows, cols = tile_windows(h, tile, margin, align), tile_windows(w, tile, margin, align)
    if len(rows) * len(cols) == 1:
        out = np.asarray(network.predict_embedded(maps[None], emb))
        if out.shape != (1, h, w):
            raise ModelError(f"model returned shape {out.shape} for a {h}x{w} map")
        out = out[0]
    else:
        out = np.empty((h, w), dtype=np.float32)
        windows = [(r, c) for r in rows for c in cols]
        for (r0, r1, cr0, cr1), (c0, c1, cc0, cc1) in _progress(windows, progress):
            piece = np.asarray(network.predict_embedded(maps[None, :, r0:r1, c0:c1], emb))
            if piece.shape != (1, r1 - r0, c1 - c0):
                raise ModelError(f"model returned shape {piece.shape} for a {r1 - r0}x{c1 - c0} window")
            out[cr0:cr1, cc0:cc1] = piece[0, cr0 - r0:cr1 - r0, cc0 - c0:cc1 - c0]
        logger.info("predicted %dx%d cost map in %d windows of <= %d px", w, h, len(windows), tile)
    out = np.ascontiguousarray(out, dtype=np.float32)
    if not np.all(np.isfinite(out)) or out.min() < 0 or out.max() > 1:
        raise ModelError("the model predicted costs outside [0, 1] or non-finite costs")
    return out


def _progress(windows: list[Any], show: bool) -> Any:
    """``windows`` with a "predict tiles" bar on stderr when ``show``. tqdm is imported only
    then (it costs tens of ms at a fresh start), and its notebook flavour only inside IPython
    (tqdm.auto pulls asyncio in)."""
    if not show:
        return windows
    import sys

    if "IPython" in sys.modules:
        from tqdm.auto import tqdm
    else:
        from tqdm import tqdm
    return tqdm(windows, desc="predict tiles", unit="tile")
