"""Planned results kept for drawing and downloads: the cost-map overlay PNG, the path as a
nav_msgs/Path-shaped YAML or JSON, the Nav2 cost mask and, for sentences with speed zones
or a careful pace, the Nav2 speed mask (YAML + PGM in a zip each)."""

from __future__ import annotations

import io
import json
import secrets
import tempfile
import threading
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from igprm.serve.http_errors import ApiError, not_found
from igprm.serve.lru import LRUStore

#: Opacity of the cost overlay: alpha = ALPHA_MIN + ALPHA_SPAN * cost on free cells.
ALPHA_MIN, ALPHA_SPAN = 30, 190
#: File names inside the Nav2 mask zip.
MASK_YAML, MASK_PGM = "nav2_mask.yaml", "nav2_mask.pgm"
#: File names inside the speed mask zip.
SPEED_YAML, SPEED_PGM = "speed_mask.yaml", "speed_mask.pgm"


def cost_overlay_png(cost: np.ndarray, occupancy: np.ndarray) -> bytes:
    """RGBA PNG (H, W) of a cost map (float32 in [0, 1]) in the figures' cost colours
    (:data:`igprm.viz.COST_CMAP`), more opaque where costly, transparent on obstacles."""
    from igprm.viz import COST_CMAP

    c = np.clip(np.asarray(cost, dtype=np.float32), 0.0, 1.0)
    rgba = (COST_CMAP(c) * 255.0 + 0.5).astype(np.uint8)
    alpha = np.rint(ALPHA_MIN + ALPHA_SPAN * c).astype(np.uint8)
    alpha[np.asarray(occupancy, dtype=bool)] = 0
    rgba[..., 3] = alpha
    buf = io.BytesIO()
    Image.fromarray(rgba, mode="RGBA").save(buf, format="PNG")
    return buf.getvalue()


@dataclass(eq=False)
class StoredResult:
    """One planned instruction: the :class:`~igprm.dropin.MapPlanResult` and where it came from."""

    id: str
    map_id: str
    instruction: str
    model: str
    result: Any
    _png: bytes | None = field(default=None, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def cost_png(self) -> bytes:
        """The cost overlay PNG at the map's resolution (cached)."""
        with self._lock:
            if self._png is None:
                cost = self.result.cost_map
                if cost is None:
                    raise not_found("file", f"result {self.id!r} has no cost map")
                self._png = cost_overlay_png(cost, self.result.grid.occupancy)
            return self._png

    def _path(self) -> np.ndarray:
        if not self.result.success:
            raise ApiError(409, "no_path", f"result {self.id!r} found no path, so there is nothing to download")
        return self.result.path_world

    def path_message(self) -> dict[str, Any]:
        """The path as a nav_msgs/Path dict (world metres, frame "map", stamp 0)."""
        from igprm.exports import path_to_nav_msgs

        return path_to_nav_msgs(self._path(), frame_id="map")

    def path_yaml(self) -> str:
        from igprm.exports import nav_msgs_yaml

        return nav_msgs_yaml(self.path_message())

    def path_json(self) -> str:
        return json.dumps(self.path_message(), indent=2) + "\n"

    def mask_zip(self) -> bytes:
        """A zip of the Nav2 cost mask: ``nav2_mask.yaml`` and ``nav2_mask.pgm``."""
        from igprm.exports import write_nav2_mask

        cost = self.result.cost_map
        if cost is None:
            raise not_found("file", f"result {self.id!r} has no cost map")
        with tempfile.TemporaryDirectory(prefix="igprm-mask-") as tmp:
            yaml_path = write_nav2_mask(cost, self.result.grid, Path(tmp) / MASK_YAML)
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
                zf.write(yaml_path, MASK_YAML)
                zf.write(yaml_path.with_suffix(".pgm"), MASK_PGM)
        return buf.getvalue()

    def has_speed_limits(self) -> bool:
        """Whether the reading says speed zones or a careful pace (a speed mask to offer)."""
        reading = (self.result.interpretation or {}).get("reading") or {}
        return bool(reading.get("zones")) or reading.get("pace") == "careful"

    def speed_mask_zip(self) -> bytes:
        """A zip of the Nav2 SpeedFilter mask of the reading's zones (and, for a careful
        route, near obstacles): ``speed_mask.yaml`` and ``speed_mask.pgm`` (docs/nav2.md)."""
        from igprm.dropin.outputs import write_speed_limits

        if not self.has_speed_limits():
            raise not_found("file", f"result {self.id!r} says no speed zone and no careful pace")
        with tempfile.TemporaryDirectory(prefix="igprm-speed-") as tmp:
            yaml_path = Path(write_speed_limits(self.result, str(Path(tmp) / SPEED_YAML)))
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
                zf.write(yaml_path, SPEED_YAML)
                zf.write(yaml_path.with_suffix(".pgm"), SPEED_PGM)
        return buf.getvalue()

    def downloads(self) -> dict[str, str | None]:
        """URLs of this result's files (path files are None without a path)."""
        base = f"/api/results/{self.id}"
        ok = bool(self.result.success)
        has_cost = self.result.cost_map is not None
        return {"cost_png": f"{base}/cost.png" if has_cost else None,
                "path_yaml": f"{base}/path.yaml" if ok else None,
                "path_json": f"{base}/path.json" if ok else None,
                "nav2_mask_zip": f"{base}/nav2_mask.zip" if has_cost else None,
                "speed_mask_zip": f"{base}/speed_mask.zip" if self.has_speed_limits() else None}


class ResultStore:
    """The most recent results, by id (least recently used dropped beyond ``capacity``)."""

    def __init__(self, capacity: int) -> None:
        self._store: LRUStore[str, StoredResult] = LRUStore(capacity)

    def add(self, map_id: str, instruction: str, model: str, result: Any) -> StoredResult:
        stored = StoredResult(secrets.token_hex(8), map_id, instruction, model, result)
        self._store.put(stored.id, stored)
        return stored

    def get(self, result_id: str) -> StoredResult:
        stored = self._store.get(result_id)
        if stored is None:
            raise not_found("result", f"unknown result id {result_id!r} (results are kept for the most "
                                      f"recent {self._store.capacity} plans of this server session)")
        return stored

    def __len__(self) -> int:
        return len(self._store)
